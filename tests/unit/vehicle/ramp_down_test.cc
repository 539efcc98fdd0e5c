// The nonlinear critical speed by ramp-down (docs/vehicle.md), passive and
// with the controller on. With all gains zero the controller's path carries
// no force, so the controlled ramp-down (the vehicle simulation's loop in
// pieces, the speed falling) must find the passive ramp-down's speed, which
// integrates the vehicle directly: two different paths through the code.
#include <gtest/gtest.h>

#include "vehicle/vehicle_analysis.h"

namespace railstab {
namespace {

VehicleAnalysisConfig RampDown(bool controlled) {
  VehicleAnalysisConfig c;
  VehicleAnalysisConfig::CriticalSpeed cs;
  cs.speed_start = 130;
  cs.deceleration = 4;  // fast, so that the test runs in seconds: the speed is not quasi-static here
  cs.speed_min = 20;
  cs.controlled = controlled;
  c.critical_speed = cs;
  if (controlled) {
    ControllerConfig zero;
    zero.lateral = {0, 0, 0};
    c.controller = zero;
  }
  return c;
}

TEST(VehicleRampDown, WithZeroGainsTheControlledRampDownFindsThePassiveSpeed) {
  const VehicleAnalysisResult passive = AnalyseVehicle(RampDown(false), {});
  const VehicleAnalysisResult controlled = AnalyseVehicle(RampDown(true), {});
  ASSERT_TRUE(passive.critical_speed_nonlinear) << passive.critical_speed_note;
  ASSERT_TRUE(controlled.critical_speed_nonlinear) << controlled.critical_speed_note;
  // Found below the start and above the floor: the limit cycle existed and died out.
  EXPECT_LT(*passive.critical_speed_nonlinear, 128);
  EXPECT_GT(*passive.critical_speed_nonlinear, 20);
  // One-second windows at 4 m/s^2: the two agree to a window.
  EXPECT_NEAR(*controlled.critical_speed_nonlinear, *passive.critical_speed_nonlinear, 4.0 + 1e-9);
  EXPECT_GE(controlled.ramp.size(), 3u);
}

}  // namespace
}  // namespace railstab
