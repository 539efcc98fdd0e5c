// From design to verification through the real server and CLI: a constrained
// optimisation's selected design, exported with `railstab export --as
// vehicle_simulation`, runs as it stands on the nonlinear vehicle with the
// design's gains; a job with nothing to export is refused with exit 2.
#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

TEST(ServiceExport, SelectedDesignRunsOnTheVehicleAsExported) {
  ServerProcess server(MakeTempDir("export"), {"--workers", "1"});
  const auto dir = MakeTempDir("export-run");
  WriteText(dir / "opt.json", R"({"name": "margin optimisation", "optimisation": {
      "case": {"duration": 1, "speed": 90}, "population": 16, "generations": 2, "seed": 3,
      "objective_mode": "SPECTRAL", "min_damping_ratio": 0.03, "validation_seeds": [21, 22]}})");
  const CliResult opt = RunCli({"run", (dir / "opt.json").string(), "--server", server.address(),
                                "--out", (dir / "opt").string()});
  ASSERT_EQ(opt.exit_code, 0) << opt.err;
  v1::OptimisationSummary summary;
  jobs::ParseJson("summary.json", ReadText(dir / "opt" / "summary.json"), &summary);
  ASSERT_TRUE(summary.has_selected());
  EXPECT_GE(summary.selected().least_damping_ratio(), 0.03);
  EXPECT_EQ(summary.validation().seeds(), 2u);
  EXPECT_FALSE(ReadText(dir / "opt" / "validation.csv").empty());
  const std::string id = JobIdFromRunLog(opt.err);
  ASSERT_FALSE(id.empty()) << opt.err;

  const CliResult exported = RunCli({"export", id, "--as", "vehicle_simulation", "--out",
                                     (dir / "verify.json").string(), "--server", server.address()});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const v1::JobSpec spec = jobs::ParseJobSpecJson(ReadText(dir / "verify.json"));
  ASSERT_TRUE(spec.has_vehicle_simulation());
  EXPECT_EQ(spec.vehicle_simulation().speed(), 90);
  EXPECT_EQ(spec.vehicle_simulation().controller().lateral().kp(), summary.selected().kp());
  EXPECT_EQ(spec.vehicle_simulation().controller().lateral().kd(), summary.selected().kd());

  // Shortened only to keep the test short; the spec is otherwise as exported.
  v1::JobSpec shorter = spec;
  shorter.mutable_vehicle_simulation()->set_duration(1.5);
  shorter.mutable_vehicle_simulation()->set_settle_time(0.5);
  WriteText(dir / "verify-short.json", jobs::ToJson(shorter));
  const CliResult vehicle = RunCli({"run", (dir / "verify-short.json").string(), "--server",
                                    server.address(), "--out", (dir / "vehicle").string()},
                                   std::chrono::seconds(300));
  EXPECT_EQ(vehicle.exit_code, 0) << vehicle.err;

  // Nothing to export: the vehicle job itself.
  const std::string vehicle_id = JobIdFromRunLog(vehicle.err);
  const CliResult refused = RunCli({"export", vehicle_id, "--as", "vehicle_simulation", "--server",
                                    server.address()});
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("only an optimisation's selected design can be exported"),
            std::string::npos)
      << refused.err;
  const CliResult wrong_kind = RunCli({"export", id, "--as", "sweep", "--server", server.address()});
  EXPECT_EQ(wrong_kind.exit_code, 2);
  EXPECT_NE(wrong_kind.err.find("--as must be one of: vehicle_simulation, hil_session"), std::string::npos)
      << wrong_kind.err;
  const CliResult no_rig = RunCli({"export", id, "--as", "hil_session", "--server", server.address()});
  EXPECT_EQ(no_rig.exit_code, 2);
  EXPECT_NE(no_rig.err.find("--as hil_session needs --rig ID"), std::string::npos) << no_rig.err;
}

}  // namespace
}  // namespace railstab::testing
