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

bool WaitForState(client::Connection& connection, const std::string& id, v1::JobState state,
                  std::chrono::milliseconds timeout = 20s) {
  return WaitUntil([&] { return StateOf(connection, id) == state; }, timeout);
}

TEST(ServiceLifecycle, CancelStopsARunningJobWithinOneSecond) {
  ServerProcess server(MakeTempDir("cancel"), {"--workers", "1"});
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, kLongSpec);
  ASSERT_TRUE(WaitUntil([&] { return client::GetJob(connection, job.id()).progress() > 0; }, 20s));
  const auto start = std::chrono::steady_clock::now();
  const CliResult cancel = RunCli({"cancel", job.id(), "--server", server.address()});
  EXPECT_EQ(cancel.exit_code, 0) << cancel.err;
  ASSERT_TRUE(WaitForState(connection, job.id(), v1::CANCELLED, 5s));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 1.0);
  // A watcher that comes now sees the whole story, ending CANCELLED.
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
    ASSERT_TRUE(WaitForState(connection, running_id, v1::RUNNING));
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

TEST(ServiceLifecycle, SigtermDrainsRunningJobsAndKeepsQueuedOnes) {
  const auto data = MakeTempDir("drain");
  std::string long_id, short_id, queued_id;
  {
    ServerProcess server(data, {"--workers", "2", "--grace", "3"});
    auto connection = server.Connect();
    long_id = SubmitJson(connection, kLongSpec).id();
    short_id = SubmitJson(connection, SimulationSpec(40)).id();
    queued_id = SubmitJson(connection, SimulationSpec(0.5)).id();
    ASSERT_TRUE(WaitForState(connection, long_id, v1::RUNNING));
    ASSERT_TRUE(WaitForState(connection, short_id, v1::RUNNING));
    ASSERT_EQ(StateOf(connection, queued_id), v1::QUEUED);
    std::thread terminator([&] { EXPECT_EQ(server.Terminate(), 0); });
    // During the grace period: not serving, no new jobs.
    EXPECT_TRUE(WaitUntil(
        [&] { return client::CheckHealth(connection.channel(), 1s) == client::Health::kNotServing; },
        2s));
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
  // The queued job was kept and runs after the restart.
  EXPECT_TRUE(WaitForState(connection, queued_id, v1::SUCCEEDED));
}

}  // namespace
}  // namespace railstab::testing
