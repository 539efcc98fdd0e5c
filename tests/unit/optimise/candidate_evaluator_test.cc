// CandidateEvaluator::EvaluateBatch against Evaluate, one candidate at a
// time, in both objective modes: the same verdicts and the same objectives,
// bit for bit (both go through the same kernels; lanes never mix); and its
// batched screens against the scalar StabilityScreen::Check.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "model/linear_bogie.h"
#include "optimise/candidate_evaluator.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"

namespace railstab {
namespace {

TEST(CandidateEvaluator, EvaluateBatchEqualsEvaluate) {
  for (const ObjectiveMode mode : {ObjectiveMode::kTimeDomain, ObjectiveMode::kSpectral}) {
    OptimisationConfig c;
    c.case_config.duration = 1;
    c.case_config.controller = ControllerConfig{};
    c.objective_mode = mode;
    const CandidateEvaluator e(c);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 200);
    std::vector<Decision> xs(23);
    for (Decision& x : xs) x = {u(rng), u(rng), u(rng)};
    xs[3] = {0, 0, 0};
    std::vector<Evaluation> batch(xs.size());
    e.EvaluateBatch(xs, batch);
    int feasible = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const Evaluation one = e.Evaluate(xs[i]);
      ASSERT_EQ(batch[i].feasible, one.feasible) << i;
      EXPECT_EQ(batch[i].unstable_poles, one.unstable_poles) << i;
      EXPECT_EQ(batch[i].exact, one.exact) << i;
      if (!one.feasible) continue;
      ++feasible;
      EXPECT_EQ(batch[i].objectives, one.objectives) << i;
    }
    EXPECT_GT(feasible, 3);
    EXPECT_LT(feasible, static_cast<int>(xs.size()));
  }
}

// With separate gains and a damping margin, EvaluateBatch gives every
// candidate the verdicts of the scalar Check of both screens (the unit circle,
// then the margin region's boundary), the exact check where Check cannot
// decide, in chunks of 16 as the optimiser runs them.
TEST(CandidateEvaluator, BatchedScreensGiveTheVerdictsOfCheck) {
  OptimisationConfig c;
  c.case_config.duration = 1;
  c.case_config.controller = ControllerConfig{};
  c.objective_mode = ObjectiveMode::kSpectral;
  c.separate_gains = true;
  c.min_damping_ratio = 0.02;
  const CandidateEvaluator e(c);
  const LinearSimulationConfig& k = c.case_config;
  const LinearBogie bogie(k.bogie, k.speed, k.input_model, "test");
  const ContinuousPlant plant = MakePlant(bogie, k.actuator);
  ControllerConfig base = *k.controller;
  base.shared_gains = false;
  const DiscretePlant d = Discretise(plant, k.sample_time, base.delay);
  const StabilityScreen margin(plant, d, base, k.bogie.actuator_lever_arm, e.region());
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 200);
  std::vector<Decision> xs(160);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    Decision& x = xs[i];
    x = {u(rng), i % 4 == 0 ? 0.0 : 0.2 * u(rng), u(rng), u(rng), 0.2 * u(rng), u(rng)};
    if (i % 3 == 0) x = {x[0], x[1], x[2], x[0], x[1], x[2]};  // equal gains
  }
  std::vector<Evaluation> batch(xs.size());
  for (std::size_t i = 0; i < xs.size(); i += 16) {
    e.EvaluateBatch(std::span<const Decision>(xs.data() + i, 16),
                    std::span<Evaluation>(batch.data() + i, 16));
  }
  int unstable = 0, outside = 0, feasible = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const ControllerConfig ci = e.Controller(xs[i]);
    const ScreenVerdict v = e.screen().Check(ci.lateral, ci.yaw_gains());
    const int poles = v.decided ? v.unstable_poles : e.Exact(xs[i]).unstable_poles;
    EXPECT_EQ(batch[i].unstable_poles, poles) << i;
    if (poles > 0) {
      ++unstable;
      EXPECT_FALSE(batch[i].feasible) << i;
      continue;
    }
    const ScreenVerdict m = margin.Check(ci.lateral, ci.yaw_gains());
    const int roots = m.decided ? m.unstable_poles : e.Exact(xs[i]).outside_region;
    EXPECT_EQ(batch[i].margin_roots, roots) << i;
    EXPECT_EQ(batch[i].exact, !v.decided || !m.decided) << i;
    if (roots > 0) {
      ++outside;
      EXPECT_FALSE(batch[i].feasible) << i;
      continue;
    }
    ++feasible;
    EXPECT_TRUE(batch[i].feasible) << i;
    EXPECT_EQ(batch[i].objectives, e.Objectives(xs[i])) << i;
  }
  EXPECT_GT(unstable, 10);
  EXPECT_GT(outside, 10);
  EXPECT_GT(feasible, 3);
}

}  // namespace
}  // namespace railstab
