// Retention: which finished jobs go (JobsToPrune), and the store's delete
// (row, events, checkpoint, folder; never a queued or running job).
#include "runner/retention.h"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "runner/job_errors.h"

namespace railstab::jobs {
namespace {

constexpr std::int64_t kDay = 86400;
constexpr std::int64_t kNow = 1'800'000'000;

std::vector<JobStore::FinishedJob> Finished() {
  return {{"a", kNow - 10 * kDay}, {"b", kNow - 5 * kDay}, {"c", kNow - kDay}, {"d", kNow}};
}

TEST(Retention, OffDeletesNothing) {
  EXPECT_TRUE(JobsToPrune(Finished(), 4, {}, kNow).empty());
}

TEST(Retention, AgeLimitTakesOnlyOlderJobs) {
  EXPECT_EQ(JobsToPrune(Finished(), 4, {.retain_days = 3}, kNow),
            (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(JobsToPrune(Finished(), 4, {.retain_days = 30}, kNow), std::vector<std::string>{});
}

TEST(Retention, CountLimitTakesTheOldestFinishedAndCountsActiveJobs) {
  // 4 finished + 2 queued/running = 6 jobs, at most 3: three finished go.
  EXPECT_EQ(JobsToPrune(Finished(), 6, {.max_jobs = 3}, kNow),
            (std::vector<std::string>{"a", "b", "c"}));
  // More active jobs than the limit: every finished job goes, no more.
  EXPECT_EQ(JobsToPrune(Finished(), 10, {.max_jobs = 2}, kNow).size(), 4u);
  EXPECT_TRUE(JobsToPrune(Finished(), 4, {.max_jobs = 4}, kNow).empty());
}

TEST(Retention, BothLimitsTogether) {
  // 5 jobs (one active): age takes a and b, 3 left, at most 2: c goes too.
  EXPECT_EQ(JobsToPrune(Finished(), 5, {.retain_days = 3, .max_jobs = 2}, kNow),
            (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(JobsToPrune(Finished(), 4, {.retain_days = 3, .max_jobs = 3}, kNow),
            (std::vector<std::string>{"a", "b"}));
}

v1::Job Record(const std::string& id, v1::JobState state, std::int64_t finished_s) {
  v1::Job job;
  job.set_id(id);
  job.set_kind("linear_simulation");
  job.set_state(state);
  job.mutable_created_at()->set_seconds(finished_s - 1);
  if (finished_s) job.mutable_finished_at()->set_seconds(finished_s);
  return job;
}

v1::JobEvent Event(const std::string& id) {
  v1::JobEvent event;
  event.set_job_id(id);
  event.set_sequence(1);
  event.mutable_state_change()->set_state(v1::QUEUED);
  return event;
}

TEST(JobStoreDelete, RemovesAFinishedJobAndRefusesAnActiveOne) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("railstab-retention-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  JobStore store(dir);
  store.CreateJob(Record("done", v1::SUCCEEDED, kNow), v1::JobSpec{}, Event("done"));
  store.CreateJob(Record("busy", v1::RUNNING, 0), v1::JobSpec{}, Event("busy"));
  std::ofstream(store.JobFolder("done") / "timeseries.csv") << "t\n0\n";

  const auto finished = store.FinishedJobs();
  ASSERT_EQ(finished.size(), 1u);
  EXPECT_EQ(finished[0].id, "done");
  EXPECT_EQ(finished[0].finished_at_s, kNow);
  EXPECT_EQ(store.JobCount(), 2);

  try {
    store.DeleteJob("busy");
    ADD_FAILURE() << "deleted a running job";
  } catch (const FailedPrecondition& e) {
    EXPECT_NE(std::string(e.what()).find("RUNNING"), std::string::npos) << e.what();
  }
  const auto deleted = store.DeleteJob("done");
  ASSERT_TRUE(deleted);
  EXPECT_EQ(deleted->state(), v1::SUCCEEDED);
  EXPECT_FALSE(store.GetJob("done"));
  EXPECT_TRUE(store.ReadEvents("done", 1, 10).empty());
  EXPECT_FALSE(std::filesystem::exists(store.JobFolder("done")));
  EXPECT_FALSE(store.DeleteJob("done"));
  EXPECT_EQ(store.JobCount(), 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace railstab::jobs
