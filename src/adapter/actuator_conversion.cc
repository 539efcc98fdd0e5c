#include "adapter/actuator_conversion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "adapter/spec_conversion.h"
#include "control/actuator_path.h"
#include "core/errors.h"
#include "core/validate.h"

namespace railstab::jobs {
namespace {

#define RAILSTAB_TAKE(from, to, field) \
  if ((from).has_##field()) (to).field = (from).field()

InnerLoop ToLoop(v1::InnerLoop loop) {
  switch (loop) {
    case v1::INTEGRAL: return InnerLoop::kIntegral;
    case v1::PHASE_LAG: return InnerLoop::kPhaseLag;
    default: return InnerLoop::kDirect;
  }
}

// The study runs every inner loop, so each loop's gain is taken (unlike
// ConvertActuator, which rejects the gains of the loops not chosen).
ActuatorConfig StudyActuator(std::string_view prefix, const v1::Actuator& a) {
  if (a.has_model() && a.model() != v1::INERTIAL) {
    throw InvalidArgument(fmt::format("{} must be INERTIAL or omitted: the study is of the inertial actuator",
                                      JoinField(prefix, "model")));
  }
  ActuatorConfig c;
  c.model = ActuatorModel::kInertial;
  RAILSTAB_TAKE(a, c, moving_mass);
  RAILSTAB_TAKE(a, c, natural_frequency_hz);
  RAILSTAB_TAKE(a, c, damping_ratio);
  RAILSTAB_TAKE(a, c, force_feedback_gain);
  RAILSTAB_TAKE(a, c, integral_gain);
  RAILSTAB_TAKE(a, c, phase_lag_gain);
  RAILSTAB_TAKE(a, c, phase_lag_omega1);
  RAILSTAB_TAKE(a, c, stroke_limit);
  RAILSTAB_TAKE(a, c, coil_force_limit);
  return c;
}

ForceDemandConfig ConvertDemand(std::string_view prefix, const v1::ForceDemand& d) {
  ForceDemandConfig c;
  const bool sines = d.frequencies_hz_size() > 0 || d.amplitudes_size() > 0;
  const bool rows = d.time_size() > 0 || d.force_size() > 0;
  const int sources = int(sines) + int(d.has_chirp()) + int(d.has_step()) + int(rows);
  if (sources > 1) {
    throw InvalidArgument(fmt::format("{} takes one of frequencies_hz/amplitudes, chirp, step or time/force, got {}",
                                      prefix, sources));
  }
  if (d.has_chirp()) {
    c.kind = DemandKind::kChirp;
    if (d.chirp().has_frequency_start_hz()) c.chirp_start_hz = d.chirp().frequency_start_hz();
    if (d.chirp().has_frequency_end_hz()) c.chirp_end_hz = d.chirp().frequency_end_hz();
    if (d.chirp().has_amplitude()) c.chirp_amplitude = d.chirp().amplitude();
  } else if (d.has_step()) {
    c.kind = DemandKind::kStep;
    if (d.step().has_amplitude()) c.step_amplitude = d.step().amplitude();
    c.step_time = d.step().time();
  } else if (rows) {
    c.kind = DemandKind::kRows;
    c.time.assign(d.time().begin(), d.time().end());
    c.force.assign(d.force().begin(), d.force().end());
  } else {
    if (d.frequencies_hz_size() > 0) c.frequencies_hz.assign(d.frequencies_hz().begin(), d.frequencies_hz().end());
    if (d.amplitudes_size() > 0) c.amplitudes.assign(d.amplitudes().begin(), d.amplitudes().end());
  }
  return c;
}

// Rows must be uniformly sampled: the methods work on sample indices.
double UniformStep(std::string_view field, const std::vector<double>& time) {
  const double dt = time[1] - time[0];
  for (std::size_t i = 1; i < time.size(); ++i) {
    const double step = time[i] - time[i - 1];
    if (!std::isfinite(step) || !(dt > 0) || std::abs(step - dt) > 1e-6 * dt) {
      throw InvalidArgument(fmt::format("{} must be uniformly spaced and increasing: step {} is {:g} s, the first {:g} s",
                                        field, i, step, dt));
    }
  }
  return dt;
}

bool HasGenerationFields(const v1::HilDelayIdentification& s) {
  return s.has_signal() || s.frequencies_hz_size() > 0 || s.has_periods() || s.has_frequency_min_hz() ||
         s.has_frequency_max_hz() || s.has_chirp_duration() || s.has_amplitude() || s.has_transport_delay() ||
         s.has_sample_time() || s.has_noise();
}

void ConvertRows(std::string_view prefix, const v1::HilDelayIdentification& s, const ServiceLimits& limits,
                 DelayIdentificationJobConfig& c) {
  if (HasGenerationFields(s)) {
    throw InvalidArgument(fmt::format("{}: with recorded rows (time, command, measured) the fields that generate a "
                                      "record (signal, frequencies_hz, periods, amplitude, transport_delay, "
                                      "sample_time, noise, ...) must be omitted", prefix));
  }
  if (s.time_size() < 16 || s.command_size() != s.time_size() || s.measured_size() != s.time_size()) {
    throw InvalidArgument(fmt::format("{}, {} and {} must have the same length, at least 16, got {}, {} and {}",
                                      JoinField(prefix, "time"), JoinField(prefix, "command"),
                                      JoinField(prefix, "measured"), s.time_size(), s.command_size(),
                                      s.measured_size()));
  }
  if (static_cast<std::size_t>(s.time_size()) > limits.max_samples) {
    throw ResourceExhausted(fmt::format("{} has {} rows; the server allows {}", JoinField(prefix, "time"),
                                        s.time_size(), limits.max_samples));
  }
  c.generated = false;
  c.time.assign(s.time().begin(), s.time().end());
  c.command.assign(s.command().begin(), s.command().end());
  c.measured.assign(s.measured().begin(), s.measured().end());
  for (double v : c.command) RequireFinite(JoinField(prefix, "command"), v);
  for (double v : c.measured) RequireFinite(JoinField(prefix, "measured"), v);
  c.identify.sample_time = UniformStep(JoinField(prefix, "time"), c.time);
}

void ConvertGeneration(std::string_view prefix, const v1::HilDelayIdentification& s, const ServiceLimits& limits,
                       DelayIdentificationJobConfig& c) {
  hil::DelaySignalSetup& g = c.setup;
  g.signal = s.signal() == v1::HilDelayIdentification::CHIRP ? hil::DelaySignal::kChirp : hil::DelaySignal::kSine;
  if (s.frequencies_hz_size() > 0) g.frequencies_hz.assign(s.frequencies_hz().begin(), s.frequencies_hz().end());
  RAILSTAB_TAKE(s, g, periods);
  RAILSTAB_TAKE(s, g, frequency_min_hz);
  RAILSTAB_TAKE(s, g, frequency_max_hz);
  RAILSTAB_TAKE(s, g, chirp_duration);
  RAILSTAB_TAKE(s, g, amplitude);
  RAILSTAB_TAKE(s, g, transport_delay);
  RAILSTAB_TAKE(s, g, sample_time);
  RAILSTAB_TAKE(s, g, noise);
  RAILSTAB_TAKE(s, g, seed);
  g.actuator = ConvertActuator(JoinField(prefix, "actuator"), s.actuator());
  g.Validate(prefix, limits.max_samples);
  c.identify.sample_time = g.sample_time;
}

// Welch segments long enough to resolve the lowest sine (four bins below
// it, so that the Hann main lobes of neighbouring lines barely overlap), else
// 2048; a power of two, at most half the record.
int DefaultFftPoints(const DelayIdentificationJobConfig& c, std::size_t samples) {
  std::size_t wanted = 2048;
  if (c.generated && c.setup.signal == hil::DelaySignal::kSine) {
    const double f_low = *std::min_element(c.setup.frequencies_hz.begin(), c.setup.frequencies_hz.end());
    wanted = static_cast<std::size_t>(std::ceil(4 / (f_low * c.setup.sample_time)));
  }
  std::size_t n = 16;
  while (n < wanted && 2 * n <= samples / 2) n *= 2;
  return static_cast<int>(n);
}

void ConvertIdentification(std::string_view prefix, const v1::HilDelayIdentification& s,
                           DelayIdentificationJobConfig& c) {
  DelayIdentificationConfig& id = c.identify;
  RAILSTAB_TAKE(s, id, max_delay);
  RAILSTAB_TAKE(s, id, bootstrap_samples);
  RAILSTAB_TAKE(s, id, seed);
  const std::size_t samples = c.generated ? c.setup.Samples() : c.time.size();
  if (s.has_fft_points()) {
    id.fft_points = s.fft_points();
  } else {
    id.fft_points = DefaultFftPoints(c, samples);
  }
  const double duration = (samples - 1) * id.sample_time;
  if (!(id.max_delay >= 2 * id.sample_time && id.max_delay <= std::min(1.0, duration / 2))) {
    throw InvalidArgument(fmt::format("{} must be in [{:g}, {:g}] s (two samples to half the record, at most 1 s), got {:g}",
                                      JoinField(prefix, "max_delay"), 2 * id.sample_time, std::min(1.0, duration / 2),
                                      id.max_delay));
  }
  if (id.bootstrap_samples < 10 || id.bootstrap_samples > 100000) {
    throw InvalidArgument(fmt::format("{} must be in [10, 100000], got {}", JoinField(prefix, "bootstrap_samples"),
                                      id.bootstrap_samples));
  }
  if (id.fft_points < 16 || static_cast<std::size_t>(id.fft_points) > samples) {
    throw InvalidArgument(fmt::format("{} must be in [16, {}] (the record's samples), got {}",
                                      JoinField(prefix, "fft_points"), samples, id.fft_points));
  }
  const ActuatorConfig actuator = c.generated ? c.setup.actuator : ConvertActuator(JoinField(prefix, "actuator"), s.actuator());
  if (!c.generated) actuator.Validate(JoinField(prefix, "actuator"));
  if (actuator.model == ActuatorModel::kInertial) {
    const ActuatorPath path = MakeActuatorPath(actuator, 1);
    id.model = [path](double f) { return BlockedForceResponse(path, {0.0, 2 * std::numbers::pi * f}); };
  }
}

#undef RAILSTAB_TAKE

}  // namespace

ActuatorStudyConfig ValidatedActuatorStudy(std::string_view prefix, const v1::ActuatorStudy& s,
                                           const ServiceLimits& limits) {
  ActuatorStudyConfig c;
  c.actuator = StudyActuator(JoinField(prefix, "actuator"), s.actuator());
  if (s.strategies_size() > 0) {
    c.strategies.clear();
    for (int loop : s.strategies()) c.strategies.push_back(ToLoop(static_cast<v1::InnerLoop>(loop)));
  }
  c.demand = ConvertDemand(JoinField(prefix, "demand"), s.demand());
  if (s.has_duration()) {
    RequireInRange(JoinField(prefix, "duration"), s.duration(), 1e-3, limits.max_duration);
    c.duration = s.duration();
  }
  if (s.has_sample_time()) c.sample_time = s.sample_time();
  if (s.has_settle_time()) {
    RequireNonNegative(JoinField(prefix, "settle_time"), s.settle_time());
    c.settle_time = s.settle_time();
  }
  if (s.has_frequency_min_hz()) c.frequency_min_hz = s.frequency_min_hz();
  if (s.has_frequency_max_hz()) c.frequency_max_hz = s.frequency_max_hz();
  if (s.has_frequency_points()) c.frequency_points = s.frequency_points();
  if (c.frequency_points > 0 && static_cast<std::size_t>(c.frequency_points) > limits.max_frequency_points) {
    throw ResourceExhausted(fmt::format("{} is {}; the server allows {}", JoinField(prefix, "frequency_points"),
                                        c.frequency_points, limits.max_frequency_points));
  }
  c.Validate(prefix, limits.max_samples);
  return c;
}

DelayIdentificationJobConfig ValidatedDelayIdentification(std::string_view prefix,
                                                          const v1::HilDelayIdentification& s,
                                                          const ServiceLimits& limits) {
  DelayIdentificationJobConfig c;
  const bool rows = s.time_size() > 0 || s.command_size() > 0 || s.measured_size() > 0;
  if (!s.rig().empty()) {
    // On a rig: the delay and the noise are the rig's, and the rig's
    // actuator answers, not an emulated one.
    if (rows) {
      throw InvalidArgument(fmt::format("{}: with a rig the record is measured; time, command and measured must "
                                        "be omitted", JoinField(prefix, "rig")));
    }
    for (const auto& [has, name] : {std::pair{s.has_transport_delay(), "transport_delay"},
                                    std::pair{s.has_noise(), "noise"}}) {
      if (has) {
        throw InvalidArgument(fmt::format("{} is the rig's own with {}: omit it", JoinField(prefix, name),
                                          JoinField(prefix, "rig")));
      }
    }
    c.rig = s.rig();
    c.adapter_channel = s.has_adapter_channel() ? static_cast<int>(s.adapter_channel()) : 0;
    RequireInRange(JoinField(prefix, "adapter_channel"), c.adapter_channel, 0, 7);
  } else if (s.has_adapter_channel() || s.has_overruns()) {
    throw InvalidArgument(fmt::format("{} and {} are for a record measured on a rig: give {} too",
                                      JoinField(prefix, "adapter_channel"), JoinField(prefix, "overruns"),
                                      JoinField(prefix, "rig")));
  }
  if (rows) {
    ConvertRows(prefix, s, limits, c);
  } else {
    ConvertGeneration(prefix, s, limits, c);
    if (!c.rig.empty()) c.setup.transport_delay = 0;
  }
  ConvertIdentification(prefix, s, c);
  return c;
}

}  // namespace railstab::jobs
