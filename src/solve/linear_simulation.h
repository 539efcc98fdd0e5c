// Time-domain simulation of the linear bogie under track irregularity, with
// optional digital PID control, loop delay and actuators
// (docs/model.md).
//
// The run is exact for the sampled-data system: the plant is discretised once
// by the matrix exponential with the track input as a first-order hold between
// control instants and the command as a zero-order hold, split inside the
// interval when the delay is not a whole number of samples. Samples are
// t_k = k T, k = 0..N, N = duration / T; every run starts from rest.
//
// LinearSimulationCase holds everything that is shared by all runs of the same
// case (discretisation, track samples); it is immutable and thread-safe, so an
// optimisation evaluates many controllers against one case in parallel.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/controller_config.h"
#include "core/run_control.h"
#include "core/time_series.h"
#include "model/bogie_parameters.h"
#include "model/linear_bogie.h"
#include "solve/objective_batch.h"
#include "track/track_config.h"

namespace railstab {

struct LinearSimulationConfig {
  BogieParameters bogie;
  double speed = 100;         // v, m/s
  double duration = 8;        // s
  double sample_time = 0.001; // T, s
  double settle_time = 0;     // s, statistics use samples with t >= settle_time
  InputModel input_model = InputModel::kContact;
  TrackConfig track;
  std::optional<ControllerConfig> controller;  // absent: passive bogie
  ActuatorConfig actuator;

  // Throws InvalidArgument naming the field under `prefix`.
  void Validate(std::string_view prefix) const;
};

// Limits the server enforces on a single run (ResourceExhausted beyond them).
struct SimulationLimits {
  std::size_t max_samples = 2'000'000;  // 2000 s at 1 kHz
};

struct ChannelStats {
  std::string name;  // e.g. "y_f"
  std::string unit;  // "m", "rad", "N"
  double rms = 0;
  double max_abs = 0;
};

struct LimitReport {
  std::size_t stroke_exceedances = 0;      // samples with |z| > stroke_limit (any actuator)
  double max_stroke = 0;                   // m
  std::size_t coil_force_exceedances = 0;  // samples with |F_a| > coil_force_limit
  double max_coil_force = 0;               // N
};

struct StabilityReport {
  bool stable = true;              // all non-structural eigenvalues inside the unit circle
  double spectral_radius = 0;      // largest |z| over non-structural modes
  int structural_modes = 0;        // modes at z = 1 the bogie never feels (excluded)
  std::string note;
};

struct LinearSimulationSummary {
  double y_s = 0;    // m, mean(y_f) + 3 std(y_f), eq. (11)
  double phi_s = 0;  // rad, mean(psi_f) + 3 std(psi_f)
  std::vector<ChannelStats> channels;
  double actuator_force_rms = 0;   // N, over both actuators
  double actuator_force_peak = 0;  // N, max |F_t|
  LimitReport limits;
  StabilityReport stability;
  std::size_t samples = 0;
};

struct LinearSimulationResult {
  LinearSimulationSummary summary;
  TimeSeries series;     // empty when not requested
  bool complete = true;  // false: stopped on request, summary over the rows run
};

class LinearSimulationCase {
 public:
  // Validates the config (throws InvalidArgument), checks limits (throws
  // ResourceExhausted) and does the one-off setup (throws Cancelled if
  // `control` asks to stop meanwhile).
  explicit LinearSimulationCase(const LinearSimulationConfig& config,
                                const SimulationLimits& limits = {},
                                const RunControl& control = {});
  ~LinearSimulationCase();
  LinearSimulationCase(const LinearSimulationCase&) = delete;
  LinearSimulationCase& operator=(const LinearSimulationCase&) = delete;

  const LinearSimulationConfig& config() const;

  // Runs with the case's own controller (or none). A stop requested through
  // `control` ends the run early: the result then has complete = false and
  // its summary and series cover the samples run.
  LinearSimulationResult Run(bool keep_series, const RunControl& control = {}) const;
  // Runs the case with another controller (the optimisation's unit of work).
  LinearSimulationResult Run(const std::optional<ControllerConfig>& controller,
                             bool keep_series, const RunControl& control = {}) const;
  // Only y_s and phi_s, no allocation per call beyond a small workspace.
  std::array<double, 2> Objectives(const ControllerConfig& controller) const;
  // The summary of a run with `controller` (objectives, channels, actuator
  // peaks and limits) without the series and without the stability check.
  LinearSimulationSummary Summarise(const ControllerConfig& controller) const;
  // Objectives of many controllers (out[i] for controllers[i]), the ones at
  // the case's delay batched across SIMD lanes (solve/objective_batch.h);
  // equal to Objectives to rounding. The track forcing is computed on the
  // first call and kept.
  void ObjectivesBatch(std::span<const ControllerConfig> controllers,
                       std::span<std::array<double, 2>> out,
                       BatchIsa isa = BatchIsa::kAuto) const;

  // Exact sampled-data closed-loop stability for a controller (or passive).
  StabilityReport Stability(const std::optional<ControllerConfig>& controller) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: build the case and run it once with its own controller.
LinearSimulationResult SimulateLinear(const LinearSimulationConfig& config, bool keep_series,
                                      const RunControl& control = {},
                                      const SimulationLimits& limits = {});

}  // namespace railstab
