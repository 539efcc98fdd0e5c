// Cancel, kill -9 and restart, SIGTERM drain.
#include <gtest/gtest.h>

#include "harness.h"
#include "health_check.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

using namespace std::chrono_literals;

// Two million samples (the default limit): several seconds of loop and CSV
// writing. Fewer harmonics keep the (not cancellable) track synthesis short.
const std::string kLongSpec = SimulationSpec(1999, R"("track": {"harmonics": 200})");

v1::JobState StateOf(client::Connection& connection, const std::string& id) {
  return client::GetJob(connection, id).state();
}

bool IsProgress(const v1::JobEvent& e) { return e.has_progress() && e.progress().fraction() > 0; }

bool IsRunning(const v1::JobEvent& e) {
  return e.has_state_change() && e.state_change().state() == v1::RUNNING;
}

// The cancel latency is a figure of bench/service_bench.sh, not asserted here.
TEST(ServiceLifecycle, CancelThroughTheCliStopsARunningJob) {
  ServerProcess server(MakeTempDir("cancel"), {"--workers", "1"});
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, kLongSpec);
  // Running and not ended: a progress event came before any terminal one.
  ASSERT_TRUE(WatchUntil(connection, job.id(), IsProgress, 60s));
  const CliResult cancel = RunCli({"cancel", job.id(), "--server", server.address()});
  EXPECT_EQ(cancel.exit_code, 0) << cancel.err;
  // A watcher that comes now sees the whole story, ending CANCELLED.
  std::vector<v1::JobEvent> events;
  ASSERT_EQ(WaitForTerminalState(connection, job.id(), 60s, &events), v1::CANCELLED);
  ExpectCompleteHistory(events, 1, v1::CANCELLED);
  ExpectCompleteHistory(CollectEvents(connection, job.id()), 1, v1::CANCELLED);
  const CliResult status = RunCli({"status", job.id(), "--server", server.address()});
  EXPECT_EQ(status.out.rfind("CANCELLED", 0), 0u) << status.out;
}

TEST(ServiceLifecycle, KillNineKeepsFinishedResultsAndInterruptsTheRunningJob) {
  const auto data = MakeTempDir("kill");
  std::string done_id, running_id, summary_before;
  v1::Job done_before;
  {
    ServerProcess server(data, {"--workers", "1"});
    auto connection = server.Connect();
    done_id = SubmitJson(connection, SimulationSpec(1)).id();
    ExpectCompleteHistory(CollectEvents(connection, done_id), 1, v1::SUCCEEDED);
    done_before = client::GetJob(connection, done_id);
    summary_before = ReadText(data / "jobs" / done_id / "summary.json");
    running_id = SubmitJson(connection, kLongSpec).id();
    // Running and not ended (the watch stops at RUNNING, before any end).
    ASSERT_TRUE(WatchUntil(connection, running_id, IsRunning, 60s));
    server.Kill();
  }
  ServerProcess server(data, {"--workers", "1"});
  auto connection = server.Connect();
  const v1::Job done_after = client::GetJob(connection, done_id);
  EXPECT_EQ(done_after.SerializeAsString(), done_before.SerializeAsString());
  const auto out = MakeTempDir("kill-fetch");
  client::FetchResults(connection, done_id, out);
  EXPECT_EQ(ReadText(out / "summary.json"), summary_before);
  EXPECT_EQ(StateOf(connection, running_id), v1::INTERRUPTED);
  ExpectCompleteHistory(CollectEvents(connection, running_id), 1, v1::INTERRUPTED);
  // It can be resubmitted.
  const CliResult list = RunCli({"list", "--state", "INTERRUPTED", "--server", server.address()});
  EXPECT_NE(list.out.find(running_id), std::string::npos);
}

// Far longer than the grace: a fine speed grid of ~400-state controlled
// eigenproblems (0.2 s delay at 1 kHz); stopped at its next speed.
const std::string kBeyondGraceSpec =
    R"({"name": "beyond grace", "linear_analysis": {"speed_min": 55.56, "speed_max": 125,
        "speed_step": 0.25, "frequency_points": 20,
        "controller": {"lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}, "delay": 0.2}}})";

TEST(ServiceLifecycle, SigtermDrainsRunningJobsAndKeepsQueuedOnes) {
  const auto data = MakeTempDir("drain");
  std::string long_id, short_id, queued_id;
  {
    ServerProcess server(data, {"--workers", "2", "--grace", "10"});
    auto connection = server.Connect();
    long_id = SubmitJson(connection, kBeyondGraceSpec).id();
    // A second or two of work: it has most of it left when SIGTERM comes
    // right after its first progress event, and ends well within the grace.
    short_id = SubmitJson(connection, SimulationSpec(400, R"("track": {"harmonics": 200})")).id();
    queued_id = SubmitJson(connection, SimulationSpec(0.5)).id();
    ASSERT_TRUE(WatchUntil(connection, long_id, IsProgress, 60s));
    ASSERT_TRUE(WatchUntil(connection, short_id, IsProgress, 60s));
    ASSERT_EQ(StateOf(connection, queued_id), v1::QUEUED);
    std::thread terminator([&] { EXPECT_EQ(server.Terminate(90s), 0); });
    // During the grace period: not serving, no new jobs.
    EXPECT_TRUE(WaitUntil(
        [&] { return client::CheckHealth(connection.channel(), 1s) == client::Health::kNotServing; },
        30s));
    try {
      SubmitJson(connection, SimulationSpec(0.5));
      ADD_FAILURE() << "a job was accepted while shutting down";
    } catch (const client::RpcError& e) {
      EXPECT_EQ(e.code, grpc::StatusCode::UNAVAILABLE) << e.what();
    }
    terminator.join();
  }
  ServerProcess server(data, {"--workers", "2"});
  auto connection = server.Connect();
  EXPECT_EQ(StateOf(connection, short_id), v1::SUCCEEDED);
  EXPECT_EQ(StateOf(connection, long_id), v1::INTERRUPTED);
  // The queued job was kept and runs after the restart, once.
  std::vector<v1::JobEvent> events;
  ASSERT_EQ(WaitForTerminalState(connection, queued_id, 60s, &events), v1::SUCCEEDED);
  std::vector<v1::JobState> states;
  for (const auto& e : events) {
    if (e.has_state_change()) states.push_back(e.state_change().state());
  }
  EXPECT_EQ(states, (std::vector<v1::JobState>{v1::QUEUED, v1::RUNNING, v1::SUCCEEDED}));
}

}  // namespace
}  // namespace railstab::testing
