// The optimiser: thread-count independence, resume from a serialised
// checkpoint, infeasible designs, front properties, validation messages.
#include <gtest/gtest.h>

#include "core/errors.h"
#include "optimise/pid_optimisation.h"

namespace railstab {
namespace {

OptimisationConfig SmallConfig(ObjectiveMode mode) {
  OptimisationConfig c;
  c.case_config.duration = 1;
  c.case_config.controller = ControllerConfig{};
  c.population = 24;
  c.generations = 6;
  c.seed = 7;
  c.objective_mode = mode;
  return c;
}

FinalReport RunToEnd(PidOptimisation& o) {
  while (!o.Done()) o.Step();
  return o.Result();
}

void ExpectSameFront(const FinalReport& a, const FinalReport& b) {
  ASSERT_EQ(a.pareto.size(), b.pareto.size());
  for (std::size_t i = 0; i < a.pareto.size(); ++i) {
    EXPECT_EQ(a.pareto[i].kp, b.pareto[i].kp);
    EXPECT_EQ(a.pareto[i].ki, b.pareto[i].ki);
    EXPECT_EQ(a.pareto[i].kd, b.pareto[i].kd);
    EXPECT_EQ(a.pareto[i].y_s, b.pareto[i].y_s);
    EXPECT_EQ(a.pareto[i].phi_s, b.pareto[i].phi_s);
  }
  EXPECT_EQ(a.hypervolume, b.hypervolume);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(PidOptimisation, SameFrontOnOneAndTwoThreads) {
  for (ObjectiveMode mode : {ObjectiveMode::kSpectral, ObjectiveMode::kTimeDomain}) {
    OptimisationConfig c = SmallConfig(mode);
    c.threads = 1;
    PidOptimisation one(c);
    c.threads = 2;
    PidOptimisation two(c);
    const FinalReport a = RunToEnd(one), b = RunToEnd(two);
    EXPECT_FALSE(a.pareto.empty());
    ExpectSameFront(a, b);
    EXPECT_EQ(a.evaluations, 24u * 7u);
  }
}

TEST(PidOptimisation, ResumeFromSerialisedCheckpointEqualsUninterrupted) {
  const OptimisationConfig c = SmallConfig(ObjectiveMode::kSpectral);
  PidOptimisation whole(c);
  const FinalReport expected = RunToEnd(whole);

  PidOptimisation first(c);
  for (int i = 0; i < 3; ++i) first.Step();
  const std::string text = first.Save().Serialise();
  PidOptimisation resumed = PidOptimisation::Resume(c, Checkpoint::Parse(text));
  EXPECT_EQ(resumed.generation(), 2);
  const FinalReport got = RunToEnd(resumed);
  ExpectSameFront(expected, got);
  ASSERT_EQ(got.generations.size(), expected.generations.size());
  for (std::size_t i = 0; i < got.generations.size(); ++i) {
    EXPECT_EQ(got.generations[i].hypervolume, expected.generations[i].hypervolume);
  }
}

TEST(PidOptimisation, CancelKeepsLastGeneration) {
  const OptimisationConfig c = SmallConfig(ObjectiveMode::kSpectral);
  PidOptimisation o(c);
  o.Step();
  std::atomic<bool> stop{true};
  RunControl control;
  control.cancel = &stop;
  EXPECT_THROW(o.Step(control), Cancelled);
  EXPECT_EQ(o.generation(), 0);
  EXPECT_NO_THROW(o.Step());
  EXPECT_EQ(o.generation(), 1);
}

TEST(PidOptimisation, UnstableDesignsNeverReachTheFront) {
  // Derivative gains up to 5000 N s/mm destabilise the 30 ms loop.
  for (ObjectiveMode mode : {ObjectiveMode::kSpectral, ObjectiveMode::kTimeDomain}) {
    OptimisationConfig c = SmallConfig(mode);
    c.kd_range = {0, 5000};
    c.generations = 3;
    PidOptimisation o(c);
    int infeasible_seen = 0;
    while (!o.Done()) {
      const GenerationReport r = o.Step();
      for (const auto& ind : o.population()) infeasible_seen += !ind.feasible;
      const CandidateEvaluator check(c);
      for (const ParetoPoint& p : r.front) {
        EXPECT_TRUE(check.ExactlyStable({p.kp, p.ki, p.kd})) << p.kp << " " << p.ki << " " << p.kd;
        EXPECT_LT(p.y_s, 1.0);  // never a penalty value
      }
    }
    EXPECT_GT(infeasible_seen, 0);
  }
}

// Intermediate fronts rest on the screen; the final one is re-checked with
// the exact eigenvalues. Children that repeat a parent take its evaluation:
// every final point must carry exactly what a fresh evaluation of its gains
// gives.
TEST(PidOptimisation, FinalFrontIsExactlyVerifiedAndCarriesItsOwnEvaluation) {
  for (ObjectiveMode mode : {ObjectiveMode::kSpectral, ObjectiveMode::kTimeDomain}) {
    OptimisationConfig c = SmallConfig(mode);
    c.crossover_probability = 0.5;  // many unchanged children
    PidOptimisation o(c);
    while (!o.Done()) {
      const GenerationReport report = o.Step();
      EXPECT_EQ(report.exact_verified, o.Done());
    }
    const FinalReport r = o.Result();
    EXPECT_TRUE(r.exact_verified);
    EXPECT_GT(r.reused_evaluations, 0u);
    EXPECT_GE(r.exact_checks, r.pareto.size());
    const CandidateEvaluator fresh(c);
    ASSERT_FALSE(r.pareto.empty());
    for (const ParetoPoint& p : r.pareto) {
      const Evaluation e = fresh.Evaluate({p.kp, p.ki, p.kd});
      EXPECT_TRUE(e.feasible);
      EXPECT_TRUE(fresh.ExactlyStable({p.kp, p.ki, p.kd}));
      EXPECT_EQ(e.objectives[0], p.y_s);
      EXPECT_EQ(e.objectives[1], p.phi_s);
    }
  }
}

TEST(PidOptimisation, FrontIsMutuallyNonDominatedAndSelectedOnIt) {
  const OptimisationConfig c = SmallConfig(ObjectiveMode::kSpectral);
  PidOptimisation o(c);
  const FinalReport r = RunToEnd(o);
  for (const auto& a : r.pareto) {
    for (const auto& b : r.pareto) {
      const bool dominates = b.y_s <= a.y_s && b.phi_s <= a.phi_s &&
                             (b.y_s < a.y_s || b.phi_s < a.phi_s);
      EXPECT_FALSE(dominates);
    }
  }
  ASSERT_TRUE(r.has_selected);
  bool on_front = false;
  for (const auto& p : r.pareto) on_front |= p.kp == r.selected.kp && p.y_s == r.selected.y_s;
  EXPECT_TRUE(on_front);
  EXPECT_GT(r.hypervolume, 0);
  EXPECT_GT(r.reference_point[0], r.selected.y_s);
  ASSERT_EQ(r.generations.size(), 7u);
  for (std::size_t i = 1; i < r.generations.size(); ++i) {
    // The front of a (mu + lambda) elitist NSGA-II never loses volume.
    EXPECT_GE(r.generations[i].hypervolume, r.generations[i - 1].hypervolume * (1 - 1e-12));
  }
}

void ExpectInvalid(const OptimisationConfig& c, const std::string& fragment) {
  try {
    c.Validate("optimisation");
    FAIL() << "accepted, expected: " << fragment;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(OptimisationConfig, RejectsInvalidSettingsNamingTheField) {
  OptimisationConfig c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.population = 10;
  ExpectInvalid(c, "optimisation.population must be a multiple of 4 and at least 8");
  c.population = 4;
  ExpectInvalid(c, "optimisation.population must be a multiple of 4 and at least 8");
  c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.kp_range = {10, 5};
  ExpectInvalid(c, "optimisation.kp_range must be [lo, hi] with lo <= hi, got [10, 5]");
  c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.ki_range = {0, std::nan("")};
  ExpectInvalid(c, "optimisation.ki_range.hi must be a finite number");
  c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.generations = 0;
  ExpectInvalid(c, "optimisation.generations must be >= 1, got 0");
  c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.crossover_distribution = 0.5;
  ExpectInvalid(c, "optimisation.crossover_distribution must be in [1, 100]");
  c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.case_config.controller.reset();
  ExpectInvalid(c, "optimisation.case.controller is required");
  c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.case_config.duration = -1;
  ExpectInvalid(c, "optimisation.case.duration");

  c = SmallConfig(ObjectiveMode::kTimeDomain);
  c.population = 2000;
  c.generations = 100000;
  EXPECT_THROW(c.Validate("optimisation"), ResourceExhausted);
}

}  // namespace
}  // namespace railstab
