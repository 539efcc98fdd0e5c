// Issue 12's optimisation: stability margins as constraints (the screen on
// the margin region's boundary against exact eigenvalues), constrained
// domination, separate lateral and yaw gains, objectives over several track
// seeds, out-of-sample validation and INERTIAL stroke and coil limits.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "model/linear_bogie.h"
#include "optimise/candidate_evaluator.h"
#include "optimise/exact_stability.h"
#include "optimise/pid_optimisation.h"
#include "optimise/stability_screen.h"
#include "solve/linear_simulation.h"

namespace railstab {
namespace {

constexpr double kPi = std::numbers::pi;

// A mode of damping zeta and natural frequency f_n sampled at T:
// z = exp(s T), s = omega_n (-zeta + i sqrt(1 - zeta^2)).
std::complex<double> SampledMode(double zeta, double fn, double T) {
  const double wn = 2 * kPi * fn;
  return std::exp(std::complex<double>(-zeta * wn, wn * std::sqrt(1 - zeta * zeta)) * T);
}

TEST(ModeDamping, SampledRootGivesBackItsDampingAndFrequency) {
  for (const double zeta : {0.0029, 0.05, 0.3, 0.9}) {
    for (const double fn : {0.5, 16.9, 120.0}) {
      const ModeDamping m = SampledModeDamping(SampledMode(zeta, fn, 1e-3), 1e-3);
      EXPECT_NEAR(m.ratio, zeta, 1e-12) << zeta << " " << fn;
      EXPECT_NEAR(m.frequency_hz, fn * std::sqrt(1 - zeta * zeta), 1e-9 * fn);
    }
  }
  EXPECT_EQ(SampledModeDamping(0.0, 1e-3).ratio, 1);           // a pure delay
  EXPECT_EQ(SampledModeDamping(0.5, 1e-3).ratio, 1);           // a real decaying root
  EXPECT_NEAR(SampledModeDamping(1.5, 1e-3).ratio, -1, 1e-15);  // a real growing root
}

// Outside the region <=> damping below the margin or |z| beyond the radius,
// on random roots of the principal strip.
TEST(ScreenRegion, OutsideMeansTooLittleDampingOrTooLarge) {
  const ScreenRegion region{0.05, 0.999};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi), radius(0.5, 1.05);
  int outside = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::complex<double> z = std::polar(radius(rng), angle(rng));
    const ModeDamping m = SampledModeDamping(z, 1e-3);
    const bool expected = m.ratio < 0.05 || std::abs(z) > 0.999;
    if (std::abs(m.ratio - 0.05) < 1e-9 || std::abs(std::abs(z) - 0.999) < 1e-12) continue;
    EXPECT_EQ(region.Outside(z), expected) << z;
    outside += expected;
  }
  EXPECT_GT(outside, 1000);
  EXPECT_LT(outside, 19000);
  EXPECT_TRUE(ScreenRegion{}.unit_circle());
  EXPECT_DOUBLE_EQ(std::abs(ScreenRegion{0.1, 1}.Boundary(kPi)),
                   std::exp(-0.1 / std::sqrt(1 - 0.01) * kPi));
}

struct MarginCase {
  ActuatorModel actuator;
  ScreenRegion region;
};

class MarginScreenTest : public ::testing::TestWithParam<MarginCase> {};

// The screen on the region's boundary counts the closed-loop roots outside
// the region as the exact eigenvalues do, on random gains of the paper case
// with the 30 ms delay (separate gains on every other candidate).
TEST_P(MarginScreenTest, CountsRootsOutsideTheRegionAsTheExactEigenvalues) {
  const MarginCase p = GetParam();
  BogieParameters bp;
  ActuatorConfig actuator;
  actuator.model = p.actuator;
  const ContinuousPlant plant = MakePlant(LinearBogie(bp, 100, InputModel::kContact), actuator);
  ControllerConfig k;
  k.shared_gains = false;
  const DiscretePlant d = Discretise(plant, 0.001, k.delay);
  const StabilityScreen screen(plant, d, k, bp.actuator_lever_arm, p.region);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 200);
  int decided = 0, inside = 0, outside = 0;
  for (int i = 0; i < 100; ++i) {
    ControllerConfig c = k;
    c.lateral = {u(rng), i % 4 == 0 ? 0.0 : 0.2 * u(rng), u(rng)};
    c.yaw = i % 2 ? c.lateral : PidGains{u(rng), 0.2 * u(rng), u(rng)};
    const ScreenVerdict v = screen.Check(c.lateral, c.yaw_gains());
    const ExactVerdict e = ExactStability(plant, d, c, bp.actuator_lever_arm, p.region);
    if (!v.decided) continue;
    ++decided;
    EXPECT_EQ(v.unstable_poles, e.outside_region)
        << i << ": least damping " << e.least_damping_ratio << " at "
        << e.least_damping_frequency_hz << " Hz, radius " << e.spectral_radius;
    // The exact count agrees with the damping and radius it reports.
    if (e.outside_region == 0) {
      ++inside;
      EXPECT_GE(e.least_damping_ratio, p.region.damping_ratio - 1e-9);
      EXPECT_LE(e.spectral_radius, p.region.radius + 1e-12);
    } else {
      ++outside;
      EXPECT_TRUE(e.least_damping_ratio < p.region.damping_ratio ||
                  e.spectral_radius > p.region.radius);
    }
  }
  EXPECT_GE(decided, 90);
  EXPECT_GT(outside, 5);
  // Inside a radius < 1 hardly any candidate gets: the integrators' and the
  // slowest passive modes stay near z = 1. The counts above still compare.
  if (p.region.radius == 1) {
    EXPECT_GT(inside, 5);
  }
}

