// The SQLite job store: records and events survive reopening, listing
// filters and pages, events come back in order from any sequence.
#include "runner/job_store.h"

#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "runner/job_errors.h"
#include "runner/sqlite_db.h"
#include "runner/store_writer.h"

namespace railstab::jobs {
namespace {

std::filesystem::path FreshDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("railstab-store-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

v1::JobEvent StateEvent(const std::string& id, std::uint64_t sequence, v1::JobState state) {
  v1::JobEvent event;
  event.set_job_id(id);
  event.set_sequence(sequence);
  event.mutable_state_change()->set_state(state);
  return event;
}

v1::Job Record(const std::string& id, const std::string& kind, v1::JobState state,
               std::uint64_t last) {
  v1::Job job;
  job.set_id(id);
  job.set_kind(kind);
  job.set_state(state);
  job.set_last_sequence(last);
  return job;
}

TEST(JobStore, RecordsAndEventsSurviveReopening) {
  const auto dir = FreshDir("reopen");
  v1::JobSpec spec;
  spec.set_name("keep me");
  spec.mutable_linear_simulation()->set_speed(90);
  {
    JobStore store(dir);
    store.CreateJob(Record("a", "linear_simulation", v1::QUEUED, 1), spec,
                    StateEvent("a", 1, v1::QUEUED));
    store.UpdateJob(Record("a", "linear_simulation", v1::RUNNING, 3),
                    {StateEvent("a", 2, v1::RUNNING), StateEvent("a", 3, v1::RUNNING)});
    EXPECT_TRUE(std::filesystem::is_directory(store.JobFolder("a")));
  }
  JobStore store(dir);
  const auto job = store.GetJob("a", /*include_spec=*/true);
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->state(), v1::RUNNING);
  EXPECT_EQ(job->spec().linear_simulation().speed(), 90);
  EXPECT_FALSE(store.GetJob("a")->has_spec());
  EXPECT_FALSE(store.GetJob("b").has_value());
  EXPECT_EQ(store.JobIdsInState(v1::RUNNING), std::vector<std::string>{"a"});
  const auto events = store.ReadEvents("a", 2, 10);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].sequence(), 2u);
  EXPECT_EQ(events[1].sequence(), 3u);
  EXPECT_EQ(store.ReadEvents("a", 1, 1).size(), 1u);
  std::filesystem::remove_all(dir);
}

TEST(JobStore, DuplicateSequenceIsRejectedAtomically) {
  const auto dir = FreshDir("dup");
  JobStore store(dir);
  store.CreateJob(Record("a", "k", v1::QUEUED, 1), {}, StateEvent("a", 1, v1::QUEUED));
  EXPECT_ANY_THROW(store.UpdateJob(Record("a", "k", v1::RUNNING, 2),
                                   {StateEvent("a", 2, v1::RUNNING), StateEvent("a", 1, v1::RUNNING)}));
  // Nothing of the failed transaction is kept.
  EXPECT_EQ(store.GetJob("a")->state(), v1::QUEUED);
  EXPECT_EQ(store.ReadEvents("a", 1, 10).size(), 1u);
  std::filesystem::remove_all(dir);
}

TEST(JobStore, ListFiltersAndPages) {
  const auto dir = FreshDir("list");
  JobStore store(dir);
  for (int i = 0; i < 7; ++i) {
    const std::string id = "j" + std::to_string(i);
    const auto state = i % 2 ? v1::SUCCEEDED : v1::FAILED;
    store.CreateJob(Record(id, i < 5 ? "linear_simulation" : "linear_analysis", state, 1), {},
                    StateEvent(id, 1, state));
  }
  ListQuery query;
  query.page_size = 3;
  std::vector<std::string> ids;
  do {
    const ListPage page = store.ListJobs(query);
    for (const auto& job : page.jobs) ids.push_back(job.id());
    query.page_token = page.next_page_token;
  } while (!query.page_token.empty());
  EXPECT_EQ(ids, (std::vector<std::string>{"j0", "j1", "j2", "j3", "j4", "j5", "j6"}));

  ListQuery filtered;
  filtered.states = {v1::SUCCEEDED};
  filtered.kinds = {"linear_simulation"};
  const ListPage page = store.ListJobs(filtered);
  ASSERT_EQ(page.jobs.size(), 2u);
  EXPECT_EQ(page.jobs[0].id(), "j1");
  EXPECT_EQ(page.jobs[1].id(), "j3");
  EXPECT_TRUE(page.next_page_token.empty());

  ListQuery bad;
  bad.page_token = "garbage";
  EXPECT_THROW(store.ListJobs(bad), InvalidArgument);
  std::filesystem::remove_all(dir);
}

