// The time-domain objectives (y_s, phi_s) of several controllers at once on
// one case: the optimisation's hot loop (solve/simulation_loop.h runs one).
//
// The candidates advance in lock-step over the same track samples, four to a
// batch, their states side by side (state i of every candidate in one short
// vector), so that the per-sample product Phi q vectorises across the
// candidates. The arithmetic per candidate is that of RunObjectiveLoop (same
// discretisation, PID, allocation, delay line and Welford statistics) up to
// the order of the sums and one reciprocal, so the objectives agree with it
// to rounding (tests/unit/solve/objective_batch_test.cc).
//
// Reuse: the track's contribution H0 e_k + H1 e_{k+1} does not depend on the
// controller, so it is computed once per track (TrackForcing) and added per
// sample; the command blocks G_new (and G_old with a split delay) stay.
//
// Two builds of the one kernel: portable (the project's flags, SSE2 on
// x86-64) and AVX2 (one translation unit compiled with -mavx2), chosen at run
// time by the CPU's features. Floating-point contraction is off in both (the
// project's -ffp-contract=off: no FMA), and each lane does the same IEEE
// operations in the same order in either, so they give the same bits: the
// optimisation's results do not depend on the machine's vector width.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "control/controller_config.h"
#include "solve/sampled_data.h"

namespace railstab {

// H0 [e1_k; e2_k] + H1 [e1_{k+1}; e2_{k+1}] for k = 0..steps-1, n per sample
// (the track input of the exact step, independent of the controller).
struct TrackForcing {
  int n = 0;
  std::size_t steps = 0;
  std::vector<double> r;  // r[k n + i]
};
TrackForcing MakeTrackForcing(const DiscretePlant& discrete, const std::vector<double>& track1,
                              const std::vector<double>& track2, std::size_t steps);

struct ObjectiveBatchSetup {
  const DiscretePlant* discrete = nullptr;  // at the candidates' delay
  const TrackForcing* track = nullptr;      // of the same discretisation
  double lever_arm = 0;
  std::size_t settle_index = 0;             // statistics from this sample on
};

enum class BatchIsa { kAuto, kPortable, kAvx2 };
// Whether this machine can run `isa` (kAuto and kPortable: always).
bool BatchIsaAvailable(BatchIsa isa);
// The build kAuto picks on this machine (kPortable or kAvx2).
BatchIsa BatchIsaSelected();

inline constexpr std::size_t kObjectiveBatchLanes = 4;

// (y_s, phi_s) of each controller, written to out[i] (out.size() ==
// controllers.size(), any count). Every controller must have the delay the
// setup's discretisation was made for (throws InvalidArgument otherwise).
// Plants of 12, 16 or 18 states.
void RunObjectiveBatch(const ObjectiveBatchSetup& setup,
                       std::span<const ControllerConfig> controllers,
                       std::span<std::array<double, 2>> out, BatchIsa isa = BatchIsa::kAuto);

}  // namespace railstab
