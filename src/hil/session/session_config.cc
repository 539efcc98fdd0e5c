#include "hil/session/session_config.h"

#include <algorithm>

#include <fmt/format.h>

#include "core/errors.h"
#include "core/validate.h"

namespace railstab::hil {

const char* PositionName(int position) {
  static constexpr const char* kNames[] = {"B1_FRONT", "B1_REAR", "B2_FRONT", "B2_REAR"};
  return position >= 0 && position < kPositions ? kNames[position] : "?";
}

const char* ChannelModeName(ChannelMode mode) {
  switch (mode) {
    case ChannelMode::kOff: return "OFF";
    case ChannelMode::kHardware: return "HARDWARE";
    case ChannelMode::kIdealDelayed: return "IDEAL_DELAYED";
    case ChannelMode::kEmulated: return "EMULATED";
  }
  return "?";
}

bool SessionConfig::has_hardware() const {
  return std::any_of(channels.begin(), channels.end(),
                     [](const SessionChannel& c) { return c.mode == ChannelMode::kHardware; });
}

namespace {
int TwentyMsCycles(double period) {
  return std::max(3, static_cast<int>(std::ceil(0.020 / period - 1e-9)));
}
}  // namespace

int SessionConfig::MeasTimeoutCycles() const {
  return meas_timeout_cycles > 0 ? meas_timeout_cycles : TwentyMsCycles(period());
}
int SessionConfig::MaxMeasAge() const {
  if (max_meas_age > 0) return max_meas_age;
  // LOCKSTEP: the age is the emulator's delay line, structural, not late.
  return pace == Pace::kLockstep ? 100000 : MeasTimeoutCycles();
}
int SessionConfig::AdapterWatchdogCycles() const {
  const int ceiling = std::max(1, static_cast<int>(std::floor(0.100 / period() + 1e-9)));
  const int cycles = adapter_watchdog_cycles > 0 ? adapter_watchdog_cycles : TwentyMsCycles(period());
  return std::min(cycles, ceiling);
}
int SessionConfig::DelayCycles(int position) const {
  return static_cast<int>(std::llround(channels[position].delay / period()));
}
std::uint64_t SessionConfig::Cycles() const {
  return static_cast<std::uint64_t>(std::llround(duration / period())) + 1;
}
std::uint64_t SessionConfig::RampOutCycles() const {
  return static_cast<std::uint64_t>(std::llround(ramp_out / period()));
}

void SessionConfig::Validate(const std::string& prefix) const {
  auto f = [&](std::string_view field) { return JoinField(prefix, field); };
  RequirePositive(f("duration"), duration);
  RequireInRange(f("model_step"), model_step, 1e-5, 0.01);
  RequireInRange(f("substeps"), substeps, 1, 100);
  RequireInRange(f("exchange_period"), exchange_steps, 1, 10);
  RequireNonNegative(f("settle_time"), settle_time);
  if (settle_time >= duration) {
    throw InvalidArgument(fmt::format("{} must be below duration ({} s), got {}", f("settle_time"), duration,
                                      settle_time));
  }
  RequireNonNegative(f("ramp_in"), ramp_in);
  RequireNonNegative(f("ramp_out"), ramp_out);
  RequireInRange(f("ramp_in"), ramp_in, 0, 60);
  RequireInRange(f("ramp_out"), ramp_out, 0, 60);
  if (!(amplitude_scale > 0 && amplitude_scale <= 1)) {
    throw InvalidArgument(fmt::format("{} must be in (0, 1], got {}", f("track.amplitude_scale"), amplitude_scale));
  }
  RequireInRange(f("dry_run"), dry_run, 0, 30);
  RequireInRange(f("lockstep_timeout"), lockstep_timeout, 0.01, 60);
  RequireInRange(f("telemetry_rate"), telemetry_rate, 1, 1000);
  RequirePositive(f("limits.force_max"), limits.force_max);
  RequirePositive(f("limits.rate_max"), limits.rate_max);
  RequirePositive(f("limits.stroke_trip"), limits.stroke_trip);
  RequireNonNegative(f("limits.force_trip"), limits.force_trip);
  RequireInRange(f("watchdog.meas_timeout_cycles"), meas_timeout_cycles, 0, 100000);
  RequireInRange(f("watchdog.max_meas_age"), max_meas_age, 0, 100000);
  RequireInRange(f("watchdog.adapter_watchdog_cycles"), adapter_watchdog_cycles, 0, 65535);
  RequireInRange(f("overruns.max_consecutive"), overruns.max_consecutive, 1, 1000000);
  RequireInRange(f("overruns.max_lag_periods"), overruns.max_lag_periods, 1, 1000000);
  RequireInRange(f("overruns.max_ratio"), overruns.max_ratio, 0, 1);
  RequireInRange(f("overruns.startup_grace_cycles"), overruns.startup_grace_cycles, 0, 1000000);
  RequireInRange(f("realtime.cpu"), realtime.cpu, -1, 1023);
  RequireInRange(f("realtime.priority"), realtime.priority, 1, 99);
  RequireInRange(f("realtime.spin_us"), realtime.spin_us, 0, 1000);
  if (controller) {
    controller->Validate(f("controller"));
    if (controller->delay != 0) {
      throw InvalidArgument(fmt::format(
          "{} must be 0 in a session: the loop delay is the link's (HARDWARE) or each channel's "
          "channels[].delay, got {}",
          f("controller.delay"), controller->delay));
    }
  }
  if (pid_in_adapter()) {
    if (!controller) {
      throw InvalidArgument(fmt::format("{} ADAPTER needs the controller's gains (controller.lateral)",
                                        f("controller.location")));
    }
    // The adapter's PID is a plain backward-difference PID (docs/hil.md).
    if (controller->derivative_filter_time != 0) {
      throw InvalidArgument(fmt::format(
          "{} must be 0 with controller.location ADAPTER: the adapter's PID has no derivative filter, got {} s",
          f("controller.derivative_filter_time"), controller->derivative_filter_time));
    }
  }
  const double P = period();
  if (P * 1e6 != std::round(P * 1e6)) {
    throw InvalidArgument(fmt::format("{} must be a whole number of microseconds, got {} s",
                                      f("exchange_period"), P));
  }
  const int bogies = plant == SessionPlant::kLinearBogie ? 1 : 2;
  int hardware = 0;
  std::array<int, kMaxChannels> used{};
  for (int p = 0; p < kPositions; ++p) {
    const SessionChannel& c = channels[p];
    const std::string field = f(fmt::format("channels[{}]", PositionName(p)));
    if (c.mode != ChannelMode::kOff && p >= 2 * bogies) {
      throw InvalidArgument(fmt::format("{}: the linear bogie has only B1_FRONT and B1_REAR, got mode {}", field,
                                        ChannelModeName(c.mode)));
    }
    if (c.mode == ChannelMode::kHardware) {
      ++hardware;
      RequireInRange(field + ".adapter_channel", c.adapter_channel, 0, kMaxChannels - 1);
      if (used[c.adapter_channel]++) {
        throw InvalidArgument(fmt::format("{}.adapter_channel {} is mapped twice", field, c.adapter_channel));
      }
      if (!std::isnan(c.gain)) RequirePositive(field + ".gain", c.gain);
      RequirePositive(field + ".omega1", c.omega1);
    }
    if (c.mode == ChannelMode::kIdealDelayed || c.mode == ChannelMode::kEmulated) {
      RequireInRange(field + ".delay", c.delay, 0, 1.0);
      const double cycles = c.delay / P;
      if (std::abs(cycles - std::round(cycles)) > 1e-9 * std::max(1.0, cycles)) {
        throw InvalidArgument(fmt::format(
            "{}.delay must be a whole number of exchange periods ({} s), got {} s", field, P, c.delay));
      }
    }
    if (c.mode == ChannelMode::kEmulated) c.emulated.actuator.Validate(field + ".actuator");
  }
  if (pace == Pace::kLockstep && hardware == 0) {
    throw InvalidArgument(fmt::format("{} LOCKSTEP needs at least one HARDWARE channel (an emulator rig)",
                                      f("pace")));
  }
  if (hardware > 0 && overruns.policy == OverrunPolicy::kCountOnly && pace == Pace::kRealTime &&
      !emulator_rig) {
    throw InvalidArgument(fmt::format("{} COUNT_ONLY is for benchmarks and emulator rigs, not hardware",
                                      f("overruns.policy")));
  }
}

}  // namespace railstab::hil
