// The server stopped while jobs sit in their longest phase: an optimisation
// in the middle of a generation, and a linear analysis in its controlled
// eigenvalues (a speed grid with a 0.2 s loop delay: 200 commands in the
// delay line, so each eigenproblem has some 400 states). kill -9 and a
// restart on the same data: the analysis is INTERRUPTED, never SUCCEEDED; the
// optimisation resumes from its checkpoint to SUCCEEDED. SIGTERM: the server
// exits 0 after its grace, the analysis INTERRUPTED, the optimisation QUEUED
// with its checkpoint and then SUCCEEDED after the restart. Every wait is on
// an event or a state; the timeouts are failure guards only.
#include <gtest/gtest.h>

#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

using namespace std::chrono_literals;

// 40 generations of a 1200 s case: about 0.3 s a generation on an idle core
// with the batched kernels (12 s in all), far longer than the analysis
// needs to reach its controlled phase (about 1 s). At 120 s the whole run
// took 1.2 s and a Release build finished it before the kill.
const std::string kOptimisation =
    R"({"name": "long optimisation", "optimisation": {"case": {"duration": 1200,
        "track": {"harmonics": 500}}, "population": 24, "generations": 40, "seed": 5}})";
// Passive grid first (fast, progress up to 0.05), then one ~400-state
// eigenproblem per speed of the fine grid (progress 0.05 to 0.85).
const std::string kAnalysis =
    R"({"name": "long analysis", "linear_analysis": {"bogie": {"preset": "paper"},
        "speed_min": 55.56, "speed_max": 125, "speed_step": 0.5, "sample_time": 0.001,
        "frequency_points": 20,
        "controller": {"lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}, "delay": 0.2}}})";

constexpr double kControlledPhaseBegin = 0.05, kControlledPhaseEnd = 0.85;

bool InControlledPhase(const v1::JobEvent& e) {
  return e.has_progress() && e.progress().fraction() > kControlledPhaseBegin + 0.005 &&
         e.progress().fraction() < kControlledPhaseEnd;
}

struct Running {
  std::string optimisation, analysis;
  std::uint32_t last_front = 0;  // the optimisation's last generation seen before the stop
};

// Submits both jobs on a 2-worker server and returns once the analysis has
// reported progress inside its controlled-eigenvalue phase and the
// optimisation has streamed the front of generation 2, neither having ended.
// The analysis lasts far longer than the optimisation needs to get there.
Running SubmitAndReachLongestPhases(ServerProcess& server) {
  auto connection = server.Connect();
  Running r;
  r.analysis = SubmitJson(connection, kAnalysis).id();
  r.optimisation = SubmitJson(connection, kOptimisation).id();
  std::vector<v1::JobEvent> analysis_events, optimisation_events;
  EXPECT_TRUE(WatchUntil(connection, r.analysis, InControlledPhase, 90s, &analysis_events))
      << "the analysis ended (or timed out) before its controlled phase";
  EXPECT_TRUE(WatchUntil(
      connection, r.optimisation,
      [](const v1::JobEvent& e) { return e.has_pareto_front() && e.pareto_front().generation() >= 2; },
      90s, &optimisation_events))
      << "the optimisation ended (or timed out) before generation 2";
  for (const auto& e : optimisation_events) {
    if (e.has_pareto_front()) r.last_front = e.pareto_front().generation();
  }
  // Neither has ended: the analysis, seen now, is still in its controlled phase.
  const v1::Job analysis = client::GetJob(connection, r.analysis);
  EXPECT_EQ(analysis.state(), v1::RUNNING);
  EXPECT_LT(analysis.progress(), kControlledPhaseEnd);
  EXPECT_EQ(client::GetJob(connection, r.optimisation).state(), v1::RUNNING);
  return r;
}

std::vector<v1::JobState> States(const std::vector<v1::JobEvent>& events) {
  std::vector<v1::JobState> states;
  for (const auto& e : events) {
    if (e.has_state_change()) states.push_back(e.state_change().state());
  }
  return states;
}

// The events of the optimisation after the stop: QUEUED (resuming from its
// checkpoint), RUNNING, SUCCEEDED; each generation's front exactly once in
// the whole history, the first new one right after the checkpoint.
void ExpectResumedToSuccess(client::Connection& connection, const std::string& id,
                            const std::string& stop_message) {
  std::vector<v1::JobEvent> all;
  ASSERT_EQ(WaitForTerminalState(connection, id, 110s, &all), v1::SUCCEEDED)
      << client::GetJob(connection, id).message();
  ExpectCompleteHistory(all, 1, v1::SUCCEEDED);
  const auto states = States(all);
  // QUEUED, RUNNING, then after the stop QUEUED (with the checkpoint), RUNNING, SUCCEEDED.
  ASSERT_GE(states.size(), 5u);
  const std::vector<v1::JobState> tail(states.end() - 3, states.end());
  EXPECT_EQ(tail, (std::vector<v1::JobState>{v1::QUEUED, v1::RUNNING, v1::SUCCEEDED}));
  EXPECT_EQ(std::count(states.begin(), states.end(), v1::INTERRUPTED), 0);
  const v1::JobEvent* requeued = nullptr;
  for (const auto& e : all) {
    if (e.has_state_change() && e.state_change().state() == v1::QUEUED) requeued = &e;
  }
  ASSERT_NE(requeued, nullptr);
  EXPECT_NE(requeued->state_change().message().find(stop_message), std::string::npos)
      << requeued->state_change().message();
  EXPECT_NE(requeued->state_change().message().find("resumes after its checkpoint of generation"),
            std::string::npos)
      << requeued->state_change().message();
  std::vector<std::uint32_t> generations;
  for (const auto& e : all) {
    if (e.has_pareto_front()) generations.push_back(e.pareto_front().generation());
  }
  std::vector<std::uint32_t> expected(41);
  for (std::uint32_t g = 0; g <= 40; ++g) expected[g] = g;
  EXPECT_EQ(generations, expected);  // none repeated, none skipped
}

void ExpectInterrupted(client::Connection& connection, const std::string& id) {
  const v1::Job job = client::GetJob(connection, id);
  EXPECT_EQ(job.state(), v1::INTERRUPTED) << job.message();
  const auto events = CollectEvents(connection, id);
  ExpectCompleteHistory(events, 1, v1::INTERRUPTED);
  for (const auto& e : events) {
    EXPECT_FALSE(e.has_state_change() && e.state_change().state() == v1::SUCCEEDED);
    EXPECT_FALSE(e.has_summary()) << "an interrupted analysis has no summary";
  }
}

TEST(ServiceInterruption, KillNineInTheLongestPhases) {
  const auto data = MakeTempDir("interrupt-kill");
  Running r;
  {
    ServerProcess server(data, {"--workers", "2"});
    r = SubmitAndReachLongestPhases(server);
    ASSERT_FALSE(::testing::Test::HasFailure());
    server.Kill();
  }
  ServerProcess server(data, {"--workers", "2"});
  auto connection = server.Connect();
  ExpectInterrupted(connection, r.analysis);
  ExpectResumedToSuccess(connection, r.optimisation, "the server stopped while the job ran");
  // Nothing was left behind: a new job runs.
  const v1::Job next = SubmitJson(connection, SimulationSpec(0.2));
  EXPECT_EQ(WaitForTerminalState(connection, next.id(), 60s), v1::SUCCEEDED);
}

TEST(ServiceInterruption, SigtermInTheLongestPhases) {
  const auto data = MakeTempDir("interrupt-term");
  Running r;
  {
    ServerProcess server(data, {"--workers", "2", "--grace", "1"});
    r = SubmitAndReachLongestPhases(server);
    ASSERT_FALSE(::testing::Test::HasFailure());
    // The grace (1 s) is far shorter than either job's remaining work: both
    // are stopped, each at its next cancellation check. 60 s: a failure guard.
    EXPECT_EQ(server.Terminate(60s), 0) << ReadText(data / "server.err");
  }
  ServerProcess server(data, {"--workers", "2"});
  auto connection = server.Connect();
  ExpectInterrupted(connection, r.analysis);
  ExpectResumedToSuccess(connection, r.optimisation, "the server shut down while the job ran");
  const v1::Job next = SubmitJson(connection, SimulationSpec(0.2));
  EXPECT_EQ(WaitForTerminalState(connection, next.id(), 60s), v1::SUCCEEDED);
}

}  // namespace
}  // namespace railstab::testing
