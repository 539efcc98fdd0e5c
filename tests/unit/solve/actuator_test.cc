// The inertial actuator (paper eqs. 3-8) against its closed-form transfer
// functions on a blocked base, and its reaction on the frame.
#include <cmath>
#include <complex>
#include <numbers>

#include <gtest/gtest.h>

#include "solve/continuous_plant.h"

namespace railstab {
namespace {

ActuatorConfig Inertial() {
  ActuatorConfig a;
  a.model = ActuatorModel::kInertial;
  a.moving_mass = 40;
  a.natural_frequency_hz = 4;
  a.damping_ratio = 0.3;
  a.force_feedback_gain = 5;
  return a;
}

// A frame so heavy that its mount does not move: the blocked base.
LinearBogie BlockedBase() {
  BogieParameters p;
  p.frame_mass = 1e16;
  p.frame_yaw_inertia = 1e16;
  return LinearBogie(p, 100, InputModel::kContact);
}

std::complex<double> ForceResponse(const ContinuousPlant& p, double w, int out, int in) {
  using Mat = Eigen::MatrixXcd;
  const std::complex<double> s(0, w);
  const Mat sI_A = s * Mat::Identity(p.n, p.n) - p.A.cast<std::complex<double>>();
  const Mat G = p.C_f.cast<std::complex<double>>() *
                    sI_A.partialPivLu().solve(p.B_c.cast<std::complex<double>>()) +
                p.D_f.cast<std::complex<double>>();
  return G(out, in);
}

TEST(InertialActuatorTest, BlockedBaseForceTransferIsTheClosedForm) {
  const ActuatorConfig a = Inertial();
  const ContinuousPlant p = MakePlant(BlockedBase(), a);
  const double wp = 2 * std::numbers::pi * a.natural_frequency_hz;
  const double h = a.force_feedback_gain, xi = a.damping_ratio;
  for (double f : {0.5, 2.0, 4.0, 10.0, 40.0}) {
    const double w = 2 * std::numbers::pi * f;
    const std::complex<double> s(0, w);
    // F_t / F_c = h s^2 / ((1 + h) s^2 + 2 xi w_p s + w_p^2)
    const std::complex<double> expected = h * s * s / ((1 + h) * s * s + 2 * xi * wp * s + wp * wp);
    const std::complex<double> got = ForceResponse(p, w, 0, 0);
    EXPECT_NEAR(std::abs(got - expected), 0, 1e-9 * std::abs(expected)) << f;
    EXPECT_NEAR(std::abs(ForceResponse(p, w, 0, 1)), 0, 1e-9);  // actuators independent
  }
}

TEST(InertialActuatorTest, ForceOnFrameIsMinusMassTimesAbsoluteAcceleration) {
  // F_t = -m_p (z'' + y_m''), checked on the rows of A for arbitrary states.
  const ActuatorConfig a = Inertial();
  const LinearBogie bogie(BogieParameters::Paper(), 100, InputModel::kContact);
  const ContinuousPlant p = MakePlant(bogie, a);
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(16, -1, 1.3);
  const Eigen::Vector2d fc(120, -75);
  const Eigen::VectorXd qd = p.A * q + p.B_c * fc;
  const double lm = bogie.parameters().actuator_lever_arm;
  const double ym_dd[2] = {qd(10) + lm * qd(11), qd(10) - lm * qd(11)};
  const Eigen::Vector2d ft = p.C_f * q + p.D_f * fc;
  for (int j = 0; j < 2; ++j) {
    const double absolute = qd(14 + j) + ym_dd[j];
    EXPECT_NEAR(ft(j), -a.moving_mass * absolute, 1e-9 * std::abs(ft(j)));
  }
  // ... and the frame feels exactly that force through B.
  const Eigen::Matrix<double, 6, 1> frame_force =
      bogie.M() * qd.segment<6>(6) + bogie.C() * q.segment<6>(6) + bogie.K() * q.head<6>();
  EXPECT_NEAR((frame_force - bogie.B() * ft).norm(), 0, 1e-6 * frame_force.norm());
}

TEST(InertialActuatorTest, IdealActuatorPassesTheCommand) {
  const ContinuousPlant p =
      MakePlant(LinearBogie(BogieParameters::Paper(), 100, InputModel::kContact), ActuatorConfig{});
  EXPECT_EQ(p.n, 12);
  EXPECT_EQ(p.D_f, Eigen::MatrixXd::Identity(2, 2));
  EXPECT_EQ(p.C_f.norm(), 0);
}

}  // namespace
}  // namespace railstab
