// Vehicle runs: the two SUNDIALS integrators agree, the run reports a
// physical failure instead of producing NaN, and bad specs name the field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "adapter/vehicle_conversion.h"
#include "core/errors.h"
#include "vehicle/vehicle_simulation.h"

namespace railstab {
namespace {

VehicleSimulationConfig Cone(VehicleIntegratorKind kind) {
  VehicleSimulationConfig c;
  c.model.preset = "conical";
  c.model.parameters = VehicleParameters::FromPreset("preset", "conical");
  c.model.contact.creep_model = CreepModel::kLinear;
  c.speed = 80;
  c.duration = 3;
  c.settle_time = 1;
  c.integrator.kind = kind;
  return c;
}

TEST(VehicleSimulationTest, Rk4AgreesWithCvodeOnTheIndices) {
  const RunControl control;
  const VehicleSimulationResult cvode = RunVehicleSimulation(Cone(VehicleIntegratorKind::kCvode), control);
  const VehicleSimulationResult rk4 = RunVehicleSimulation(Cone(VehicleIntegratorKind::kRk4), control);
  ASSERT_TRUE(cvode.complete) << cvode.failure;
  ASSERT_TRUE(rk4.complete) << rk4.failure;
  for (const char* key : {"rms_bogie_lateral_acceleration", "rms_bogie_yaw_acceleration",
                          "rms_bogie_lateral_displacement", "rms_carbody_lateral_displacement",
                          "ride_index_lateral", "y_s", "phi_s"}) {
    const double a = cvode.summary.at(key), b = rk4.summary.at(key);
    EXPECT_GT(a, 0) << key;
    EXPECT_NEAR(b, a, 0.01 * a) << key;
  }
}

TEST(VehicleSimulationTest, CvodeConvergesAsTheToleranceTightens) {
  const RunControl control;
  VehicleSimulationConfig loose = Cone(VehicleIntegratorKind::kCvode), tight = loose, tighter = loose;
  loose.integrator.relative_tolerance = 1e-4;
  tight.integrator.relative_tolerance = 1e-6;
  tighter.integrator.relative_tolerance = 1e-8;
  tighter.integrator.tolerance_scale = 1e-2;
  const double a = RunVehicleSimulation(loose, control).summary.at("y_s");
  const double b = RunVehicleSimulation(tight, control).summary.at("y_s");
  const double c = RunVehicleSimulation(tighter, control).summary.at("y_s");
  EXPECT_LT(std::abs(b - c), std::abs(a - c) + 1e-12);
  EXPECT_NEAR(b, c, 1e-3 * c);
}

TEST(VehicleSimulationTest, AStraightTrackLeavesTheVehicleAtRest) {
  // The preloads balance the weights exactly: with no irregularity nothing
  // moves (a preload or arm error would show here as a drift).
  VehicleSimulationConfig c = Cone(VehicleIntegratorKind::kCvode);
  c.track.source = TrackConfig::Source::kNone;
  const VehicleSimulationResult r = RunVehicleSimulation(c, RunControl{});
  ASSERT_TRUE(r.complete);
  EXPECT_LT(r.summary.at("rms_bogie_lateral_displacement"), 1e-9);
}

// A spec that names no channel runs on alignment and cross-level (plus the
// vertical in FULL; BOGIE6 keeps the linear model's alignment alone): the
// track's roll is the cross-level spectrum (phases seed + 2) over the rail
// base, its alignment the alignment spectrum, read back at 25 mm nodes by a
// cubic Hermite (so to ~1e-6 of the signal between nodes).
TEST(VehicleSimulationTest, ASpecWithoutChannelsRunsOnAlignmentAndCrossLevel) {
  using C = TrackChannel;
  EXPECT_EQ(DefaultTrackChannels(VehicleDof::kLateral), (std::vector<C>{C::kAlignment, C::kCrossLevel}));
  EXPECT_EQ(DefaultTrackChannels(VehicleDof::kFull), (std::vector<C>{C::kAlignment, C::kCrossLevel, C::kVertical}));
  EXPECT_EQ(DefaultTrackChannels(VehicleDof::kBogie6), std::vector<C>{C::kAlignment});

  VehicleSimulationConfig c = Cone(VehicleIntegratorKind::kCvode);
  ASSERT_TRUE(c.channels.empty());
  const VehicleModel model(c.model, c.speed);
  const auto track = BuildVehicleTrack(c, model);
  const auto alignment = c.track.Build("track", C::kAlignment);
  const auto cross_level = c.track.Build("track", C::kCrossLevel);
  double roll_sd = 0, alignment_sd = 0;
  for (int i = 0; i < 2000; ++i) {
    const double s = 0.1 * i;
    roll_sd += std::pow(cross_level->Value(s) / kRailBase, 2);
    alignment_sd += std::pow(alignment->Value(s), 2);
  }
  roll_sd = std::sqrt(roll_sd / 2000);
  alignment_sd = std::sqrt(alignment_sd / 2000);
  ASSERT_GT(roll_sd, 0);
  for (double s : {0.0, 3.21, 57.77, 123.4}) {
    const TrackPoint p = track->At(s);
    EXPECT_NEAR(p.roll, cross_level->Value(s) / kRailBase, 1e-5 * roll_sd) << "s = " << s;
    EXPECT_NEAR(p.alignment, alignment->Value(s), 1e-5 * alignment_sd) << "s = " << s;
    EXPECT_EQ(p.vertical, 0.0);
  }
  // Named channels are taken as they are.
  c.channels = {C::kAlignment};
  EXPECT_EQ(BuildVehicleTrack(c, model)->At(57.77).roll, 0.0);
}

v1::VehicleSimulation Spec(const char* json_like_field, double value) {
  v1::VehicleSimulation s;
  s.set_duration(2);
  s.set_settle_time(1);
  if (std::string(json_like_field) == "speed") s.set_speed(value);
  if (std::string(json_like_field) == "back_to_back") s.mutable_contact()->set_back_to_back(value);
  if (std::string(json_like_field) == "gauge") s.mutable_contact()->set_gauge(value);
  return s;
}

TEST(VehicleSimulationTest, BadSpecsNameTheField) {
  const ServiceLimits limits;
  auto message = [&](const v1::VehicleSimulation& s) {
    try {
      jobs::ValidatedVehicleSimulation("vehicle_simulation", s, limits);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(Spec("speed", 0)).find("vehicle_simulation.speed"), std::string::npos);
  EXPECT_NE(message(Spec("speed", -5)).find("vehicle_simulation.speed"), std::string::npos);
  EXPECT_NE(message(Spec("back_to_back", 1.2)).find("back_to_back"), std::string::npos);
  EXPECT_NE(message(Spec("gauge", 2.0)).find("gauge"), std::string::npos);
  v1::VehicleSimulation preset = Spec("speed", 50);
  preset.set_preset("no_such_preset");
  EXPECT_NE(message(preset).find("vehicle_simulation.preset"), std::string::npos);
  v1::VehicleSimulation parameter = Spec("speed", 50);
  (*parameter.mutable_parameters())["frame_mas"] = 1;
  EXPECT_NE(message(parameter).find("frame_mas"), std::string::npos);
  v1::VehicleSimulation negative = Spec("speed", 50);
  (*negative.mutable_parameters())["frame_mass"] = -1;
  EXPECT_NE(message(negative).find("frame_mass"), std::string::npos);
  v1::VehicleSimulation file = Spec("speed", 50);
  file.mutable_contact()->set_wheel_profile("no_such_profile");
  EXPECT_NE(message(file).find("contact.wheel_profile"), std::string::npos);
}

TEST(VehicleSimulationTest, AFlangeContactBeyondTheTablesFailsWithTheWheelsetAndTime) {
  // A large track offset drives the wheelset beyond the +/-20 mm tables:
  // the run stops with the wheelset and time named and no NaN in its rows.
  VehicleSimulationConfig c;
  c.speed = 100;
  c.duration = 3;
  c.settle_time = 1;
  c.track.spectrum.amplitude_scale = 20;
  const VehicleSimulationResult r = RunVehicleSimulation(c, RunControl{});
  ASSERT_FALSE(r.failure.empty());
  EXPECT_NE(r.failure.find("wheelset"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("at t ="), std::string::npos) << r.failure;
  EXPECT_FALSE(r.stable);
  for (const auto& column : r.series.values) {
    for (double v : column) ASSERT_TRUE(std::isfinite(v));
  }
}

}  // namespace
}  // namespace railstab

namespace railstab {
namespace {

TEST(VehicleSimulationTest, ARunResumedFromItsFinalStateContinuesTheSameMotion) {
  // Passive, straight track, a disturbed start: 2 s + 2 s from the state at
  // 2 s ends where one 4 s run ends (to the integrator's tolerance), which
  // is what the bifurcation diagram's continuation relies on.
  VehicleSimulationConfig c = Cone(VehicleIntegratorKind::kCvode);
  c.track.source = TrackConfig::Source::kNone;
  c.integrator.relative_tolerance = 1e-9;
  // The motion has decayed to about 1e-5 m at 4 s: atol (1e-8 m by
  // default) is tightened with it so that 1e-5 of it is within the
  // integrator's tolerance (the first run's end state is CVODE's interpolant
  // between its own steps).
  c.integrator.tolerance_scale = 1e-4;
  const VehicleModel model(c.model, c.speed);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(model.states());
  x0(model.Index(Body::kWheelset1, Coordinate::kY)) = 0.002;
  c.initial_state = x0;
  c.duration = 4;
  const VehicleSimulationResult whole = RunVehicleSimulation(c, RunControl{});
  c.duration = 2;
  const VehicleSimulationResult first = RunVehicleSimulation(c, RunControl{});
  c.initial_state = first.final_state;
  const VehicleSimulationResult second = RunVehicleSimulation(c, RunControl{});
  ASSERT_TRUE(whole.complete && first.complete && second.complete);
  const double scale = whole.final_state.head(model.dof()).cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-6);  // still moving: the comparison means something
  EXPECT_LT((second.final_state - whole.final_state).head(model.dof()).cwiseAbs().maxCoeff(), 1e-5 * scale);
}

}  // namespace
}  // namespace railstab

namespace railstab {
namespace {

// The commands change at every sample of a controlled run. CVODE carries its
// multistep history across each jump (ending each sample on a stop time)
// instead of restarting at order 1; the run must give what a restart at
// every change gives with tolerances a hundred times tighter (rtol 1e-9,
// atol / 100, the reference), as closely as the former strategy did at the
// default tolerances.
TEST(VehicleSimulationTest, AControlledRunCarriesTheSolverHistoryAcrossCommandChanges) {
  VehicleSimulationConfig c = Cone(VehicleIntegratorKind::kCvode);
  ControllerConfig pid;
  pid.lateral = {188.627, 42.933, 0.730};
  pid.delay = 0.03;
  c.controller = pid;
  VehicleSimulationConfig former = c, reference = c;
  former.integrator.reinitialise_on_command_change = true;
  reference.integrator.reinitialise_on_command_change = true;
  reference.integrator.relative_tolerance = 1e-9;
  reference.integrator.tolerance_scale = 1e-2;
  const VehicleSimulationResult ours = RunVehicleSimulation(c, RunControl{});
  const VehicleSimulationResult old = RunVehicleSimulation(former, RunControl{});
  const VehicleSimulationResult ref = RunVehicleSimulation(reference, RunControl{});
  ASSERT_TRUE(ours.complete && old.complete && ref.complete);
  // The former strategy restarts at every change (each sample once the delay
  // line delivers commands); ours at most once, where the commands first move
  // after the free-running passive start.
  EXPECT_GT(old.statistics.restarts, 2000);
  EXPECT_LE(ours.statistics.restarts, 1);
  for (const char* key : {"rms_bogie_lateral_acceleration", "rms_bogie_yaw_acceleration",
                          "rms_bogie_lateral_displacement", "rms_carbody_lateral_displacement",
                          "ride_index_lateral", "y_s", "phi_s"}) {
    const double r = ref.summary.at(key), a = ours.summary.at(key), b = old.summary.at(key);
    ASSERT_GT(r, 0) << key;
    // The former strategy was off by up to 1.6e-3 here; ours by up to 6e-4.
    EXPECT_NEAR(a, r, 1e-3 * r) << key << ": former strategy " << b;
  }
  // The force history itself, sample by sample.
  const auto column = [](const VehicleSimulationResult& r, const std::string& name) {
    for (std::size_t i = 0; i < r.series.columns.size(); ++i) {
      if (r.series.columns[i] == name) return r.series.values[i];
    }
    ADD_FAILURE() << "no column " << name;
    return std::vector<double>{};
  };
  for (const char* name : {"F_front1", "F_rear1", "y_frame1", "yaw_frame1"}) {
    const std::vector<double> a = column(ours, name), b = column(old, name), r = column(ref, name);
    ASSERT_EQ(a.size(), r.size());
    double scale = 0, ours_error = 0, old_error = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      scale = std::max(scale, std::abs(r[i]));
      ours_error = std::max(ours_error, std::abs(a[i] - r[i]));
      old_error = std::max(old_error, std::abs(b[i] - r[i]));
    }
    // Former: up to 1.3e-3 of the largest value; ours: up to 8e-4.
    EXPECT_LT(ours_error, 2e-3 * scale) << name << ": former strategy " << old_error / scale;
  }
}

}  // namespace
}  // namespace railstab
