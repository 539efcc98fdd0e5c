// The runner under concurrency: cancel racing the worker that takes the
// job, Drain with running and queued jobs, Recover after a crash, and store
// failures that fail a job without stopping the runner.
#include "runner/job_runner.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <set>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "railstab/v1/job_state.h"
#include "runner/job_errors.h"

namespace railstab::jobs {
namespace {

using namespace std::chrono_literals;

// What the test kind does, shared with the test.
struct Script {
  std::mutex mutex;
  std::set<std::string> ran;         // jobs whose Run began
  std::atomic<bool> block{true};     // Run waits for cancel while set
  std::atomic<int> log_lines{0};     // Log events per run before blocking
  std::function<void(const std::string& id)> on_cancel;
};

class TestKind final : public JobKind {
 public:
  explicit TestKind(Script& script) : script_(script) {}
  std::string_view name() const override { return "linear_simulation"; }
  void Validate(const v1::JobSpec&, const ServiceLimits&) const override {}
  void Run(const v1::JobSpec& spec, const ServiceLimits&, JobContext& context) const override {
    {
      std::lock_guard lock(script_.mutex);
      script_.ran.insert(spec.name());
    }
    for (int i = 0; i < script_.log_lines; ++i) context.Log("info", "line");
    const auto deadline = std::chrono::steady_clock::now() + 60s;  // failure guard
    while (script_.block && !context.control().CancelRequested()) {
      context.Log("info", "waiting");
      std::this_thread::sleep_for(200us);
      if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("never cancelled");
    }
    if (context.control().CancelRequested()) {
      if (script_.on_cancel) script_.on_cancel(spec.name());
      throw Cancelled();
    }
  }

 private:
  Script& script_;
};

class JobRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("railstab-runner-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    store_ = std::make_unique<JobStore>(dir_);
    EventHubOptions options;
    options.writer.flush_interval = 5ms;
    hub_ = std::make_unique<EventHub>(*store_, options);
  }
  void TearDown() override {
    runner_.reset();
    hub_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  void MakeRunner(int workers) {
    JobKindRegistry kinds;
    kinds.Add(std::make_unique<TestKind>(script_));
    RunnerOptions options;
    options.workers = workers;
    runner_ = std::make_unique<JobRunner>(*store_, *hub_, std::move(kinds), options);
  }
  static v1::JobSpec Spec(const std::string& name) {
    v1::JobSpec spec;
    spec.set_name(name);
    spec.mutable_linear_simulation();
    return spec;
  }
  // Polls the stored record until `done`; the deadline only guards a hang.
  v1::Job WaitStored(const std::string& id, const std::function<bool(const v1::Job&)>& done) {
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    for (;;) {
      auto job = store_->GetJob(id);
      if (job && done(*job)) return *job;
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << "job " << id << " stuck in "
                      << (job ? v1::JobState_Name(job->state()) : "nothing");
        return job.value_or(v1::Job());
      }
      std::this_thread::sleep_for(1ms);
    }
  }
  v1::Job WaitTerminal(const std::string& id) {
    return WaitStored(id, [](const v1::Job& j) { return v1::IsTerminal(j.state()); });
  }
  bool Ran(const std::string& name) {
    std::lock_guard lock(script_.mutex);
    return script_.ran.count(name) > 0;
  }

  std::filesystem::path dir_;
  Script script_;
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<EventHub> hub_;
  std::unique_ptr<JobRunner> runner_;
};

TEST_F(JobRunnerTest, CancelRacingTheWorkerThatTakesTheJob) {
  MakeRunner(2);
  runner_->Start();
  int before_start = 0, while_running = 0;
  for (int i = 0; i < 300; ++i) {
    const std::string name = "job" + std::to_string(i);
    const v1::Job submitted = runner_->Submit(Spec(name));
    // Cancel from another thread at about the moment a worker takes it.
    std::thread canceller([&] {
      if (i % 3) std::this_thread::yield();
      runner_->Cancel(submitted.id());
    });
    canceller.join();
    const v1::Job done = WaitTerminal(submitted.id());
    ASSERT_EQ(done.state(), v1::CANCELLED) << name;
    if (done.message() == "cancelled before it started") {
      EXPECT_FALSE(Ran(name)) << name << " ran although cancelled before it started";
      ++before_start;
    } else {
      EXPECT_EQ(done.message(), "cancelled while running");
      EXPECT_TRUE(Ran(name));
      ++while_running;
    }
    // Its last event is the one terminal state change.
    const auto events = store_->ReadEvents(submitted.id(), 1, 1000);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().sequence(), done.last_sequence());
    int terminal = 0;
    for (const auto& e : events) {
      terminal += e.has_state_change() && v1::IsTerminal(e.state_change().state());
    }
    EXPECT_EQ(terminal, 1) << name;
  }
  EXPECT_EQ(before_start + while_running, 300);
  runner_->Drain(0ms);
}

