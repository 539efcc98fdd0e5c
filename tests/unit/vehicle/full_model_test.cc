// The FULL model (23 DOF: LATERAL + z and pitch of the car body and of each
// frame, docs/vehicle.md, "Bodies and degrees of freedom") against hand
// results from the cheng_full preset: the static wheel loads, the car body's
// bounce frequency on its two suspension stages, and the lateral modes,
// which left-right symmetry decouples from the vertical ones at the centred
// equilibrium, so they must be the LATERAL model's.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "vehicle/vehicle_linearise.h"
#include "vehicle/vehicle_model.h"

namespace railstab {
namespace {

constexpr double kG = 9.81;

VehicleModelConfig Full() {
  VehicleModelConfig c;  // cheng_full
  c.dof = VehicleDof::kFull;
  return c;
}

TEST(VehicleFullModelTest, AtRestEachWheelCarriesAnEighthOfTheWeightAndNothingAccelerates) {
  const VehicleModel model(Full(), 50);  // no track set: straight and level
  ASSERT_EQ(model.dof(), 23);
  const VehicleParameters& p = model.config().parameters;
  // By hand: car body, two frames and four wheelsets on eight wheels,
  // (37200 + 2 x 2328 + 4 x 1639) kg x g / 8 = 59 365 N for cheng_full.
  const double wheel_load = (p.carbody_mass + 2 * p.frame_mass + 4 * p.wheelset_mass) * kG / 8;
  ASSERT_NEAR(wheel_load, 59365.2, 0.1);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(model.states());
  Eigen::VectorXd dx(model.states());
  VehicleOutputs out;
  ASSERT_FALSE(model.Derivative(0, x.data(), {}, dx.data(), &out));
  for (int w = 0; w < 4; ++w) {
    for (int s = 0; s < 2; ++s) {
      // The normal force's vertical part on a level track. (Q, the rail's
      // whole vertical force, also holds the vertical part of the creep
      // force that the tread's spin drives: +51 N here.)
      const WheelOutputs& wheel = out.wheels[w][s];
      EXPECT_NEAR(wheel.normal * std::cos(wheel.contact_angle), wheel_load, 1e-9 * wheel_load)
          << "wheelset " << w + 1 << (s == 0 ? " left" : " right");
    }
  }
  // The suspension's preloads carry the weights exactly: z = pitch = 0 is
  // the vertical equilibrium (a wrong preload or arm would accelerate the
  // car body or a frame here; 1e-9 m/s^2 is 1e-10 g).
  for (Body b : {Body::kCarBody, Body::kFrame1, Body::kFrame2}) {
    for (Coordinate c : {Coordinate::kZ, Coordinate::kPitch, Coordinate::kY, Coordinate::kRoll, Coordinate::kYaw}) {
      const int i = model.Index(b, c);
      ASSERT_GE(i, 0);
      EXPECT_NEAR(dx(model.dof() + i), 0, 1e-9) << model.StateName(i);
    }
  }
}

TEST(VehicleFullModelTest, CarBodyBounceFrequencyIsTheTwoStageSuspensionsClosedForm) {
  // Undamped vertical suspension, so the mode's frequency is the natural one.
  VehicleModelConfig config = Full();
  VehicleParameters& p = config.parameters;
  p.primary_vertical_damping = 0;
  p.secondary_vertical_damping = 0;
  // Bounce, both frames alike: 4 air springs k_s under the car body (M), 2
  // per frame (m), each frame on 4 axle-box springs k_p whose lower ends (the
  // wheelsets on the rails) do not move vertically:
  //   M z_c'' = -4 k_s (z_c - z_f),   m z_f'' = -2 k_s (z_f - z_c) - 4 k_p z_f,
  // so M m w^4 - (M (2 k_s + 4 k_p) + 4 k_s m) w^2 + 16 k_s k_p = 0; the car
  // body's mode is the lower root (0.706 Hz for cheng_full).
  const double M = p.carbody_mass, m = p.frame_mass;
  const double ks = p.air_spring_vertical_stiffness, kp = p.primary_vertical_stiffness;
  const double b = M * (2 * ks + 4 * kp) + 4 * ks * m;
  const double w2 = (b - std::sqrt(b * b - 4 * M * m * 16 * ks * kp)) / (2 * M * m);
  const double expected_hz = std::sqrt(w2) / (2 * std::numbers::pi);
  ASSERT_NEAR(expected_hz, 0.706, 1e-3);
  // sqrt(k_eq / M) with the stages in series (frames massless) is 4.4e-4
  // off: the check below tells the two apart.
  const double massless_frames_hz =
      std::sqrt(2 * (2 * ks * 4 * kp) / (2 * ks + 4 * kp) / M) / (2 * std::numbers::pi);
  ASSERT_GT(std::abs(massless_frames_hz / expected_hz - 1), 4e-4);

  int found = 0;
  for (const VehicleMode& mode : VehicleModes(config, 50, true)) {
    if (mode.dominant != "z_carbody") continue;
    ++found;
    EXPECT_NEAR(mode.frequency_hz, expected_hz, 1e-6 * expected_hz);  // the Jacobian's differences: ~1e-9
    EXPECT_LT(std::abs(mode.damping_ratio), 1e-6);  // no vertical damper, and nothing couples in
  }
  EXPECT_EQ(found, 1);
}

TEST(VehicleFullModelTest, LateralModesAndCriticalSpeedAreTheLateralModels) {
  VehicleModelConfig lateral = Full();
  lateral.dof = VehicleDof::kLateral;
  for (double speed : {50.0, 100.0}) {
    const VehicleModel full_model(Full(), speed), lateral_model(lateral, speed);
    const auto eigenvalues = [](const VehicleModel& model) {
      const Eigen::MatrixXd J = NumericalJacobian(model, Eigen::VectorXd::Zero(model.states()), 0.0);
      return Eigen::VectorXcd(Eigen::EigenSolver<Eigen::MatrixXd>(J, false).eigenvalues());
    };
    const Eigen::VectorXcd full = eigenvalues(full_model), lat = eigenvalues(lateral_model);
    ASSERT_EQ(full.size(), lat.size() + 12);  // + z and pitch of three bodies, and their rates
    // Every LATERAL eigenvalue is one of FULL's (the other 12 are vertical).
    for (int i = 0; i < lat.size(); ++i) {
      double nearest = INFINITY;
      for (int j = 0; j < full.size(); ++j) nearest = std::min(nearest, std::abs(full(j) - lat(i)));
      EXPECT_LT(nearest, 1e-5 * std::max(std::abs(lat(i)), 1.0)) << "speed " << speed << ", lambda " << lat(i);
    }
  }
  const std::optional<double> vf = VehicleLinearCriticalSpeed(Full(), 20, 300, 5, 1e-3);
  const std::optional<double> vl = VehicleLinearCriticalSpeed(lateral, 20, 300, 5, 1e-3);
  ASSERT_TRUE(vl.has_value());
  ASSERT_TRUE(vf.has_value());
  EXPECT_GT(*vl, 20);  // a crossing inside the scan, not a mode unstable from the start
  EXPECT_NEAR(*vf, *vl, 2e-3);
}

}  // namespace
}  // namespace railstab
