// Kinematic hunting of a free wheelset (Klingel): at low speed, where the
// wheelset's inertia is negligible against the creep forces, a wheelset with
// conicity lambda, rolling radius r0 and contact half distance l0 sways with
// wavelength L = 2 pi sqrt(r0 l0 / lambda), i.e. at the frequency v / L.
// The reference is the closed form and a 4x4 system assembled
// here from the textbook equations, not the program's output.
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "analysis/linear_analysis.h"
#include "model/linear_bogie.h"

namespace railstab {
namespace {

constexpr double kPi = std::numbers::pi;

// Bogie with the wheelsets cut loose from the frame: with k_px = k_py = 0 the
// wheelset rows of K keep only the creep terms (docs/model.md), so each wheelset
// is a free wheelset.
BogieParameters FreeWheelsets() {
  BogieParameters p = BogieParameters::Paper();
  p.primary_longitudinal_stiffness = 0;
  p.primary_lateral_stiffness = 0;
  return p;
}

double KlingelWavelength(const BogieParameters& p) {
  return 2 * kPi * std::sqrt(p.wheel_radius * p.contact_half_distance / p.conicity);
}

// Free wheelset, state [y, psi, y', psi'], linear Kalker creep without spin:
//   m y''   + (2 f22 / v) y'        - 2 f22 psi             = 0
//   I psi'' + (2 l0^2 f11 / v) psi' + (2 lambda l0 f11 / r0) y = 0
Eigen::Vector4cd FreeWheelsetEigenvalues(const BogieParameters& p, double v) {
  const double m = p.wheelset_mass, I = p.wheelset_yaw_inertia;
  const double f11 = p.longitudinal_creep_coefficient, f22 = p.lateral_creep_coefficient;
  const double l0 = p.contact_half_distance;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A(0, 2) = 1;
  A(1, 3) = 1;
  A(2, 1) = 2 * f22 / m;
  A(2, 2) = -2 * f22 / v / m;
  A(3, 0) = -2 * p.conicity * l0 * f11 / p.wheel_radius / I;
  A(3, 3) = -2 * l0 * l0 * f11 / v / I;
  return Eigen::EigenSolver<Eigen::Matrix4d>(A).eigenvalues();
}

// The oscillatory eigenvalue with Im > 0 of smallest modulus.
std::complex<double> SlowestOscillation(const Eigen::VectorXcd& s) {
  std::complex<double> best(0, 0);
  double best_abs = INFINITY;
  for (const auto& si : s) {
    if (si.imag() > 0 && std::abs(si) < best_abs) {
      best = si;
      best_abs = std::abs(si);
    }
  }
  return best;
}

// Speed 3 m/s: the kinematic mode has omega0 = v sqrt(lambda / (r0 l0)) =
// 2.17 rad/s, and inertia enters through eps1 = m omega0 v / (2 f22) = 2.7e-4
// and eps2 = I omega0 v / (2 l0^2 f11) = 2.4e-4. Expanding the characteristic
// equation (m s^2 + c1 s)(I s^2 + c2 s) + 2 f22 a = 0 about s = i omega0 gives
// s = i omega0 + omega0 (eps1 + eps2) / 2 + O(eps^2): the frequency is off
// only at second order (~1e-7), the mode grows with damping ratio
// -(eps1 + eps2) / 2 (the free wheelset is unstable at any speed).
TEST(HuntingTest, FreeWheelsetSwaysAtKlingelFrequency) {
  const BogieParameters p = FreeWheelsets();
  const double v = 3;
  const std::complex<double> s = SlowestOscillation(FreeWheelsetEigenvalues(p, v));
  const double klingel_hz = v / KlingelWavelength(p);
  EXPECT_NEAR(s.imag() / (2 * kPi), klingel_hz, 1e-5 * klingel_hz);

  const double omega0 = 2 * kPi * klingel_hz;
  const double eps1 = p.wheelset_mass * omega0 * v / (2 * p.lateral_creep_coefficient);
  const double eps2 = p.wheelset_yaw_inertia * omega0 * v /
                      (2 * p.contact_half_distance * p.contact_half_distance *
                       p.longitudinal_creep_coefficient);
  EXPECT_NEAR(-s.real() / std::abs(s), -(eps1 + eps2) / 2, 0.02 * (eps1 + eps2) / 2);
}

// LinearBogie with zero primary stiffness must contain the free wheelset's
// eigenvalues, once per wheelset.
TEST(HuntingTest, BogieWithoutPrimarySuspensionHasFreeWheelsetModes) {
  const BogieParameters p = FreeWheelsets();
  for (const double v : {3.0, 30.0, 100.0}) {
    const LinearBogie bogie(p, v, InputModel::kContact);
    const Eigen::Matrix<double, 12, 12> A = bogie.StateMatrix();
    const Eigen::VectorXcd all = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues();
    for (const auto& expected : FreeWheelsetEigenvalues(p, v)) {
      const auto matches = std::count_if(all.begin(), all.end(), [&](const auto& si) {
        return std::abs(si - expected) < 1e-7 * (1 + std::abs(expected));
      });
      EXPECT_EQ(matches, 2) << "speed " << v << " eigenvalue " << expected;
    }
  }
}

// The analysis' passive eigenvalue rows at low speed show the kinematic mode.
TEST(HuntingTest, PassiveAnalysisRowsShowKinematicFrequency) {
  LinearAnalysisConfig c;
  c.bogie = FreeWheelsets();
  c.speed_min = c.speed_max = 3;
  c.speed = 3;
  const LinearAnalysisResult r = AnalyseLinear(c);
  const double klingel_hz = 3 / KlingelWavelength(c.bogie);
  int found = 0;
  for (const EigenvalueRow& row : r.eigenvalues) {
    ASSERT_EQ(row.system, "passive");
    if (std::abs(row.frequency_hz - klingel_hz) < 1e-5 * klingel_hz) {
      ++found;
      EXPECT_LT(row.damping_ratio, 0);  // the free wheelset hunts unstably
    }
  }
  EXPECT_EQ(found, 4);  // two wheelsets, conjugate pairs
  // Unstable at the only speed of the range: reported as speed_min, noted.
  ASSERT_TRUE(r.critical_speed_passive.has_value());
  EXPECT_EQ(*r.critical_speed_passive, 3);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes.front().find("already unstable at speed_min"), std::string::npos);
}

}  // namespace
}  // namespace railstab
