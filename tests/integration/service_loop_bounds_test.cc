// Specs that used to tie up a worker for good: a lateral gain of 1e306 and a
// loop delay of 2 s at 1 kHz (2000 commands in the delay line). Both are now
// rejected before any work, through the CLI (`submit` and `run`) and the C++
// client, with a status and a message that names the field, its value and the
// bound; the server stays SERVING and the next job runs. A spec within the
// bounds whose closed loop diverges still ends, and the next job runs.
#include <cmath>

#include <gtest/gtest.h>

#include "harness.h"
#include "health_check.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

using namespace std::chrono_literals;

struct Bounded {
  const char* label;
  std::string json;
  grpc::StatusCode code;
  const char* code_name;
  std::vector<std::string> needles;  // each must appear in the message
};

const std::vector<Bounded>& Cases() {
  static const std::vector<Bounded> cases = {
      {"simulation gain", SimulationSpec(1, R"("controller": {"lateral": {"kp": 1e306}})"),
       grpc::StatusCode::INVALID_ARGUMENT, "INVALID_ARGUMENT",
       {"linear_simulation.controller.lateral.kp", "1e+306", "[-100000000, 100000000]"}},
      {"simulation delay",
       SimulationSpec(1, R"("sample_time": 0.001, "controller": {"delay": 2.0})"),
       grpc::StatusCode::RESOURCE_EXHAUSTED, "RESOURCE_EXHAUSTED",
       {"linear_simulation.controller.delay (2 s)", "linear_simulation.sample_time (0.001 s)",
        "2000 commands", "at most 250"}},
      {"analysis gain", R"({"linear_analysis": {"controller": {"lateral": {"kp": 1e306}}}})",
       grpc::StatusCode::INVALID_ARGUMENT, "INVALID_ARGUMENT",
       {"linear_analysis.controller.lateral.kp", "1e+306", "[-100000000, 100000000]"}},
      {"analysis delay",
       R"({"linear_analysis": {"sample_time": 0.001, "controller": {"delay": 2.0}}})",
       grpc::StatusCode::RESOURCE_EXHAUSTED, "RESOURCE_EXHAUSTED",
       {"linear_analysis.controller.delay (2 s)", "linear_analysis.sample_time (0.001 s)",
        "2000 commands", "at most 250"}},
      {"optimisation delay",
       R"({"optimisation": {"case": {"duration": 1, "sample_time": 0.001,
           "controller": {"delay": 2.0}}, "population": 8, "generations": 1}})",
       grpc::StatusCode::RESOURCE_EXHAUSTED, "RESOURCE_EXHAUSTED",
       {"optimisation.case.controller.delay (2 s)", "optimisation.case.sample_time (0.001 s)",
        "2000 commands", "at most 250"}},
  };
  return cases;
}

void ExpectNamed(const std::string& message, const Bounded& c, const std::string& via) {
  for (const auto& needle : c.needles) {
    EXPECT_NE(message.find(needle), std::string::npos)
        << c.label << " via " << via << ": '" << needle << "' not in: " << message;
  }
}

// SERVING, and a short simulation submitted now succeeds.
void ExpectHealthyAndWorking(ServerProcess& server, const std::string& after) {
  auto connection = server.Connect();
  EXPECT_EQ(client::CheckHealth(connection.channel(), 10s), client::Health::kServing) << after;
  const CliResult health = RunCli({"health", "--server", server.address()});
  EXPECT_EQ(health.exit_code, 0) << after << ": " << health.out << health.err;
  EXPECT_EQ(health.out, "SERVING\n") << after;
  const v1::Job next = SubmitJson(connection, SimulationSpec(0.2));
  std::vector<v1::JobEvent> events;
  EXPECT_EQ(WaitForTerminalState(connection, next.id(), 60s, &events), v1::SUCCEEDED)
      << after << ": " << client::GetJob(connection, next.id()).message();
}