INSTANTIATE_TEST_SUITE_P(
    PaperCase, MarginScreenTest,
    ::testing::Values(MarginCase{ActuatorModel::kIdeal, {0.05, 1}},
                      MarginCase{ActuatorModel::kIdeal, {0.02, 0.9995}},
                      MarginCase{ActuatorModel::kIdeal, {0, 0.999}},
                      MarginCase{ActuatorModel::kInertial, {0.05, 1}}));

OptimisationConfig SmallConfig() {
  OptimisationConfig c;
  c.case_config.duration = 1;
  c.case_config.controller = ControllerConfig{};
  c.population = 24;
  c.generations = 5;
  c.seed = 7;
  c.objective_mode = ObjectiveMode::kSpectral;
  return c;
}

FinalReport RunToEnd(PidOptimisation& o) {
  while (!o.Done()) o.Step();
  return o.Result();
}

// Every front member meets the damping margin by the exact check, and the
// margin is binding: without it the same run's front has members below it.
TEST(PidOptimisationConstraints, MarginFrontMeetsTheDampingRatioExactly) {
  OptimisationConfig free = SmallConfig();
  PidOptimisation unconstrained(free);
  const FinalReport a = RunToEnd(unconstrained);
  ASSERT_FALSE(a.pareto.empty());
  double least = 1;
  for (const ParetoPoint& p : a.pareto) {
    ASSERT_FALSE(std::isnan(p.least_damping_ratio));
    least = std::min(least, p.least_damping_ratio);
  }
  ASSERT_LT(least, 0.05) << "the margin would not bind";

  OptimisationConfig c = SmallConfig();
  c.min_damping_ratio = 0.05;
  PidOptimisation constrained(c);
  const FinalReport b = RunToEnd(constrained);
  ASSERT_FALSE(b.pareto.empty());
  const CandidateEvaluator evaluator(c);
  for (const ParetoPoint& p : b.pareto) {
    EXPECT_GE(p.least_damping_ratio, 0.05) << p.kp << " " << p.ki << " " << p.kd;
    // Independently: the exact closed loop of the member's gains.
    const ExactVerdict v = evaluator.Exact({p.kp, p.ki, p.kd, 0, 0, 0});
    EXPECT_EQ(v.least_damping_ratio, p.least_damping_ratio);
    EXPECT_EQ(v.outside_region, 0);
  }
  EXPECT_GE(b.selected.least_damping_ratio, 0.05);
}

TEST(PidOptimisationConstraints, UnreachableMarginEndsWithEmptyFrontAndTheLeastViolation) {
  OptimisationConfig c = SmallConfig();
  c.generations = 2;
  c.min_damping_ratio = 0.9;
  PidOptimisation o(c);
  const FinalReport r = RunToEnd(o);
  EXPECT_TRUE(r.pareto.empty());
  EXPECT_FALSE(r.has_selected);
  ASSERT_TRUE(r.has_least_violation);
  EXPECT_GE(r.least_violation, 1e3);  // roots outside the region, not instability
  EXPECT_LT(r.least_violation, 1e6);
  EXPECT_GT(r.least_violation_margin_roots, 0);
  EXPECT_LT(r.least_violation_point.least_damping_ratio, 0.9);
  EXPECT_EQ(r.hypervolume, 0);
}

// Constrained domination: any feasible candidate outranks any infeasible one
// (even one whose objectives would be better), and less violation wins.
TEST(PidOptimisationConstraints, FeasibleOutranksInfeasibleAndLessViolationWins) {
  Individual feasible, slightly, badly;
  feasible.feasible = true;
  feasible.f = {1e150, 1e150};  // far worse than any real objective
  // (the optimiser's own encoding of infeasible members)
  for (auto [ind, v] : {std::pair{&slightly, 0.5}, std::pair{&badly, 2e6}}) {
    ind->violation = v;
    ind->f = {kInfeasible * (1 + v), kInfeasible * (1 + v)};
  }
  EXPECT_LT(feasible.f[0], slightly.f[0]);
  EXPECT_LT(slightly.f[0], badly.f[0]);
  EXPECT_TRUE(std::isfinite(badly.f[0]));
}

