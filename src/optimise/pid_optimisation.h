// NSGA-II optimisation of the PID gains on one case, one generation per
// Step() so that the caller can stream and checkpoint (issue 4).
//
// The generation step is NSGA-II as pagmo::nsga2 (2.18) runs it — binary
// tournaments on (rank, crowding) over two shuffles, pagmo's SBX crossover and
// polynomial mutation, (mu + lambda) selection by the crowded comparison — but
// with the O(N log N) two-objective ranking of nondominated_sort.h instead of
// pagmo's O(M N^2) sort, and evaluation on all cores. All randomness is drawn
// on the calling thread from one std::mt19937 seeded with `seed`; evaluation
// is a pure function of the decision vector, so the result does not depend on
// the number of threads.
//
// Infeasible candidates (closed loop not asymptotically stable) get the
// objectives penalty * (1 + unstable_poles) on both axes, penalty = 1e3 times
// the reference point: they rank behind every feasible one and fewer unstable
// poles rank better. They never appear in a reported front. Stability comes
// from the Nyquist screen (exact eigenvalues where it cannot decide); the
// final generation's non-dominated set is re-verified member by member with
// the exact eigenvalue check before it is reported, and a candidate that
// fails becomes infeasible (GenerationReport::exact_verified). Earlier
// generations' fronts rest on the screen alone (docs/optimisation.md).
//
// A child that is bit-identical to a member of the current population (no
// variable crossed or mutated: ~16 % of children) takes that member's evaluation instead of
// repeating it: evaluation is a pure function of the decision vector.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/run_control.h"
#include "optimise/candidate_evaluator.h"
#include "optimise/optimisation_config.h"

namespace railstab {

struct ParetoPoint {
  double kp = 0, ki = 0, kd = 0;
  double y_s = 0, phi_s = 0;  // m, rad
};

struct GenerationReport {
  int generation = 0;           // 0: the initial population
  std::uint64_t evaluations = 0;  // so far
  std::vector<ParetoPoint> front;  // feasible non-dominated set, by increasing y_s
  double hypervolume = 0;          // of the front w.r.t. reference_point (m rad)
  std::array<double, 2> reference_point{0, 0};
  double elapsed_s = 0;            // wall time of the optimisation so far
  // Every front member passed the exact eigenvalue check (the final
  // generation); otherwise the front rests on the Nyquist screen.
  bool exact_verified = false;
};

struct GenerationRow {
  int generation = 0;
  std::uint64_t evaluations = 0;
  double hypervolume = 0;
  double best_y_s = 0, best_phi_s = 0;  // over the front (0 when empty)
  double elapsed_s = 0;
};

struct FinalReport {
  std::vector<ParetoPoint> pareto;
  std::vector<GenerationRow> generations;
  bool has_selected = false;
  ParetoPoint selected;
  std::string selection_rule;
  std::uint64_t evaluations = 0;
  double hypervolume = 0;
  std::array<double, 2> reference_point{0, 0};
  double wall_time_s = 0;
  bool exact_verified = false;  // the pareto set passed the exact check
  // Diagnostics of this process (not kept in checkpoints): exact eigenvalue
  // checks of front members (one per distinct decision), candidates the
  // screen could not decide, front members the screen passed but the exact
  // check rejected, and children that took a parent's evaluation (counted in
  // `evaluations` all the same).
  std::uint64_t exact_checks = 0, screen_fallbacks = 0, screen_errors_caught = 0;
  std::uint64_t reused_evaluations = 0;
};

struct Individual {
  Decision x{0, 0, 0};
  std::array<double, 2> f{0, 0};  // objectives, or the penalty when infeasible
  bool feasible = false;
  bool verified = false;  // exact check done (feasible ones on a front)
  int unstable_poles = 0;
};

// Everything needed to continue exactly where a run stopped.
struct Checkpoint {
  int generation = 0;
  std::uint64_t evaluations = 0;
  double elapsed_s = 0;
  std::string rng_state;  // std::mt19937 text state
  std::vector<Individual> population;
  std::vector<GenerationRow> history;

  std::string Serialise() const;  // plain text, doubles as exact hex floats
  // Throws InvalidArgument on malformed text.
  static Checkpoint Parse(const std::string& text);
};

class PidOptimisation {
 public:
  // Validates the config and does the per-case setup (including the
  // reference point). Does not evaluate any candidate.
  explicit PidOptimisation(const OptimisationConfig& config,
                           const OptimisationLimits& limits = {});
  ~PidOptimisation();
  PidOptimisation(PidOptimisation&&) noexcept;

  // The first call evaluates the initial population (generation 0); each
  // later call one generation. Throws Cancelled when asked to stop, leaving
  // the state at the last complete generation.
  GenerationReport Step(const RunControl& control = {});
  bool Done() const;
  int generation() const;  // last complete generation, -1 before the first Step

  Checkpoint Save() const;
  static PidOptimisation Resume(const OptimisationConfig& config, const Checkpoint& checkpoint,
                                const OptimisationLimits& limits = {});
  FinalReport Result() const;

  const std::array<double, 2>& reference_point() const;
  const std::vector<Individual>& population() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace railstab
