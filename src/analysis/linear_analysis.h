// Linear stability and frequency-response analysis of the bogie
// (docs/analysis.md):
//  - eigenvalues over a speed range, passive (bare bogie, continuous) and
//    controlled (exact sampled-data closed loop with the delay as shift
//    states, mapped s = ln(z) / T);
//  - linear critical speed, lowest speed with an unstable mode, by bracketing
//    on the speed grid and bisection to 0.1 m/s;
//  - frequency response from track alignment at the leading wheelset (the
//    trailing one lags by 2b/v) to y_f, psi_f and the actuator forces, passive
//    and with the continuous PID and exact delay e^{-s tau}.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "control/controller_config.h"
#include "core/run_control.h"
#include "model/bogie_parameters.h"
#include "model/linear_bogie.h"

namespace railstab {

struct LinearAnalysisConfig {
  BogieParameters bogie;
  InputModel input_model = InputModel::kContact;
  std::optional<ControllerConfig> controller;  // absent: passive only
  ActuatorConfig actuator;
  double sample_time = 0.001;  // s, for the sampled-data loop
  double speed = 100;          // m/s, speed of the frequency response
  double speed_min = 200 / 3.6;   // m/s
  double speed_max = 450 / 3.6;   // m/s
  double speed_step = 10 / 3.6;   // m/s
  // Either an explicit list or a log-spaced range.
  std::vector<double> frequencies_hz;
  double frequency_min_hz = 0.1;
  double frequency_max_hz = 20;
  int frequency_points = 200;

  // Throws InvalidArgument naming the field under `prefix`
  // ("linear_analysis"), or ResourceExhausted for too many speeds,
  // frequencies or delay-line states.
  void Validate(std::string_view prefix) const;
  std::vector<double> Frequencies() const;  // Hz, the list or the range
  // m/s: speed_min, speed_min + speed_step, ..., and speed_max itself.
  std::vector<double> Speeds() const;
};

struct EigenvalueRow {
  std::string system;  // "passive" or "controlled"
  double speed = 0;    // m/s
  std::complex<double> s;  // continuous-time eigenvalue, 1/s
  double frequency_hz = 0;  // |imag| / (2 pi)
  double damping_ratio = 0; // -real / |s|
  bool structural = false;  // excluded structural mode (see docs)
};

struct FrequencyResponseRow {
  std::string system;  // "passive" or "controlled"
  std::string output;  // "y_f", "psi_f", "F_front", "F_rear"
  double frequency_hz = 0;
  std::complex<double> value;  // per metre of alignment
  double magnitude() const { return std::abs(value); }
  double phase_deg() const;
};

struct LinearAnalysisResult {
  std::vector<EigenvalueRow> eigenvalues;
  std::vector<FrequencyResponseRow> frequency_response;
  std::optional<double> critical_speed_passive;     // m/s
  std::optional<double> critical_speed_controlled;  // m/s
  double least_damping_passive = 0;  // at `speed`
  // What the numbers mean where they need a caveat (a range that starts
  // unstable, eigenvalues left out); docs/analysis.md.
  std::vector<std::string> notes;
};

LinearAnalysisResult AnalyseLinear(const LinearAnalysisConfig& config,
                                   const RunControl& control = {});

}  // namespace railstab
