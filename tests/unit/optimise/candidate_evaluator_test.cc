// CandidateEvaluator::EvaluateBatch against Evaluate, one candidate at a
// time, in both objective modes: the same verdicts and the same objectives,
// bit for bit (both go through the same kernels; lanes never mix).
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "optimise/candidate_evaluator.h"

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

}  // namespace
}  // namespace railstab
