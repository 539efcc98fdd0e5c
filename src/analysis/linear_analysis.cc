#include "analysis/linear_analysis.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analysis/critical_speed.h"
#include "analysis/eigen_analysis.h"
#include "analysis/frequency_response.h"
#include "control/loop_limits.h"
#include "core/errors.h"
#include "core/validate.h"
#include "solve/sampled_data.h"

namespace railstab {

namespace {

constexpr double kCriticalSpeedTolerance = 0.1;  // m/s, docs/analysis.md
constexpr std::size_t kMaxSpeedPoints = 2000;
constexpr std::size_t kMaxFrequencyPoints = 10000;

// Whole steps from speed_min that stay within speed_max. A speed within
// 1e-9 of a step is taken as on the grid, so 200..450 km/h in 10 km/h steps
// (in m/s, not exact in binary) ends on 450 km/h, not one short of it.
double GridSteps(double lo, double hi, double step) {
  return std::floor((hi - lo) / step + 1e-9);
}

// speed_max closes the grid when it is not on a whole step.
bool EndsOffGrid(double lo, double hi, double step) {
  return hi - (lo + GridSteps(lo, hi, step) * step) > 1e-9 * step;
}

}  // namespace

double FrequencyResponseRow::phase_deg() const {
  return std::arg(value) * 180 / std::numbers::pi;
}

std::vector<double> LinearAnalysisConfig::Speeds() const {
  const double steps = GridSteps(speed_min, speed_max, speed_step);
  std::vector<double> v;
  for (int i = 0; i <= static_cast<int>(steps); ++i) v.push_back(speed_min + i * speed_step);
  if (EndsOffGrid(speed_min, speed_max, speed_step)) {
    v.push_back(speed_max);
  } else {
    v.back() = speed_max;
  }
  return v;
}

std::vector<double> LinearAnalysisConfig::Frequencies() const {
  if (!frequencies_hz.empty()) return frequencies_hz;
  std::vector<double> f(static_cast<std::size_t>(frequency_points));
  const double ratio = std::log(frequency_max_hz / frequency_min_hz);
  for (int i = 0; i < frequency_points; ++i) {
    f[i] = frequency_min_hz * std::exp(ratio * i / (frequency_points - 1));
  }
  f.front() = frequency_min_hz;
  f.back() = frequency_max_hz;
  return f;
}

void LinearAnalysisConfig::Validate(std::string_view prefix) const {
  auto f = [&](std::string_view name) { return JoinField(prefix, name); };
  bogie.Validate(f("bogie"));
  RequirePositive(f("speed"), speed);
  RequirePositive(f("speed_min"), speed_min);
  RequirePositive(f("speed_max"), speed_max);
  if (!(speed_min <= speed_max)) {
    throw InvalidArgument(fmt::format("{} must be >= {} ({}), got {}", f("speed_max"),
                                      f("speed_min"), speed_min, speed_max));
  }
  RequirePositive(f("speed_step"), speed_step);
  const double speeds = GridSteps(speed_min, speed_max, speed_step) + 1 +
                        (EndsOffGrid(speed_min, speed_max, speed_step) ? 1 : 0);
  if (!(speeds <= static_cast<double>(kMaxSpeedPoints))) {
    throw ResourceExhausted(fmt::format(
        "{}..{} in steps of {} ({} m/s) gives {:.0f} speeds; at most {} are allowed",
        f("speed_min"), f("speed_max"), f("speed_step"), speed_step, speeds, kMaxSpeedPoints));
  }
  RequirePositive(f("sample_time"), sample_time);
  if (!(sample_time <= 0.1)) {
    throw InvalidArgument(
        fmt::format("{} must be in (0, 0.1] s, got {}", f("sample_time"), sample_time));
  }

  if (!frequencies_hz.empty()) {
    if (frequencies_hz.size() > kMaxFrequencyPoints) {
      throw ResourceExhausted(fmt::format("{} has {} frequencies; at most {} are allowed",
                                          f("frequencies_hz"), frequencies_hz.size(),
                                          kMaxFrequencyPoints));
    }
    for (std::size_t i = 0; i < frequencies_hz.size(); ++i) {
      RequirePositive(fmt::format("{}[{}]", f("frequencies_hz"), i), frequencies_hz[i]);
    }
  } else {
    RequirePositive(f("frequency_min_hz"), frequency_min_hz);
    RequirePositive(f("frequency_max_hz"), frequency_max_hz);
    if (!(frequency_min_hz < frequency_max_hz)) {
      throw InvalidArgument(fmt::format("{} must be > {} ({}), got {}", f("frequency_max_hz"),
                                        f("frequency_min_hz"), frequency_min_hz,
                                        frequency_max_hz));
    }
    if (frequency_points < 2) {
      throw InvalidArgument(
          fmt::format("{} must be >= 2, got {}", f("frequency_points"), frequency_points));
    }
    if (static_cast<std::size_t>(frequency_points) > kMaxFrequencyPoints) {
      throw ResourceExhausted(fmt::format("{} is {}; at most {} are allowed",
                                          f("frequency_points"), frequency_points,
                                          kMaxFrequencyPoints));
    }
  }

  actuator.Validate(f("actuator"));
  if (!controller) return;
  controller->Validate(f("controller"));
  RequireDelayWithinLimit(f("controller.delay"), controller->delay, f("sample_time"),
                          sample_time);
}

namespace {

// Fractions of the progress bar: the controlled eigenvalues are the cost.
struct Progress {
  const RunControl& control;
  double begin = 0, end = 1;
  void At(double fraction_of_phase) const {
    control.ReportProgress(begin + (end - begin) * fraction_of_phase);
  }
};

void NoteUnstableAtStart(const char* system, const CriticalSpeed& c, double speed_min,
                         std::vector<std::string>& notes) {
  if (!c.unstable_at_start) return;
  notes.push_back(fmt::format(
      "{} bogie already unstable at speed_min = {} m/s: its critical speed is reported as "
      "speed_min, the true crossing is at or below it",
      system, speed_min));
}

}  // namespace

LinearAnalysisResult AnalyseLinear(const LinearAnalysisConfig& config,
                                   const RunControl& control) {
  config.Validate("linear_analysis");
  const std::vector<double> grid = config.Speeds();
  const bool controlled = config.controller.has_value();
  const double n = static_cast<double>(grid.size());
  LinearAnalysisResult result;

  const Progress passive_progress{control, 0.0, controlled ? 0.05 : 0.9};
  std::vector<bool> unstable(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    control.ThrowIfCancelled();
    const Eigen::VectorXcd s = PassiveEigenvalues(config, grid[i]);
    unstable[i] = PassiveUnstable(s);
    AppendPassiveRows(grid[i], s, result.eigenvalues);
    passive_progress.At((i + 1) / n);
  }
  const CriticalSpeed passive = SearchCriticalSpeed(
      grid, unstable,
      [&](double v) { return PassiveUnstable(PassiveEigenvalues(config, v)); },
      kCriticalSpeedTolerance, control);
  result.critical_speed_passive = passive.speed;
  NoteUnstableAtStart("passive", passive, config.speed_min, result.notes);
  result.least_damping_passive = LeastDamping(PassiveEigenvalues(config, config.speed));

  if (controlled) {
    const Progress grid_progress{control, 0.05, 0.85};
    int omitted = 0, structural = 0;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      control.ThrowIfCancelled();
      const ControlledEigenvalues e = ControlledEigenvaluesAt(config, grid[i]);
      unstable[i] = e.unstable;
      omitted += AppendControlledRows(grid[i], config.sample_time, e, result.eigenvalues);
      for (const bool flag : e.z.structural) structural += flag ? 1 : 0;
      grid_progress.At((i + 1) / n);
    }
    const double expected_steps =
        std::max(1.0, std::ceil(std::log2(config.speed_step / kCriticalSpeedTolerance)));
    const Progress bisection_progress{control, 0.85, 0.95};
    int steps = 0;
    const CriticalSpeed c = SearchCriticalSpeed(
        grid, unstable,
        [&](double v) {
          const bool u = ControlledEigenvaluesAt(config, v).unstable;
          bisection_progress.At(std::min(1.0, ++steps / expected_steps));
          return u;
        },
        kCriticalSpeedTolerance, control);
    result.critical_speed_controlled = c.speed;
    NoteUnstableAtStart("controlled", c, config.speed_min, result.notes);
    if (omitted > 0) {
      result.notes.push_back(fmt::format(
          "{} controlled eigenvalue(s) with |z| < {} (pure delay-line states, z = 0) have no "
          "finite s = ln(z)/T and are left out of the eigenvalue rows",
          omitted, kDelayLineEigenvalue));
    }
    if (structural > 0) {
      result.notes.push_back(fmt::format(
          "{} structural mode(s) at z = 1 over all speeds (integrating PID channel driving an "
          "INERTIAL actuator, which passes no steady force) are listed with structural = 1 "
          "and excluded from the stability verdict; the integrator winds the stroke away",
          structural));
    }
  }

  control.ThrowIfCancelled();
  AppendFrequencyResponse(config, config.Frequencies(), control, result.frequency_response);
  control.ReportProgress(1.0);
  return result;
}

}  // namespace railstab