TEST(PidOptimisationConstraints, SeparateGainsSearchSixVariables) {
  OptimisationConfig c = SmallConfig();
  c.separate_gains = true;
  c.kd_yaw_range = {40, 40};  // fixed: every member keeps it exactly
  PidOptimisation o(c);
  const FinalReport r = RunToEnd(o);
  ASSERT_FALSE(r.pareto.empty());
  int different = 0;
  for (const ParetoPoint& p : r.pareto) {
    EXPECT_EQ(p.kd_yaw, 40);
    different += p.kp_yaw != p.kp || p.ki_yaw != p.ki;
    EXPECT_GE(p.kp_yaw, 0);
    EXPECT_LE(p.kp_yaw, 200);
  }
  EXPECT_GT(different, 0);
  // The evaluator applies the yaw gains to the yaw channel.
  const CandidateEvaluator evaluator(c);
  const ControllerConfig k = evaluator.Controller({1, 2, 3, 4, 5, 6});
  EXPECT_FALSE(k.shared_gains);
  EXPECT_EQ(k.yaw_gains().kp, 4);
  EXPECT_EQ(k.yaw_gains().kd, 6);
}

OptimisationConfig TimeConfig() {
  OptimisationConfig c = SmallConfig();
  c.objective_mode = ObjectiveMode::kTimeDomain;
  return c;
}

// Mean and worst over training seeds equal the per-seed runs of independent
// cases combined by hand.
TEST(PidOptimisationRobust, ObjectivesCombineTheSeedsRuns) {
  const Decision x{2, 0.5, 80, 0, 0, 0};
  OptimisationConfig c = TimeConfig();
  c.training_seeds = {3, 4, 5};
  std::array<double, 2> sum{0, 0}, worst{0, 0};
  for (const std::uint64_t seed : c.training_seeds) {
    LinearSimulationConfig one = c.case_config;
    one.track.spectrum.seed = seed;
    ControllerConfig k = *one.controller;
    k.lateral = {x[0], x[1], x[2]};
    const LinearSimulationSummary s = LinearSimulationCase(one).Run(k, false).summary;
    sum = {sum[0] + s.y_s, sum[1] + s.phi_s};
    worst = {std::max(worst[0], s.y_s), std::max(worst[1], s.phi_s)};
  }
  const std::array<double, 2> mean = CandidateEvaluator(c).Objectives(x);
  EXPECT_NEAR(mean[0], sum[0] / 3, 1e-12 * sum[0]);
  EXPECT_NEAR(mean[1], sum[1] / 3, 1e-12 * sum[1]);
  c.aggregate = RobustAggregate::kWorst;
  const std::array<double, 2> w = CandidateEvaluator(c).Objectives(x);
  EXPECT_NEAR(w[0], worst[0], 1e-12 * worst[0]);
  EXPECT_NEAR(w[1], worst[1], 1e-12 * worst[1]);
  EXPECT_GT(worst[0], sum[0] / 3);  // the seeds differ
}

TEST(PidOptimisationRobust, SelectedDesignIsValidatedOnOtherSeeds) {
  OptimisationConfig c = TimeConfig();
  c.training_seeds = {1, 2};
  c.validation_seeds = {11, 12, 13};
  PidOptimisation o(c);
  const FinalReport r = RunToEnd(o);
  ASSERT_TRUE(r.has_selected);
  ASSERT_TRUE(r.validation.has_value());
  const ValidationReport& v = *r.validation;
  ASSERT_EQ(v.runs.size(), 3u);
  double mean = 0;
  std::vector<double> ys;
  for (std::size_t i = 0; i < 3; ++i) {
    LinearSimulationConfig one = c.case_config;
    one.track.spectrum.seed = c.validation_seeds[i];
    ControllerConfig k = *one.controller;
    k.lateral = {r.selected.kp, r.selected.ki, r.selected.kd};
    const LinearSimulationSummary s = LinearSimulationCase(one).Run(k, false).summary;
    EXPECT_EQ(v.runs[i].seed, c.validation_seeds[i]);
    EXPECT_NEAR(v.runs[i].y_s, s.y_s, 1e-12 * s.y_s);
    ys.push_back(s.y_s);
    mean += s.y_s / 3;
  }
  double ss = 0;
  for (const double y : ys) ss += (y - mean) * (y - mean);
  EXPECT_NEAR(v.mean_y_s, mean, 1e-12 * mean);
  EXPECT_NEAR(v.std_y_s, std::sqrt(ss / 2), 1e-9 * mean);
  EXPECT_EQ(v.min_y_s, *std::min_element(ys.begin(), ys.end()));
  EXPECT_EQ(v.training_y_s, r.selected.y_s);
}

