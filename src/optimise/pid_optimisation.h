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
// Constraints (candidate_evaluator.h) by constrained domination: a feasible
// candidate beats every infeasible one, and of two infeasible ones the one
// with less violation wins. It is realised in the objectives the ranking
// sees: an infeasible candidate gets kInfeasible * (1 + violation) on both
// axes, beyond any feasible objective, so every feasible point dominates it
// and equal violations tie. Infeasible candidates never appear in a reported
// front. Stability and margins come from the Nyquist screen (exact
// eigenvalues where it cannot decide); the final generation's non-dominated
// set is re-verified member by member with the exact eigenvalue check before
// it is reported, a candidate that fails becomes infeasible
// (GenerationReport::exact_verified), and the check's least damping ratio
// and spectral radius are reported with every final front member. Earlier
// generations' fronts rest on the screen alone (docs/optimisation.md).
//
// A child that is bit-identical to a member of the current population (no
// variable crossed or mutated: ~16 % of children) takes that member's evaluation instead of
// repeating it: evaluation is a pure function of the decision vector.
#pragma once

#include <array>
#include <cstdint>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/run_control.h"
#include "optimise/batch_evaluation.h"
#include "optimise/candidate_evaluator.h"
#include "optimise/optimisation_config.h"

namespace railstab {

struct ParetoPoint {
  double kp = 0, ki = 0, kd = 0;
  double y_s = 0, phi_s = 0;  // m, rad
  double kp_yaw = 0, ki_yaw = 0, kd_yaw = 0;  // separate_gains; else equal to kp, ki, kd
  // From the exact check (verified members: the final front), else NaN:
  // least damping ratio of the closed-loop modes, its damped frequency (Hz),
  // and the spectral radius of the sampled loop.
  double least_damping_ratio = NAN, least_damping_hz = NAN, spectral_radius = NAN;
  double max_stroke = 0, max_coil_force = 0;  // m, N: INERTIAL actuator limits only
};

// The selected design on one validation seed, and the spread over them.
struct ValidationReport {
  std::vector<SeedRun> runs;
  double mean_y_s = 0, std_y_s = 0, min_y_s = 0, max_y_s = 0;          // m
  double mean_phi_s = 0, std_phi_s = 0, min_phi_s = 0, max_phi_s = 0;  // rad
  double training_y_s = 0, training_phi_s = 0;  // the design's training objectives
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
  // When the front is empty: the candidate with the least violation, with
  // its exact check (least damping, roots outside the margin region).
  bool has_least_violation = false;
  double least_violation = 0;
  ParetoPoint least_violation_point;  // gains and the exact figures
  int least_violation_unstable_poles = 0, least_violation_margin_roots = 0;
  // The selected design on validation_seeds (a complete run with a selection).
  std::optional<ValidationReport> validation;
  // Diagnostics of this process (not kept in checkpoints): exact eigenvalue
  // checks of front members (one per distinct decision), candidates the
  // screen could not decide, front members the screen passed but the exact
  // check rejected, and children that took a parent's evaluation (counted in
  // `evaluations` all the same).
  std::uint64_t exact_checks = 0, screen_fallbacks = 0, screen_errors_caught = 0;
  std::uint64_t reused_evaluations = 0;
};

// Objectives of an infeasible candidate: kInfeasible * (1 + violation).
constexpr double kInfeasible = 1e200;

struct Individual {
  Decision x{};
  std::array<double, 2> f{0, 0};  // objectives, or kInfeasible * (1 + violation)
  bool feasible = false;
  bool verified = false;  // exact check done (feasible ones on a front)
  int unstable_poles = 0;
  double violation = 0;
  int margin_roots = 0;
  double max_stroke = 0, max_coil_force = 0;
  // The exact check's figures once verified (else NaN).
  double least_damping_ratio = NAN, least_damping_hz = NAN, spectral_radius = NAN;
};

// Everything needed to continue exactly where a run stopped.
struct Checkpoint {
  int version = 2;  // of the text it was parsed from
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

  // Evaluates the candidates through `batches` from the next Step on
  // (batch_evaluation.h: bit for bit the same evaluations, so the same
  // result); null: the local pool. The exact re-verification of the front
  // stays local.
  void SetBatchEvaluation(std::shared_ptr<BatchEvaluation> batches);

  const std::array<double, 2>& reference_point() const;
  const std::vector<Individual>& population() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace railstab