TEST_F(JobRunnerTest, DrainInterruptsRunningKeepsQueuedAndJoinsWorkers) {
  MakeRunner(2);
  runner_->Start();
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(runner_->Submit(Spec("d" + std::to_string(i))).id());
  WaitStored(ids[0], [](const v1::Job& j) { return j.state() == v1::RUNNING; });
  WaitStored(ids[1], [](const v1::Job& j) { return j.state() == v1::RUNNING; });
  runner_->Drain(20ms);  // they never finish by themselves
  EXPECT_EQ(runner_->running(), 0u);
  EXPECT_EQ(store_->GetJob(ids[0])->state(), v1::INTERRUPTED);
  EXPECT_EQ(store_->GetJob(ids[1])->state(), v1::INTERRUPTED);
  for (int i = 2; i < 5; ++i) {
    EXPECT_EQ(store_->GetJob(ids[i])->state(), v1::QUEUED);
    EXPECT_FALSE(Ran("d" + std::to_string(i)));
  }
  EXPECT_THROW(runner_->Submit(Spec("late")), Unavailable);
}

TEST_F(JobRunnerTest, DrainLetsJobsFinishWithinTheGrace) {
  script_.block = false;
  MakeRunner(1);
  runner_->Start();
  const std::string id = runner_->Submit(Spec("quick")).id();
  WaitTerminal(id);
  runner_->Drain(10s);
  EXPECT_EQ(store_->GetJob(id)->state(), v1::SUCCEEDED);
}

TEST_F(JobRunnerTest, RecoverInterruptsRunningJobsAndRequeuesResumableOnes) {
  const auto create = [&](const std::string& id, v1::JobState state) {
    v1::Job job;
    job.set_id(id);
    job.set_kind("linear_simulation");
    job.set_state(v1::QUEUED);
    job.set_last_sequence(1);
    v1::JobEvent event;
    event.set_job_id(id);
    event.set_sequence(1);
    event.mutable_state_change()->set_state(v1::QUEUED);
    store_->CreateJob(job, Spec(id), event);
    if (state == v1::QUEUED) return;
    job.set_state(state);
    job.set_last_sequence(2);
    event.set_sequence(2);
    event.mutable_state_change()->set_state(state);
    store_->UpdateJob(job, {event});
  };
  create("crashed", v1::RUNNING);
  create("resumable", v1::RUNNING);
  const StoredCheckpoint checkpoint{3, "gen 3"};
  v1::Job resumable = *store_->GetJob("resumable");
  store_->UpdateJob(resumable, {}, &checkpoint);
  create("waiting", v1::QUEUED);

  MakeRunner(1);
  const auto [interrupted, requeued] = runner_->Recover();
  EXPECT_EQ(interrupted, 1u);
  EXPECT_EQ(requeued, 2u);
  EXPECT_EQ(runner_->queued(), 2u);
  const v1::Job crashed = *store_->GetJob("crashed");
  EXPECT_EQ(crashed.state(), v1::INTERRUPTED);
  EXPECT_EQ(crashed.last_sequence(), 3u);
  const auto events = store_->ReadEvents("crashed", 3, 10);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].state_change().state(), v1::INTERRUPTED);
  const v1::Job back = *store_->GetJob("resumable");
  EXPECT_EQ(back.state(), v1::QUEUED);
  EXPECT_NE(back.message().find("generation 3"), std::string::npos);
  EXPECT_TRUE(store_->GetCheckpoint("resumable").has_value());
  EXPECT_EQ(store_->GetJob("waiting")->state(), v1::QUEUED);
}