// INERTIAL actuators with stroke and coil limits: every front member's peaks
// are within them, the limits bind (the unconstrained front goes beyond),
// and they are the peaks of an independent run.
TEST(PidOptimisationInertial, FrontMeetsStrokeAndCoilLimits) {
  OptimisationConfig c = TimeConfig();
  c.case_config.actuator.model = ActuatorModel::kInertial;
  // The unconstrained front's stroke, from independent runs of its members.
  std::vector<double> strokes;
  {
    PidOptimisation free(c);
    const FinalReport r = RunToEnd(free);
    ASSERT_GT(r.pareto.size(), 2u);
    const LinearSimulationCase sim(c.case_config);
    for (const ParetoPoint& p : r.pareto) {
      ControllerConfig k = *c.case_config.controller;
      k.lateral = {p.kp, p.ki, p.kd};
      strokes.push_back(sim.Run(k, false).summary.limits.max_stroke);
    }
  }
  std::sort(strokes.begin(), strokes.end());
  const double limit = strokes[strokes.size() / 2];  // half the free front is beyond it
  ASSERT_LT(limit, strokes.back());
  c.max_stroke = limit;
  c.max_coil_force = 1e5;
  PidOptimisation o(c);
  const FinalReport r = RunToEnd(o);
  ASSERT_FALSE(r.pareto.empty());
  for (const ParetoPoint& p : r.pareto) {
    EXPECT_LE(p.max_stroke, limit);
    EXPECT_LE(p.max_coil_force, 1e5);
    EXPECT_GT(p.max_stroke, 0);
  }
  const ParetoPoint& p = r.pareto.front();
  ControllerConfig k = *c.case_config.controller;
  k.lateral = {p.kp, p.ki, p.kd};
  const LinearSimulationSummary s = LinearSimulationCase(c.case_config).Run(k, false).summary;
  EXPECT_EQ(s.limits.max_stroke, p.max_stroke);
  EXPECT_EQ(s.limits.max_coil_force, p.max_coil_force);
}

TEST(PidOptimisationInertial, StrokeViolationOrdersInfeasibleCandidates) {
  EXPECT_LT(ConstraintViolation(0, 0, 0.1), ConstraintViolation(0, 0, 3));
  EXPECT_LT(ConstraintViolation(0, 0, 5000), ConstraintViolation(0, 1, 0));
  EXPECT_LT(ConstraintViolation(0, 40, 0), ConstraintViolation(1, 0, 0));
  EXPECT_LT(ConstraintViolation(1, 0, 0), ConstraintViolation(2, 0, 0));
}

TEST(OptimisationConfigConstraints, RejectsBadSettingsNamingTheField) {
  auto message = [](const OptimisationConfig& c) {
    try {
      c.Validate("optimisation");
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  OptimisationConfig c = SmallConfig();
  c.min_damping_ratio = 0.95;
  EXPECT_NE(message(c).find("optimisation.min_damping_ratio"), std::string::npos);
  c = SmallConfig();
  c.max_spectral_radius = 1.5;
  EXPECT_NE(message(c).find("optimisation.max_spectral_radius must be in (0, 1]"),
            std::string::npos);
  c = SmallConfig();
  c.training_seeds = {1, 2};
  EXPECT_NE(message(c).find("optimisation.training_seeds needs optimisation.objective_mode"),
            std::string::npos);
  c = TimeConfig();
  c.max_stroke = 0.02;
  EXPECT_NE(message(c).find("optimisation.case.actuator.model"), std::string::npos);
  c = TimeConfig();
  c.training_seeds = {1, 2};
  c.validation_seeds = {2};
  EXPECT_NE(message(c).find("optimisation.validation_seeds must differ"), std::string::npos);
  c = TimeConfig();
  c.validation_seeds = {1};  // the case's own seed is the training seed
  EXPECT_NE(message(c).find("optimisation.case.track.spectrum.seed"), std::string::npos);
  c = TimeConfig();
  c.separate_gains = true;
  c.kp_yaw_range = {5, 1};
  EXPECT_NE(message(c).find("optimisation.kp_yaw_range"), std::string::npos);
  c = TimeConfig();
  c.training_seeds.assign(65, 0);
  for (std::size_t i = 0; i < c.training_seeds.size(); ++i) c.training_seeds[i] = i + 10;
  EXPECT_THROW(c.Validate("optimisation"), ResourceExhausted);
}

}  // namespace
}  // namespace railstab
