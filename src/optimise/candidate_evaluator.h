// Evaluation of one PID candidate on an optimisation case: a pure function of
// the decision vector (no state changes, safe from any thread), built once
// per case from its immutable parts (discretisation, the track samples of
// each training seed, the screens' frequency grids, the spectral grid).
//
// Constraints, checked in this order, the first one failed ending the
// evaluation (docs/optimisation.md, "Constraints"):
//   1. the closed loop is asymptotically stable (structural modes excluded,
//      docs/analysis.md): the Nyquist screen on the unit circle, the exact
//      eigenvalues where it cannot decide;
//   2. with a margin, every closed-loop root lies in the margin region
//      (ScreenRegion: least damping ratio, largest radius): the same screen
//      on the region's boundary, exact where it cannot decide;
//   3. with INERTIAL actuator limits, the peak stroke and coil force over the
//      training runs are within them.
// Only candidates that pass 1 and 2 are simulated. The violation orders the
// infeasible ones (constrained domination: less violation is better):
//   1e6 x unstable roots, else 1e3 x roots outside the margin region, else
//   sum of the relative excesses of peak stroke and coil force (capped at 999).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "optimise/exact_stability.h"
#include "optimise/optimisation_config.h"
#include "optimise/spectral_objectives.h"
#include "optimise/stability_screen.h"

namespace railstab {

// kp, ki, kd, then kp_yaw, ki_yaw, kd_yaw (separate_gains; else all zero).
using Decision = std::array<double, 6>;
constexpr int kMaxVariables = 6;

struct Evaluation {
  std::array<double, 2> objectives{0, 0};  // y_s (m), phi_s (rad); valid when simulated
  bool feasible = false;
  double violation = 0;     // 0 when feasible (header)
  int unstable_poles = 0;   // closed-loop roots outside the unit circle
  int margin_roots = 0;     // roots outside the margin region (stable candidates)
  double max_stroke = 0;      // m, peak over the training runs (INERTIAL limits only)
  double max_coil_force = 0;  // N
  bool exact = false;       // a verdict came from the exact eigenvalue check
};

// The violation of the header from its parts.
double ConstraintViolation(int unstable_poles, int margin_roots, double actuator_excess);

// The time-domain result of one design on one track seed.
struct SeedRun {
  std::uint64_t seed = 0;
  double y_s = 0, phi_s = 0;              // m, rad
  double max_stroke = 0, max_coil_force = 0;  // m, N (INERTIAL)
  double actuator_force_rms = 0;          // N
};

class CandidateEvaluator {
 public:
  // Validates nothing: the caller validated the config.
  explicit CandidateEvaluator(const OptimisationConfig& config);
  ~CandidateEvaluator();

  Evaluation Evaluate(const Decision& x) const;  // EvaluateBatch of one
  // Evaluate of each xs[i] into out[i] (same sizes): the constraint screens
  // over the batch (StabilityScreen::CheckBatch, the verdicts of Check),
  // then the TIME_DOMAIN objectives of those that pass through the batched kernel on each training seed
  // (LinearSimulationCase::ObjectivesBatch). A candidate's result depends on
  // its decision alone, not on the batch.
  void EvaluateBatch(std::span<const Decision> xs, std::span<Evaluation> out) const;
  // Objectives regardless of stability (the reference point at zero gains),
  // combined over the training seeds.
  std::array<double, 2> Objectives(const Decision& x) const;
  // The exact sampled-data check (balanced eigenvalues) with the margin
  // region, for re-verification and the front's damping figures.
  ExactVerdict Exact(const Decision& x) const;
  bool ExactlyFeasible(const ExactVerdict& v) const;  // stable and inside the region
  bool ExactlyStable(const Decision& x) const { return Exact(x).stable; }

  ControllerConfig Controller(const Decision& x) const;
  const StabilityScreen& screen() const;
  const ScreenRegion& region() const;

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

// Runs a design on the case with each of `seeds` (time domain, whatever the
// objective mode): the out-of-sample validation.
std::vector<SeedRun> RunOnSeeds(const OptimisationConfig& config, const ControllerConfig& design,
                                const std::vector<std::uint64_t>& seeds);

}  // namespace railstab
