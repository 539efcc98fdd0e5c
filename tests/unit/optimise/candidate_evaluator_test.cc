// CandidateEvaluator::EvaluateBatch against Evaluate, one candidate at a
// time, in both objective modes: the same verdicts, the same objectives
// (TIME_DOMAIN to the rounding of the batched kernel, SPECTRAL exactly).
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
    for (Decision& x : xs) x = {u(rng), 0.3 * u(rng), 0.01 * u(rng)};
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
      for (int j = 0; j < 2; ++j) {
        if (mode == ObjectiveMode::kSpectral) {
          EXPECT_EQ(batch[i].objectives[j], one.objectives[j]) << i;
        } else {
          EXPECT_LE(std::abs(batch[i].objectives[j] - one.objectives[j]),
                    1e-11 * std::abs(one.objectives[j]))
              << i << " " << j;
        }
      }
    }
    EXPECT_GT(feasible, 3);
    EXPECT_LT(feasible, static_cast<int>(xs.size()));
  }
}

}  // namespace
}  // namespace railstab
