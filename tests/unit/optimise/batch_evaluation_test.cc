// PidOptimisation with an injected BatchEvaluation (the --fanout path): the
// same front as the local pool whatever order and grouping the batches are
// evaluated in, and a cancellation from the batch evaluation leaves the last
// generation intact.
#include <algorithm>
#include <atomic>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "optimise/batch_evaluation.h"
#include "optimise/pid_optimisation.h"

namespace railstab {
namespace {

OptimisationConfig SmallConfig() {
  OptimisationConfig c;
  c.case_config.duration = 1;
  c.case_config.controller = ControllerConfig{};
  c.population = 40;
  c.generations = 4;
  c.seed = 11;
  c.objective_mode = ObjectiveMode::kTimeDomain;
  return c;
}

// Evaluates the chunks last to first, each in batches of 5 (not the pool's
// 16): what a worker evaluating another grouping would give.
class ReversedBatches final : public BatchEvaluation {
 public:
  void EvaluateAll(const CandidateEvaluator& local, std::span<const Decision> xs,
                   std::span<Evaluation> out, const RunControl& control) override {
    constexpr std::size_t kBatch = 5;
    const std::size_t batches = (xs.size() + kBatch - 1) / kBatch;
    for (std::size_t b = batches; b-- > 0;) {
      control.ThrowIfCancelled();
      const std::size_t first = b * kBatch, count = std::min(kBatch, xs.size() - first);
      local.EvaluateBatch(xs.subspan(first, count), out.subspan(first, count));
      ++calls;
    }
    decisions += xs.size();
  }
  BatchEvaluationStats stats() const override {
    BatchEvaluationStats s;
    s.local_batches = calls;
    s.decisions = decisions;
    return s;
  }
  std::string description() const override { return "reversed"; }

  std::uint64_t calls = 0, decisions = 0;
};

FinalReport RunToEnd(PidOptimisation& o) {
  while (!o.Done()) o.Step();
  return o.Result();
}

TEST(BatchEvaluation, InjectedBatchesGiveTheSameFrontBitForBit) {
  const OptimisationConfig c = SmallConfig();
  PidOptimisation local(c);
  PidOptimisation injected(c);
  auto batches = std::make_shared<ReversedBatches>();
  injected.SetBatchEvaluation(batches);
  const FinalReport a = RunToEnd(local), b = RunToEnd(injected);
  ASSERT_FALSE(a.pareto.empty());
  ASSERT_EQ(a.pareto.size(), b.pareto.size());
  for (std::size_t i = 0; i < a.pareto.size(); ++i) {
    EXPECT_EQ(a.pareto[i].kp, b.pareto[i].kp);
    EXPECT_EQ(a.pareto[i].ki, b.pareto[i].ki);
    EXPECT_EQ(a.pareto[i].kd, b.pareto[i].kd);
    EXPECT_EQ(a.pareto[i].y_s, b.pareto[i].y_s);
    EXPECT_EQ(a.pareto[i].phi_s, b.pareto[i].phi_s);
    EXPECT_EQ(a.pareto[i].least_damping_ratio, b.pareto[i].least_damping_ratio);
  }
  EXPECT_EQ(a.hypervolume, b.hypervolume);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.screen_fallbacks, b.screen_fallbacks);
  EXPECT_EQ(a.reused_evaluations, b.reused_evaluations);
  ASSERT_EQ(local.population().size(), injected.population().size());
  for (std::size_t i = 0; i < local.population().size(); ++i) {
    EXPECT_EQ(local.population()[i].x, injected.population()[i].x);
    EXPECT_EQ(local.population()[i].f, injected.population()[i].f);
    EXPECT_EQ(local.population()[i].violation, injected.population()[i].violation);
  }
  // Every candidate not taken from a parent went through the injection.
  EXPECT_EQ(batches->decisions, b.evaluations - b.reused_evaluations);
  EXPECT_GT(batches->calls, 0u);
}

TEST(BatchEvaluation, CancelInsideTheBatchesKeepsTheLastGeneration) {
  const OptimisationConfig c = SmallConfig();
  PidOptimisation run(c);
  run.SetBatchEvaluation(std::make_shared<ReversedBatches>());
  run.Step();
  const std::string before = run.Save().Serialise();
  std::atomic<bool> cancel{true};
  RunControl control;
  control.cancel = &cancel;
  EXPECT_THROW(run.Step(control), Cancelled);
  EXPECT_EQ(run.generation(), 0);
  EXPECT_EQ(run.Save().Serialise(), before);
}

}  // namespace
}  // namespace railstab
