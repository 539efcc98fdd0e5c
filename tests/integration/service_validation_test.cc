// Every class of invalid spec is rejected before any work, with a message
// naming the field, through the CLI (exit 2) and the C++ client (status).
#include <gtest/gtest.h>

#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

struct BadSpec {
  const char* label;
  std::string json;
  std::string field;  // must appear in the message
  grpc::StatusCode code = grpc::StatusCode::INVALID_ARGUMENT;
};

class ServiceValidation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new ServerProcess(MakeTempDir("validation"), {"--workers", "1"});
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static ServerProcess* server_;
};
ServerProcess* ServiceValidation::server_ = nullptr;

TEST_F(ServiceValidation, EveryInvalidSpecClassIsRejectedNamingTheField) {
  const auto dir = MakeTempDir("bad-specs");
  WriteText(dir / "short.csv", "distance,alignment\n-5,0\n10,0.001\n");
  const std::vector<BadSpec> cases = {
      {"non-positive mass", SimulationSpec(1, R"("bogie": {"frame_mass": -3})"),
       "linear_simulation.bogie.frame_mass"},
      {"zero mass in analysis", R"({"linear_analysis": {"bogie": {"wheelset_mass": 0}}})",
       "linear_analysis.bogie.wheelset_mass"},
      {"NaN", SimulationSpec(1, R"("bogie": {"conicity": "NaN"})"), "linear_simulation.bogie.conicity"},
      {"negative delay", SimulationSpec(1, R"("controller": {"delay": -0.01})"),
       "linear_simulation.controller.delay"},
      {"population", R"({"optimisation": {"case": {"duration": 1}, "population": 10}})",
       "optimisation.population"},
      {"too-short track file", SimulationSpec(1, R"("track": {"file": "short.csv"})"),
       "linear_simulation.track"},
      {"too many samples", SimulationSpec(1000, R"("sample_time": 0.0001)"),
       "linear_simulation.duration", grpc::StatusCode::RESOURCE_EXHAUSTED},
      {"duration beyond limit", SimulationSpec(1e6), "linear_simulation.duration",
       grpc::StatusCode::RESOURCE_EXHAUSTED},
      {"unknown field", SimulationSpec(1, R"("bogie": {"frame_mas": 3})"), "frame_mas"},
      {"yaw gains with shared gains", SimulationSpec(1, R"("controller": {"yaw": {"kp": 1}})"),
       "linear_simulation.controller.yaw"},
      {"no kind", R"({"name": "nothing"})", "linear_simulation"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const BadSpec& c = cases[i];
    const auto file = dir / ("spec" + std::to_string(i) + ".json");
    WriteText(file, c.json);
    const CliResult r = RunCli({"submit", file.string(), "--server", server_->address()});
    EXPECT_EQ(r.exit_code, 2) << c.label << ": " << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << c.label << ": " << r.err;
    if (c.code == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      EXPECT_NE(r.err.find("RESOURCE_EXHAUSTED"), std::string::npos) << c.label << ": " << r.err;
    }
  }
  // Nothing was queued.
  const CliResult list = RunCli({"list", "--server", server_->address()});
  EXPECT_EQ(list.out, "");
}

TEST_F(ServiceValidation, ClientSeesStatusCodes) {
  auto connection = server_->Connect();
  try {
    SubmitJson(connection, SimulationSpec(1, R"("bogie": {"frame_mass": -3})"));
    ADD_FAILURE() << "accepted";
  } catch (const client::RpcError& e) {
    EXPECT_EQ(e.code, grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(std::string(e.what()), "linear_simulation.bogie.frame_mass must be > 0, got -3");
  }
  try {
    SubmitJson(connection, SimulationSpec(1000, R"("sample_time": 0.0001)"));
    ADD_FAILURE() << "accepted";
  } catch (const client::RpcError& e) {
    EXPECT_EQ(e.code, grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  try {
    client::GetJob(connection, "nosuchjob");
    ADD_FAILURE() << "found";
  } catch (const client::RpcError& e) {
    EXPECT_EQ(e.code, grpc::StatusCode::NOT_FOUND);
  }
  const CliResult status = RunCli({"status", "nosuchjob", "--server", server_->address()});
  EXPECT_EQ(status.exit_code, 3);
}

TEST(ServiceLimits, FullQueueIsResourceExhausted) {
  ServerProcess server(MakeTempDir("queue"), {"--workers", "1", "--max-queued", "1"});
  auto connection = server.Connect();
  const v1::Job running =
      SubmitJson(connection, SimulationSpec(1999, R"("track": {"harmonics": 200})"));
  ASSERT_TRUE(WatchUntil(
      connection, running.id(),
      [](const v1::JobEvent& e) {
        return e.has_state_change() && e.state_change().state() == v1::RUNNING;
      },
      std::chrono::seconds(60)));
  SubmitJson(connection, SimulationSpec(0.5));  // fills the queue
  try {
    SubmitJson(connection, SimulationSpec(0.5));
    ADD_FAILURE() << "accepted beyond the queue limit";
  } catch (const client::RpcError& e) {
    EXPECT_EQ(e.code, grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_NE(std::string(e.what()).find("queue is full"), std::string::npos);
  }
  // It was still running through all of the above: it ends CANCELLED.
  client::CancelJob(connection, running.id());
  EXPECT_EQ(WaitForTerminalState(connection, running.id(), std::chrono::seconds(60)),
            v1::CANCELLED);
}

}  // namespace
}  // namespace railstab::testing
