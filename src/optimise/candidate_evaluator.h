// Evaluation of one PID candidate x = (kp, ki, kd) on an optimisation case:
// a pure function of x (no state changes, safe from any thread), built once
// per case from its immutable parts (discretisation, track samples, the
// stability screen's frequency grid, the spectral grid).
//
// Feasible = closed loop asymptotically stable (structural modes excluded,
// docs/analysis.md). TIME_DOMAIN: the screen decides (exact eigenvalues when it cannot),
// and only stable candidates are simulated — an unstable run would only grow.
// SPECTRAL: the same screen, then the spectral objectives.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>

#include "optimise/optimisation_config.h"
#include "optimise/spectral_objectives.h"
#include "optimise/stability_screen.h"

namespace railstab {

using Decision = std::array<double, 3>;  // kp, ki, kd (scaled units)

struct Evaluation {
  std::array<double, 2> objectives{0, 0};  // y_s (m), phi_s (rad); valid when feasible
  bool feasible = false;
  int unstable_poles = 0;  // closed-loop roots outside the unit circle
  bool exact = false;      // stability came from the exact eigenvalue check
};

class CandidateEvaluator {
 public:
  // Validates nothing: the caller validated the config.
  explicit CandidateEvaluator(const OptimisationConfig& config);
  ~CandidateEvaluator();

  Evaluation Evaluate(const Decision& x) const;
  // Evaluate of each xs[i] into out[i] (same sizes): the screen per
  // candidate, then TIME_DOMAIN's feasible ones through the batched kernel
  // (LinearSimulationCase::ObjectivesBatch). Bit for bit equal to Evaluate,
  // whose TIME_DOMAIN objectives go through the same kernel.
  void EvaluateBatch(std::span<const Decision> xs, std::span<Evaluation> out) const;
  // Objectives regardless of stability (the reference point at zero gains).
  std::array<double, 2> Objectives(const Decision& x) const;
  // The exact sampled-data check (balanced eigenvalues), for re-verification.
  bool ExactlyStable(const Decision& x) const;

  ControllerConfig Controller(const Decision& x) const;
  const StabilityScreen& screen() const;

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

}  // namespace railstab
