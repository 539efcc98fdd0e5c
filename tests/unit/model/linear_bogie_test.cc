// Matrices of the linear bogie against a case derived by hand from the
// equations of docs/model.md, and the kinematic hunting of a
// free wheelset (Klingel) from its eigenvalues.
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "model/linear_bogie.h"

namespace railstab {
namespace {

// Round numbers so every entry below is computed by hand.
BogieParameters HandCase() {
  BogieParameters p;
  p.wheelset_mass = 1000;
  p.wheelset_yaw_inertia = 500;
  p.frame_mass = 2000;
  p.frame_yaw_inertia = 3000;
  p.primary_longitudinal_stiffness = 100;
  p.primary_lateral_stiffness = 10;
  p.secondary_longitudinal_stiffness = 4;
  p.secondary_lateral_stiffness = 3;
  p.secondary_longitudinal_damping = 8;
  p.secondary_lateral_damping = 5;
  p.primary_half_spacing = 2;
  p.secondary_half_spacing = 0.5;
  p.half_wheelbase = 1.5;
  p.wheel_radius = 0.5;
  p.conicity = 0.25;
  p.contact_half_distance = 0.8;
  p.longitudinal_creep_coefficient = 1000;
  p.lateral_creep_coefficient = 600;
  p.gravitational_lateral_stiffness = 7;
  p.gravitational_yaw_stiffness = 9;
  p.actuator_lever_arm = 2;
  return p;
}

TEST(LinearBogieTest, MatricesMatchHandDerivedCase) {
  const LinearBogie b(HandCase(), 20, InputModel::kContact);
  // M = diag(m_w, I_w, m_w, I_w, m_f, I_f)
  EXPECT_EQ(b.M().diagonal(), (Eigen::Matrix<double, 6, 1>() << 1000, 500, 1000, 500, 2000, 3000).finished());
  // C: 2 f22 / v = 60, 2 l0^2 f11 / v = 2 * 0.64 * 1000 / 20 = 64, c_sy = 5,
  // l2^2 c_sx = 0.25 * 8 = 2.
  Eigen::Matrix<double, 6, 1> c;
  c << 60, 64, 60, 64, 5, 2;
  EXPECT_TRUE(b.C().diagonal().isApprox(c, 1e-14));
  EXPECT_EQ((b.C() - Eigen::Matrix<double, 6, 6>(b.C().diagonal().asDiagonal())).norm(), 0);
  // a = 2 lambda l0 f11 / r0 = 2 * 0.25 * 0.8 * 1000 / 0.5 = 800; l1^2 k_px = 400;
  // psi_f: l2^2 k_sx + 2 l1^2 k_px + 2 b^2 k_py = 1 + 800 + 45 = 846.
  Eigen::Matrix<double, 6, 6> K;
  K << 17, -1200, 0, 0, -10, -15,
       800, 409, 0, 0, 0, -400,
       0, 0, 17, -1200, -10, 15,
       0, 0, 800, 409, 0, -400,
       -10, 0, -10, 0, 23, 0,
       -15, -400, 15, -400, 0, 846;
  EXPECT_TRUE(b.K().isApprox(K, 1e-14)) << b.K();
  // CONTACT input: lateral (2 f22 / v) e' + k_gy e, yaw a e.
  Eigen::Matrix<double, 6, 2> Ed = Eigen::Matrix<double, 6, 2>::Zero(), Ev = Ed;
  Ed(0, 0) = 7;
  Ed(1, 0) = 800;
  Ed(2, 1) = 7;
  Ed(3, 1) = 800;
  Ev(0, 0) = 60;
  Ev(2, 1) = 60;
  EXPECT_TRUE(b.E_d().isApprox(Ed, 1e-14));
  EXPECT_TRUE(b.E_v().isApprox(Ev, 1e-14));
  // Actuators at +l_m and -l_m: same force, opposite moments.
  Eigen::Matrix<double, 6, 2> B = Eigen::Matrix<double, 6, 2>::Zero();
  B(4, 0) = 1;
  B(5, 0) = 2;
  B(4, 1) = 1;
  B(5, 1) = -2;
  EXPECT_EQ(b.B(), B);
  EXPECT_DOUBLE_EQ(b.TrailingLag(), 3.0 / 20);
}

TEST(LinearBogieTest, PaperInputModelIsPrimaryStiffnessOnWheelsetLateral) {
  const LinearBogie b(HandCase(), 20, InputModel::kPaper);
  Eigen::Matrix<double, 6, 2> Ed = Eigen::Matrix<double, 6, 2>::Zero();
  Ed(0, 0) = 10;
  Ed(2, 1) = 10;
  EXPECT_EQ(b.E_d(), Ed);
  EXPECT_EQ(b.E_v().norm(), 0);
}

TEST(LinearBogieTest, FreeWheelsetHuntsAtKlingelFrequency) {
  // With no primary suspension the wheelsets are free; at low speed their
  // inertia is negligible and they hunt kinematically with wavelength
  // L = 2 pi sqrt(r0 l0 / lambda), i.e. at v / L. The inertial correction is
  // of order (v / v_crit)^2, below 1e-3 at 2 m/s.
  BogieParameters p = BogieParameters::Paper();
  p.primary_longitudinal_stiffness = 0;
  p.primary_lateral_stiffness = 0;
  const double v = 2.0;
  const LinearBogie b(p, v, InputModel::kContact);
  Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(b.StateMatrix()));
  const double L = 2 * std::numbers::pi *
                   std::sqrt(p.wheel_radius * p.contact_half_distance / p.conicity);
  int hunting = 0;
  for (int i = 0; i < 12; ++i) {
    const auto s = es.eigenvalues()[i];
    if (s.imag() > 1e-9 && std::abs(s.real()) < 0.05 * s.imag()) {
      ++hunting;
      EXPECT_NEAR(s.imag() / (2 * std::numbers::pi), v / L, 1e-3 * v / L);
    }
  }
  EXPECT_EQ(hunting, 2);  // one per wheelset
}

TEST(LinearBogieTest, RejectsBadParametersNamingTheField) {
  BogieParameters p;
  p.frame_mass = -3;
  try {
    LinearBogie b(p, 100, InputModel::kContact, "linear_simulation.bogie");
    FAIL() << "accepted a negative mass";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "linear_simulation.bogie.frame_mass must be > 0, got -3");
  }
  p = BogieParameters{};
  p.conicity = std::nan("");
  EXPECT_THROW(LinearBogie(p, 100, InputModel::kContact), InvalidArgument);
  p = BogieParameters{};
  p.primary_lateral_stiffness = -1;
  try {
    LinearBogie b(p, 100, InputModel::kContact);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("bogie.primary_lateral_stiffness must be >= 0"),
              std::string::npos);
  }
  EXPECT_THROW(LinearBogie(BogieParameters{}, 0, InputModel::kContact), InvalidArgument);
  EXPECT_THROW(BogieParameters::FromPreset("bogie.preset", "nope"), InvalidArgument);
  EXPECT_THROW(ParseInputModel("input_model", "contact"), InvalidArgument);
}

TEST(LinearBogieTest, PresetsDifferOnlyInCreep) {
  const auto a = BogieParameters::Paper();
  const auto k = BogieParameters::FromPreset("bogie.preset", "kalker_70kN");
  EXPECT_EQ(a.longitudinal_creep_coefficient, 2.0e7);
  EXPECT_EQ(k.longitudinal_creep_coefficient, 1.14e7);
  EXPECT_EQ(k.lateral_creep_coefficient, 1.03e7);
  EXPECT_EQ(a.frame_mass, k.frame_mass);
}

}  // namespace
}  // namespace railstab
