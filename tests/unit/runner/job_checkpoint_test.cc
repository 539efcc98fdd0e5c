// Checkpoints in the job store: stored with the update that ends a step,
// replaced by the next, kept while the job may resume (QUEUED, RUNNING,
// INTERRUPTED), deleted with the update that finishes it, and durable.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "runner/job_store.h"

namespace railstab::jobs {
namespace {

v1::Job Record(v1::JobState state, std::uint64_t last) {
  v1::Job job;
  job.set_id("opt");
  job.set_kind("optimisation");
  job.set_state(state);
  job.set_last_sequence(last);
  return job;
}

v1::JobEvent Event(std::uint64_t sequence) {
  v1::JobEvent event;
  event.set_job_id("opt");
  event.set_sequence(sequence);
  event.mutable_pareto_front()->set_generation(static_cast<uint32_t>(sequence));
  return event;
}

TEST(JobCheckpoint, StoredWithItsEventsReplacedAndDeletedWhenFinished) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("railstab-checkpoint-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  {
    JobStore store(dir);
    store.CreateJob(Record(v1::QUEUED, 1), v1::JobSpec(), Event(1));
    EXPECT_FALSE(store.GetCheckpoint("opt").has_value());
    const StoredCheckpoint first{0, std::string("gen 0\0bytes", 11)};
    store.UpdateJob(Record(v1::RUNNING, 2), {Event(2)}, &first);
    const StoredCheckpoint second{1, "gen 1"};
    store.UpdateJob(Record(v1::RUNNING, 3), {Event(3)}, &second);
    store.UpdateJob(Record(v1::RUNNING, 4), {Event(4)});  // no checkpoint: kept
  }
  JobStore store(dir);
  auto stored = store.GetCheckpoint("opt");
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->step, 1);
  EXPECT_EQ(stored->data, "gen 1");
  EXPECT_EQ(store.ReadEvents("opt", 1, 10).size(), 4u);
  store.UpdateJob(Record(v1::INTERRUPTED, 5), {Event(5)});
  EXPECT_TRUE(store.GetCheckpoint("opt").has_value());
  store.UpdateJob(Record(v1::QUEUED, 6), {Event(6)});
  EXPECT_TRUE(store.GetCheckpoint("opt").has_value());
  store.UpdateJob(Record(v1::CANCELLED, 7), {Event(7)});
  EXPECT_FALSE(store.GetCheckpoint("opt").has_value());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace railstab::jobs