// A store write of a running job fails: the job stops and ends FAILED with
// the store's message (the fault is gone by the time it is recorded), and
// the runner runs the next job.
TEST_F(JobRunnerTest, StoreErrorFailsTheJobAndTheRunnerGoesOn) {
  std::atomic<bool> faulty{false};
  std::string faulty_id;
  std::mutex id_mutex;
  store_->SetWriteFaultForTesting([&](std::string_view id) {
    std::lock_guard lock(id_mutex);
    return faulty && id == faulty_id;
  });
  script_.on_cancel = [&](const std::string& name) {
    if (name == "victim") faulty = false;  // the store recovers
  };
  MakeRunner(1);
  runner_->Start();
  const std::string victim = runner_->Submit(Spec("victim")).id();
  {
    std::lock_guard lock(id_mutex);
    faulty_id = victim;
  }
  WaitStored(victim, [](const v1::Job& j) { return j.state() == v1::RUNNING; });
  faulty = true;
  const v1::Job failed = WaitTerminal(victim);
  EXPECT_EQ(failed.state(), v1::FAILED);
  EXPECT_NE(failed.message().find("injected write fault"), std::string::npos) << failed.message();
  // Every event up to the terminal one is stored, without a gap.
  const auto events = store_->ReadEvents(victim, 1, 1'000'000);
  ASSERT_EQ(events.size(), failed.last_sequence());
  for (std::size_t i = 0; i < events.size(); ++i) EXPECT_EQ(events[i].sequence(), i + 1);

  script_.block = false;
  const std::string next = runner_->Submit(Spec("next")).id();
  EXPECT_EQ(WaitTerminal(next).state(), v1::SUCCEEDED);
}

// A store that stays broken for a job: its end cannot be recorded, which is
// logged; nothing terminates and the next job runs.
TEST_F(JobRunnerTest, PermanentStoreErrorIsLoggedAndTheRunnerGoesOn) {
  std::atomic<bool> faulty{false};
  std::string faulty_id;
  std::mutex id_mutex;
  store_->SetWriteFaultForTesting([&](std::string_view id) {
    std::lock_guard lock(id_mutex);
    return faulty && id == faulty_id;
  });
  MakeRunner(1);
  runner_->Start();
  const std::string victim = runner_->Submit(Spec("victim")).id();
  {
    std::lock_guard lock(id_mutex);
    faulty_id = victim;
  }
  WaitStored(victim, [](const v1::Job& j) { return j.state() == v1::RUNNING; });
  faulty = true;
  // The worker gives the job up; then the next job runs on the same worker.
  script_.block = false;
  const std::string next = runner_->Submit(Spec("next")).id();
  EXPECT_EQ(WaitTerminal(next).state(), v1::SUCCEEDED);
  EXPECT_EQ(store_->GetJob(victim)->state(), v1::RUNNING);  // the last it could store
  EXPECT_EQ(hub_->pending_bytes(victim), 0u);               // nothing left queued
  runner_->Drain(0ms);
  // At the next start it is found RUNNING and marked INTERRUPTED.
  faulty = false;
  runner_.reset();
  MakeRunner(1);
  EXPECT_EQ(runner_->Recover().first, 1u);
  EXPECT_EQ(store_->GetJob(victim)->state(), v1::INTERRUPTED);
}

// A request meets a store error: UNAVAILABLE (StoreError is Unavailable).
// The cancel stays queued for the store and is recorded once it works.
TEST_F(JobRunnerTest, CancelOfAQueuedJobThatCannotBeStoredIsUnavailable) {
  MakeRunner(1);  // not started: jobs stay queued
  const std::string id = runner_->Submit(Spec("q")).id();
  store_->SetWriteFaultForTesting([](std::string_view) { return true; });
  EXPECT_THROW(runner_->Cancel(id), Unavailable);
  EXPECT_THROW(runner_->Submit(Spec("r")), Unavailable);
  EXPECT_EQ(store_->GetJob(id)->state(), v1::QUEUED);
  store_->SetWriteFaultForTesting({});
  EXPECT_EQ(WaitTerminal(id).state(), v1::CANCELLED);
  EXPECT_EQ(runner_->queued(), 0u);
}

}  // namespace
}  // namespace railstab::jobs