TEST(ServiceLoopBounds, OutOfBoundGainsAndDelaysAreRejectedAndTheServerKeepsWorking) {
  ServerProcess server(MakeTempDir("loop-bounds"), {"--workers", "1"});
  auto connection = server.Connect();
  const auto dir = MakeTempDir("loop-bounds-specs");
  for (std::size_t i = 0; i < Cases().size(); ++i) {
    const Bounded& c = Cases()[i];
    const auto file = dir / ("spec" + std::to_string(i) + ".json");
    WriteText(file, c.json);

    const CliResult submit = RunCli({"submit", file.string(), "--server", server.address()});
    EXPECT_EQ(submit.exit_code, 2) << c.label << ": " << submit.out << submit.err;
    EXPECT_NE(submit.err.find(std::string("rejected (") + c.code_name + ")"), std::string::npos)
        << c.label << ": " << submit.err;
    ExpectNamed(submit.err, c, "submit");
    ExpectHealthyAndWorking(server, std::string(c.label) + " via submit");

    const CliResult run = RunCli({"run", file.string(), "--server", server.address(), "--out",
                                  (dir / ("out" + std::to_string(i))).string()});
    EXPECT_EQ(run.exit_code, 2) << c.label << ": " << run.out << run.err;
    EXPECT_NE(run.err.find(std::string("rejected (") + c.code_name + ")"), std::string::npos)
        << c.label << ": " << run.err;
    ExpectNamed(run.err, c, "run");
    ExpectHealthyAndWorking(server, std::string(c.label) + " via run");

    try {
      const v1::Job job = SubmitJson(connection, c.json);
      ADD_FAILURE() << c.label << ": accepted as job " << job.id();
    } catch (const client::RpcError& e) {
      EXPECT_EQ(e.code, c.code) << c.label << ": " << e.what();
      ExpectNamed(e.what(), c, "the client");
    }
    ExpectHealthyAndWorking(server, std::string(c.label) + " via the client");
  }
  // Only the check jobs were ever queued: three per case, all SUCCEEDED.
  v1::ListJobsRequest request;
  v1::ListJobsResponse response;
  auto context = connection.Context();
  client::Check(connection.stub().ListJobs(context.get(), request, &response));
  EXPECT_EQ(response.jobs_size(), static_cast<int>(3 * Cases().size()));
  for (const auto& job : response.jobs()) {
    EXPECT_EQ(job.kind(), "linear_simulation") << job.id();
    EXPECT_EQ(job.state(), v1::SUCCEEDED) << job.id() << ": " << job.message();
  }
}

// The paper case with kp = 1e8 (the bound itself) and 30 ms delay for 8 s:
// valid, but the closed loop diverges. The run ends on its own and
// SUCCEEDS: the state overflows (y_f reaches infinity, so y_s and phi_s are
// NaN) and the eigenvalue check reports the loop unstable.
TEST(ServiceLoopBounds, DivergingClosedLoopWithinTheBoundsEndsAndTheNextJobRuns) {
  ServerProcess server(MakeTempDir("diverging"), {"--workers", "1"});
  auto connection = server.Connect();
  const std::string spec = R"({"name": "diverging", "linear_simulation": {
      "bogie": {"preset": "paper"}, "speed": 100, "duration": 8, "sample_time": 0.001,
      "controller": {"lateral": {"kp": 1e8, "ki": 42.933, "kd": 0.730}, "delay": 0.03}}})";
  const v1::Job job = SubmitJson(connection, spec);
  std::vector<v1::JobEvent> events;
  const v1::JobState state = WaitForTerminalState(connection, job.id(), 90s, &events);
  const v1::Job done = client::GetJob(connection, job.id());
  ASSERT_EQ(state, v1::SUCCEEDED) << done.message();
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  ASSERT_TRUE(done.summary().has_linear_simulation());
  EXPECT_FALSE(done.summary().linear_simulation().stable());
  EXPECT_FALSE(done.summary().linear_simulation().stability().stable());
  EXPECT_GT(done.summary().linear_simulation().stability().spectral_radius(), 1);
  EXPECT_TRUE(std::isnan(done.summary().linear_simulation().y_s()));
  EXPECT_TRUE(std::isnan(done.summary().linear_simulation().phi_s()));
  bool warned = false;
  for (const auto& e : events) {
    warned |= e.has_log() && e.log().text().find("UNSTABLE") != std::string::npos;
  }
  EXPECT_TRUE(warned) << "no 'closed loop UNSTABLE' log line";
  ExpectHealthyAndWorking(server, "the diverging run");
}

}  // namespace
}  // namespace railstab::testing
