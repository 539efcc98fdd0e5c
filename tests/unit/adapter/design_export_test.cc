// A selected optimisation design exported as a vehicle_simulation spec: the
// result is a valid vehicle spec that carries the design and the case's
// loop, speed and track; anything else is refused saying why.
#include <gtest/gtest.h>

#include "adapter/design_export.h"
#include "adapter/hil_conversion.h"
#include "adapter/spec_json.h"
#include "adapter/vehicle_conversion.h"
#include "core/errors.h"

namespace railstab::jobs {
namespace {

v1::Job FinishedOptimisation(bool separate) {
  v1::Job job;
  job.set_id("j-42");
  job.set_kind("optimisation");
  job.set_state(v1::SUCCEEDED);
  *job.mutable_spec() = ParseJobSpecJson(R"({"optimisation": {
      "case": {"speed": 97.5, "sample_time": 0.001,
               "track": {"spectrum": "GERMAN_HIGH", "seed": 9, "amplitude_scale": 0.5},
               "controller": {"delay": 0.025, "derivative_filter_time": 0.002},
               "actuator": {"model": "INERTIAL", "moving_mass": 80, "stroke_limit": 0.03}},
      "population": 8, "generations": 1}})");
  job.mutable_spec()->mutable_optimisation()->set_separate_gains(separate);
  v1::SelectedGains* g = job.mutable_summary()->mutable_optimisation()->mutable_selected();
  g->set_kp(1.5);
  g->set_ki(0.25);
  g->set_kd(99);
  g->set_kp_yaw(separate ? 7 : 1.5);
  g->set_ki_yaw(separate ? 0 : 0.25);
  g->set_kd_yaw(separate ? 33 : 99);
  return job;
}

TEST(DesignExport, VehicleSpecCarriesTheDesignAndTheCase) {
  for (const bool separate : {false, true}) {
    const v1::JobSpec spec = ExportDesign(FinishedOptimisation(separate), "vehicle_simulation");
    ASSERT_TRUE(spec.has_vehicle_simulation());
    const v1::VehicleSimulation& v = spec.vehicle_simulation();
    // The vehicle kind accepts it as it stands.
    const VehicleSimulationConfig config =
        ValidatedVehicleSimulation("vehicle_simulation", v, ServiceLimits{});
    ASSERT_TRUE(config.controller.has_value());
    EXPECT_EQ(config.speed, 97.5);
    EXPECT_EQ(config.controller->delay, 0.025);
    EXPECT_EQ(config.controller->derivative_filter_time, 0.002);
    EXPECT_EQ(config.controller->lateral.kp, 1.5);
    EXPECT_EQ(config.controller->lateral.ki, 0.25);
    EXPECT_EQ(config.controller->lateral.kd, 99);
    EXPECT_EQ(config.controller->shared_gains, !separate);
    EXPECT_EQ(config.controller->yaw_gains().kp, separate ? 7 : 1.5);
    EXPECT_EQ(config.controller->yaw_gains().kd, separate ? 33 : 99);
    EXPECT_EQ(config.track.spectrum.seed, 9u);
    EXPECT_EQ(config.track.spectrum.amplitude_scale, 0.5);
    EXPECT_EQ(v.actuator().model(), v1::VehicleActuator::INERTIAL);
    EXPECT_EQ(v.actuator().moving_mass(), 80);
    EXPECT_EQ(v.actuator().stroke_limit(), 0.03);
    EXPECT_NE(spec.name().find("j-42"), std::string::npos);
  }
}

// As a hil_session: the paper's topology on the named rig, accepted by the
// session kind against that rig's profile; the PID in the adapter unless
// the case has a derivative filter, which the adapter's PID has not.
TEST(DesignExport, HilSessionInThePapersTopologyOnTheRig) {
  v1::HilRigs rigs;
  auto* rig = rigs.add_rigs();
  rig->set_id("bogie-rig-1");
  rig->set_kind(v1::HilRig::EMULATOR);
  for (const bool filtered : {true, false}) {
    v1::Job job = FinishedOptimisation(true);
    if (!filtered)
      job.mutable_spec()->mutable_optimisation()->mutable_case_()->mutable_controller()->clear_derivative_filter_time();
    const v1::JobSpec spec = ExportDesign(job, "hil_session", "bogie-rig-1");
    ASSERT_TRUE(spec.has_hil_session());
    const v1::HilSession& h = spec.hil_session();
    HilSessionJobConfig config = ValidatedHilSession("hil_session", h, ServiceLimits{});
    ASSERT_NE(ApplyRig("hil_session", rigs, h, config), nullptr);
    const hil::SessionConfig& c = config.session;
    EXPECT_EQ(c.plant, hil::SessionPlant::kVehicle);
    EXPECT_EQ(c.pid_in_adapter(), !filtered);
    ASSERT_TRUE(c.controller.has_value());
    EXPECT_EQ(c.controller->lateral.kd, 99);
    EXPECT_EQ(c.controller->yaw_gains().kp, 7);
    EXPECT_EQ(c.controller->delay, 0);
    EXPECT_EQ(c.channels[0].mode, hil::ChannelMode::kHardware);
    EXPECT_EQ(c.channels[2].mode, hil::ChannelMode::kHardware);
    EXPECT_EQ(c.channels[2].adapter_channel, 1);
    EXPECT_EQ(c.channels[1].mode, hil::ChannelMode::kIdealDelayed);
    EXPECT_DOUBLE_EQ(c.channels[3].delay, 0.025);  // the case's loop delay
    EXPECT_EQ(c.period(), 0.001);
  }
}

TEST(DesignExport, RefusesWhatHasNoDesignSayingWhy) {
  auto message = [](const v1::Job& job, std::string_view as) {
    try {
      ExportDesign(job, as);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  v1::Job job = FinishedOptimisation(false);
  EXPECT_NE(message(job, "sweep").find("--as must be one of: vehicle_simulation, hil_session"),
            std::string::npos);
  EXPECT_NE(message(job, "hil_session").find("--as hil_session needs --rig ID"), std::string::npos);
  job.set_state(v1::CANCELLED);
  EXPECT_NE(message(job, "vehicle_simulation").find("CANCELLED, not SUCCEEDED"),
            std::string::npos);
  job = FinishedOptimisation(false);
  job.mutable_summary()->mutable_optimisation()->clear_selected();
  job.mutable_summary()->mutable_optimisation()->set_note("no candidate met the constraints");
  EXPECT_NE(message(job, "vehicle_simulation").find("no candidate met the constraints"),
            std::string::npos);
  job.set_kind("linear_simulation");
  job.mutable_spec()->mutable_linear_simulation();
  EXPECT_NE(message(job, "vehicle_simulation").find("is a linear_simulation job"),
            std::string::npos);
}

}  // namespace
}  // namespace railstab::jobs
