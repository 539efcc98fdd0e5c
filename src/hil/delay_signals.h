// Test records for the delay identification (docs/hil.md, "Delay
// identification"): a command sent through a known transport delay to the
// emulated actuator (hil/emulated_actuator.h), whose load-cell force is the
// measured signal. An IDEAL actuator gives a pure delay; an INERTIAL one adds
// its own phase, which is what separates the identification methods.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "control/controller_config.h"

namespace railstab::hil {

enum class DelaySignal { kSine, kChirp };

struct DelaySignalSetup {
  DelaySignal signal = DelaySignal::kSine;
  std::vector<double> frequencies_hz{1, 2, 5, 10};  // kSine: one after the other
  double periods = 20;                               // kSine: periods per frequency
  double frequency_min_hz = 0.5, frequency_max_hz = 10, chirp_duration = 20;  // kChirp
  double amplitude = 1000;        // N
  double transport_delay = 0.03;  // s
  double sample_time = 1e-3;      // s
  double noise = 0;               // N, load-cell noise standard deviation
  std::uint64_t seed = 1;
  ActuatorConfig actuator;        // IDEAL or INERTIAL with its inner loop

  double Duration() const;
  std::size_t Samples() const;
  // InvalidArgument naming the field under `prefix` and the allowed range;
  // ResourceExhausted past max_samples.
  void Validate(std::string_view prefix, std::size_t max_samples) const;
};

struct DelayRecord {
  std::vector<double> time, command, measured;
  bool stroke_tripped = false;  // the emulator hit its end stop (the record is then not linear)
};

DelayRecord GenerateDelayRecord(const DelaySignalSetup& setup);
// The command alone, at k sample_time for k < Samples(): the test signal a
// rig's actuator is driven with.
std::vector<double> DelayCommand(const DelaySignalSetup& setup);

}  // namespace railstab::hil
