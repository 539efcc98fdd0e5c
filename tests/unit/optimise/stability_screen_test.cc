// The Nyquist screen against balanced exact eigenvalues of the sampled-data
// closed loop on random gains of the paper case.
#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "model/linear_bogie.h"
#include "optimise/exact_stability.h"
#include "optimise/stability_screen.h"

namespace railstab {
namespace {

struct Case {
  double delay;
  ActuatorModel actuator;
  double filter;
  bool mixed;  // random gains in [0, 200]^3 give both verdicts
};

// The paper case at 100 m/s with the case's actuator, delay and filter.
struct ScreenCase {
  explicit ScreenCase(const Case& p)
      : plant(MakePlant(LinearBogie(bp, 100, InputModel::kContact), Actuator(p.actuator))),
        k(Controller(p)),
        d(Discretise(plant, 0.001, p.delay)),
        screen(plant, d, k, bp.actuator_lever_arm) {}
  static ActuatorConfig Actuator(ActuatorModel model) {
    ActuatorConfig a;
    a.model = model;
    return a;
  }
  static ControllerConfig Controller(const Case& p) {
    ControllerConfig c;
    c.delay = p.delay;
    c.derivative_filter_time = p.filter;
    return c;
  }
  BogieParameters bp;
  ContinuousPlant plant;
  ControllerConfig k;
  DiscretePlant d;
  StabilityScreen screen;
};

class ScreenTest : public ::testing::TestWithParam<Case> {};

TEST_P(ScreenTest, AgreesWithBalancedEigenvalues) {
  const Case p = GetParam();
  const ScreenCase s(p);
  const auto& [bp, plant, k, d, screen] = std::tie(s.bp, s.plant, s.k, s.d, s.screen);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 200);
  int stable = 0, decided = 0;
  for (int i = 0; i < 120; ++i) {
    ControllerConfig c = k;
    c.lateral = {u(rng), i % 4 == 0 ? 0.0 : u(rng), i % 5 == 0 ? 0.05 * u(rng) : u(rng)};
    const ScreenVerdict v = screen.Check(c.lateral, c.yaw_gains());
    const ExactVerdict e = ExactStability(plant, d, c, bp.actuator_lever_arm);
    if (!v.decided) continue;
    ++decided;
    stable += e.stable;
    EXPECT_EQ(v.stable, e.stable) << c.lateral.kp << " " << c.lateral.ki << " " << c.lateral.kd
                                  << " radius " << e.spectral_radius;
  }
  EXPECT_GE(decided, 110);
  if (p.mixed) {
    EXPECT_GT(stable, 10);
    EXPECT_LT(stable, decided - 10);
  } else {
    EXPECT_EQ(stable, decided);  // without delay every gain in the box stabilises
  }
}

// The screen's M (modal or Schur form) against a direct LU solve of the full
// system, over the upper half circle, to 1e-9 of M's largest magnitude (M
// has a double zero at z = 1 with INERTIAL actuators, so relative to each
// point's own size both solves are round-off there).
TEST_P(ScreenTest, ResponseEqualsDirectSolve) {
  const Case p = GetParam();
  const ScreenCase s(p);
  const auto& [bp, plant, k, d, screen] = std::tie(s.bp, s.plant, s.k, s.d, s.screen);
  EXPECT_EQ(screen.modal(), p.actuator == ActuatorModel::kIdeal);
  std::vector<double> thetas;
  for (int i = 0; i < 1000; ++i) thetas.push_back(1e-8 + (3.14159 - 1e-8) * (i + 0.37) / 1000);
  double scale = 0;
  for (const double t : thetas) scale = std::max(scale, screen.DirectResponse(t).cwiseAbs().maxCoeff());
  for (const double t : thetas) {
    const Eigen::Matrix2cd a = screen.Response(t), b = screen.DirectResponse(t);
    EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-9 * scale) << t;
  }
}

// Separate lateral and yaw gains (the general determinant), one channel
// sometimes without integrator (one row weighted by (z-1)/z, the other not).
TEST(ScreenSeparateGains, AgreesWithBalancedEigenvalues) {
  BogieParameters bp;
  LinearBogie bogie(bp, 100, InputModel::kContact);
  const ContinuousPlant plant = MakePlant(bogie, ActuatorConfig{});
  ControllerConfig k;
  k.shared_gains = false;
  const DiscretePlant d = Discretise(plant, 0.001, k.delay);
  const StabilityScreen screen(plant, d, k, bp.actuator_lever_arm);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 200);
  int stable = 0, decided = 0;
  for (int i = 0; i < 120; ++i) {
    ControllerConfig c = k;
    c.lateral = {u(rng), i % 3 == 0 ? 0.0 : u(rng), u(rng)};
    c.yaw = {u(rng), i % 4 == 1 ? 0.0 : u(rng), u(rng)};
    const ScreenVerdict v = screen.Check(c.lateral, c.yaw_gains());
    const ExactVerdict e = ExactStability(plant, d, c, bp.actuator_lever_arm);
    if (!v.decided) continue;
    ++decided;
    stable += e.stable;
    EXPECT_EQ(v.stable, e.stable) << i << " radius " << e.spectral_radius;
  }
  EXPECT_GE(decided, 110);
  EXPECT_GT(stable, 10);
  EXPECT_LT(stable, decided - 10);
}

INSTANTIATE_TEST_SUITE_P(PaperCase, ScreenTest,
                         ::testing::Values(Case{0.03, ActuatorModel::kIdeal, 0, true},
                                           Case{0.0305, ActuatorModel::kIdeal, 0.002, true},
                                           Case{0.03, ActuatorModel::kInertial, 0, true},
                                           Case{0.0, ActuatorModel::kIdeal, 0, false}));

}  // namespace
}  // namespace railstab