TEST(JobStore, CorruptRowIsAStoreError) {
  const auto dir = FreshDir("corrupt");
  JobStore store(dir);
  store.CreateJob(Record("a", "k", v1::QUEUED, 1), {}, StateEvent("a", 1, v1::QUEUED));
  {
    SqliteDb db(dir / "railstab.db");
    db.Exec("UPDATE jobs SET record = x'ffffffff' WHERE id = 'a'");
    db.Exec("UPDATE events SET event = x'ffffffff' WHERE job_id = 'a'");
  }
  EXPECT_THROW(store.GetJob("a"), StoreError);
  EXPECT_THROW(store.ReadEvents("a", 1, 10), StoreError);
  EXPECT_THROW(store.GetJob("a"), Unavailable);  // what a request answers
  std::filesystem::remove_all(dir);
}

// One job whose writes fail does not fail the others in its batch; its
// events stay queued and are stored once the store takes them.
TEST(JobStore, WriterIsolatesAFailingJobAndRetriesIt) {
  const auto dir = FreshDir("writer");
  JobStore store(dir);
  for (const char* id : {"good", "bad"}) {
    store.CreateJob(Record(id, "k", v1::QUEUED, 1), {}, StateEvent(id, 1, v1::QUEUED));
  }
  std::atomic<bool> faulty{true};
  store.SetWriteFaultForTesting([&](std::string_view id) { return faulty && id == "bad"; });
  std::mutex mutex;
  std::vector<std::string> errors;
  StoreWriter writer(
      store, {},
      [&](const std::string& id, const std::string&) {
        std::lock_guard lock(mutex);
        errors.push_back(id);
      });
  writer.Append(Record("bad", "k", v1::RUNNING, 2), {StateEvent("bad", 2, v1::RUNNING)}, nullptr,
                false);
  const auto good = writer.Append(Record("good", "k", v1::RUNNING, 2),
                                  {StateEvent("good", 2, v1::RUNNING)}, nullptr, false);
  const auto bad = writer.Append(Record("bad", "k", v1::RUNNING, 3),
                                 {StateEvent("bad", 3, v1::RUNNING)}, nullptr, true);
  writer.Wait("good", good);
  EXPECT_THROW(writer.Wait("bad", bad), StoreError);
  EXPECT_EQ(store.GetJob("good")->state(), v1::RUNNING);
  EXPECT_EQ(store.ReadEvents("bad", 1, 10).size(), 1u);
  // The handler runs on the writer thread just after; wait for it.
  for (int i = 0; i < 10'000; ++i) {
    {
      std::lock_guard lock(mutex);
      if (!errors.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  {
    std::lock_guard lock(mutex);
    EXPECT_EQ(errors, std::vector<std::string>{"bad"});
  }
  faulty = false;
  const auto last = writer.Append(Record("bad", "k", v1::SUCCEEDED, 4),
                                  {StateEvent("bad", 4, v1::SUCCEEDED)}, nullptr, true);
  writer.Wait("bad", last);
  EXPECT_EQ(store.ReadEvents("bad", 1, 10).size(), 4u);
  EXPECT_EQ(store.GetJob("bad")->last_sequence(), 4u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace railstab::jobs
