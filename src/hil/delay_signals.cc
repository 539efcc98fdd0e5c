#include "hil/delay_signals.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/errors.h"
#include "core/validate.h"
#include "hil/emulated_actuator.h"

namespace railstab::hil {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kInnerRate = 5000;  // Hz, the emulator's default inner rate

// The command at t (0 before the start).
double Command(const DelaySignalSetup& s, double t) {
  if (t < 0) return 0;
  if (s.signal == DelaySignal::kChirp) {
    if (t > s.chirp_duration) return 0;
    const double rate = (s.frequency_max_hz - s.frequency_min_hz) / s.chirp_duration;
    return s.amplitude * std::sin(kTwoPi * (s.frequency_min_hz * t + 0.5 * rate * t * t));
  }
  // Each sine starts at its own zero crossing, so the record is continuous.
  for (double f : s.frequencies_hz) {
    const double length = s.periods / f;
    if (t < length) return s.amplitude * std::sin(kTwoPi * f * t);
    t -= length;
  }
  return 0;
}

}  // namespace

double DelaySignalSetup::Duration() const {
  if (signal == DelaySignal::kChirp) return chirp_duration;
  double d = 0;
  for (double f : frequencies_hz) d += periods / f;
  return d;
}

std::size_t DelaySignalSetup::Samples() const {
  return static_cast<std::size_t>(std::llround(Duration() / sample_time)) + 1;
}

void DelaySignalSetup::Validate(std::string_view prefix, std::size_t max_samples) const {
  RequireInRange(JoinField(prefix, "sample_time"), sample_time, 1e-5, 0.01);
  const double f_max = 0.2 / sample_time;
  auto frequency = [&](std::string_view field, double f) {
    if (!std::isfinite(f) || f <= 0 || f > f_max) {
      throw InvalidArgument(fmt::format("{} must be in (0, {:g}] Hz (0.2 / sample_time), got {:g}",
                                        JoinField(prefix, field), f_max, f));
    }
  };
  if (signal == DelaySignal::kSine) {
    if (frequencies_hz.empty() || frequencies_hz.size() > 64) {
      throw InvalidArgument(fmt::format("{} must hold 1 to 64 frequencies, got {}",
                                        JoinField(prefix, "frequencies_hz"), frequencies_hz.size()));
    }
    for (double f : frequencies_hz) frequency("frequencies_hz", f);
    RequireInRange(JoinField(prefix, "periods"), periods, 2, 1e4);
  } else {
    frequency("frequency_min_hz", frequency_min_hz);
    frequency("frequency_max_hz", frequency_max_hz);
    RequireInRange(JoinField(prefix, "chirp_duration"), chirp_duration, 1, 3600);
  }
  RequireInRange(JoinField(prefix, "amplitude"), amplitude, 1e-6, 1e7);
  RequireInRange(JoinField(prefix, "transport_delay"), transport_delay, 0, 1);
  RequireInRange(JoinField(prefix, "noise"), noise, 0, 1e7);
  actuator.Validate(JoinField(prefix, "actuator"));
  if (Samples() > max_samples) {
    throw ResourceExhausted(fmt::format("the generated record has {} samples; the server allows {}", Samples(),
                                        max_samples));
  }
}

DelayRecord GenerateDelayRecord(const DelaySignalSetup& s) {
  const int inner = std::max(1, static_cast<int>(std::lround(s.sample_time * kInnerRate)));
  const double h = s.sample_time / inner;
  EmulatedActuatorSetup e;
  e.actuator = s.actuator;
  e.inner_rate_hz = 1 / h;
  e.coil_limit_N = s.actuator.coil_force_limit;
  e.stroke_trip_m = s.actuator.stroke_limit;
  e.noise_N = s.noise;
  e.seed = s.seed;
  EmulatedActuator actuator(e);
  DelayRecord r;
  const std::size_t n = s.Samples();
  r.time.resize(n);
  r.command.resize(n);
  r.measured.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = k * s.sample_time;
    if (k > 0) {
      // The delayed command, held over each inner step as the emulator holds it.
      for (int i = 0; i < inner; ++i) actuator.Step(Command(s, t - s.sample_time + i * h - s.transport_delay), 1);
    }
    actuator.Step(Command(s, t - s.transport_delay), 0);
    r.time[k] = t;
    r.command[k] = Command(s, t);
    r.measured[k] = actuator.Sample().f_t;
  }
  r.stroke_tripped = actuator.tripped();
  return r;
}

std::vector<double> DelayCommand(const DelaySignalSetup& s) {
  std::vector<double> command(s.Samples());
  for (std::size_t k = 0; k < command.size(); ++k) command[k] = Command(s, static_cast<double>(k) * s.sample_time);
  return command;
}

}  // namespace railstab::hil
