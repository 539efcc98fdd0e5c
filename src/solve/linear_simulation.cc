#include "solve/linear_simulation.h"

#include <cmath>
#include <mutex>
#include <vector>

#include <fmt/format.h>

#include "control/loop_limits.h"
#include "core/errors.h"
#include "core/validate.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"
#include "solve/simulation_loop.h"

namespace railstab {

namespace {

std::size_t WholeSamples(std::string_view field, double duration, double T) {
  const double n = duration / T;
  // A count a run can hold and a double still counts exactly (2^53); the
  // service's own limits (max_duration, max_samples) are far below it.
  constexpr double kMaxSamples = 9007199254740992.0;
  if (!(n < kMaxSamples)) {
    throw InvalidArgument(fmt::format(
        "{} ({} s) must be less than 2^53 samples of sample_time ({} s), got {:.6g} samples",
        field, duration, T, n));
  }
  const double nearest = std::round(n);
  if (std::abs(n - nearest) > 1e-9 * std::max(1.0, n)) {
    throw InvalidArgument(fmt::format(
        "{} ({} s) must be a whole number of sample_time ({} s); {} samples is not whole",
        field, duration, T, n));
  }
  return static_cast<std::size_t>(nearest);
}

// The track at s0 + i ds in blocks, so that a long run's setup can be
// cancelled. Blocks are a multiple of the synthesis's reseed interval.
std::vector<double> SampleTrack(const TrackIrregularity& track, double s0, double ds,
                                std::size_t n, const RunControl& control) {
  constexpr std::size_t kBlock = 1 << 16;
  if (n <= kBlock) return track.Sample(s0, ds, n);
  std::vector<double> out;
  out.reserve(n);
  for (std::size_t first = 0; first < n; first += kBlock) {
    control.ThrowIfCancelled();
    const auto block = track.Sample(s0 + static_cast<double>(first) * ds, ds,
                                    std::min(kBlock, n - first));
    out.insert(out.end(), block.begin(), block.end());
  }
  return out;
}

}  // namespace

void LinearSimulationConfig::Validate(std::string_view prefix) const {
  auto f = [&](std::string_view name) { return JoinField(prefix, name); };
  bogie.Validate(f("bogie"));
  RequireInRange(f("speed"), speed, 1e-3, 300);
  RequirePositive(f("duration"), duration);
  RequireInRange(f("sample_time"), sample_time, 1e-6, 0.1);
  if (sample_time > duration) {
    throw InvalidArgument(fmt::format("{} must be <= duration ({} s), got {}",
                                      f("sample_time"), duration, sample_time));
  }
  WholeSamples(f("duration"), duration, sample_time);
  RequireNonNegative(f("settle_time"), settle_time);
  if (!(settle_time < duration)) {
    throw InvalidArgument(fmt::format("{} must be < duration ({} s), got {}",
                                      f("settle_time"), duration, settle_time));
  }
  if (controller) {
    controller->Validate(f("controller"));
    RequireDelayWithinLimit(f("controller.delay"), controller->delay, f("sample_time"),
                            sample_time);
  }
  actuator.Validate(f("actuator"));
  track.RequireAlignmentOnly(f("track"));
}

struct LinearSimulationCase::Impl {
  LinearSimulationConfig config;
  LinearBogie bogie;
  ContinuousPlant bare;       // bogie alone: the passive run
  ContinuousPlant actuated;   // bogie with the configured actuators
  std::size_t steps = 0;      // N; samples are N + 1
  std::size_t settle_index = 0;
  std::vector<double> track1, track2;  // alignment at the wheelsets, t_k

  Impl(const LinearSimulationConfig& c, const SimulationLimits& limits,
       const RunControl& control)
      : config(c),
        bogie(c.bogie, c.speed, c.input_model, "linear_simulation.bogie"),
        bare(MakePlant(bogie, ActuatorConfig{})),
        actuated(MakePlant(bogie, c.actuator)) {
    steps = WholeSamples("linear_simulation.duration", c.duration, c.sample_time);
    if (steps + 1 > limits.max_samples) {
      throw ResourceExhausted(fmt::format(
          "linear_simulation.duration / sample_time gives {} samples; this server allows at "
          "most {}",
          steps + 1, limits.max_samples));
    }
    settle_index = static_cast<std::size_t>(std::ceil(c.settle_time / c.sample_time - 1e-9));
    const auto track = c.track.Build("linear_simulation.track");
    const double b = c.bogie.half_wheelbase;
    const double ds = c.speed * c.sample_time;
    if (c.track.source == TrackConfig::Source::kTable) {
      static_cast<const TabulatedIrregularity&>(*track).RequireCovers(
          -b, c.speed * c.duration + b, "linear_simulation.track.file");
    }
    track1 = SampleTrack(*track, b, ds, steps + 1, control);
    track2 = SampleTrack(*track, -b, ds, steps + 1, control);
    case_delay = c.controller ? c.controller->delay : ControllerConfig{}.delay;
    bare_discrete = Discretise(bare, c.sample_time, 0.0);
    actuated_discrete = Discretise(actuated, c.sample_time, case_delay);
  }

  double case_delay = 0;
  DiscretePlant bare_discrete;      // delay irrelevant: no commands
  DiscretePlant actuated_discrete;  // at the case's delay

  // The track's share of each step at the case's delay, for the batched
  // objectives: built on first use (n x N doubles, not wanted by a long
  // single run).
  mutable std::once_flag forcing_once;
  mutable TrackForcing forcing;
  const TrackForcing& Forcing() const {
    std::call_once(forcing_once,
                   [&] { forcing = MakeTrackForcing(actuated_discrete, track1, track2, steps); });
    return forcing;
  }

  // The discretisation for a controller: the cached one at the case's delay.
  DiscretePlant DiscreteFor(const std::optional<ControllerConfig>& controller) const {
    if (!controller) return bare_discrete;
    if (controller->delay == case_delay) return actuated_discrete;
    return Discretise(actuated, config.sample_time, controller->delay);
  }

  LoopSetup Setup(const std::optional<ControllerConfig>& controller,
                  const DiscretePlant* discrete) const {
    LoopSetup s;
    s.plant = controller ? &actuated : &bare;
    s.discrete = discrete;
    s.controller = controller;
    s.lever_arm = config.bogie.actuator_lever_arm;
    s.sample_time = config.sample_time;
    s.steps = steps;
    s.settle_index = settle_index;
    s.track1 = &track1;
    s.track2 = &track2;
    s.actuator = config.actuator;
    return s;
  }
};

LinearSimulationCase::LinearSimulationCase(const LinearSimulationConfig& config,
                                           const SimulationLimits& limits,
                                           const RunControl& control) {
  config.Validate("linear_simulation");
  impl_ = std::make_unique<Impl>(config, limits, control);
}

LinearSimulationCase::~LinearSimulationCase() = default;

const LinearSimulationConfig& LinearSimulationCase::config() const { return impl_->config; }

LinearSimulationResult LinearSimulationCase::Run(bool keep_series,
                                                 const RunControl& control) const {
  return Run(impl_->config.controller, keep_series, control);
}

LinearSimulationResult LinearSimulationCase::Run(
    const std::optional<ControllerConfig>& controller, bool keep_series,
    const RunControl& control) const {
  if (controller) controller->Validate("linear_simulation.controller");
  const DiscretePlant d = impl_->DiscreteFor(controller);
  LinearSimulationResult r = RunSimulationLoop(impl_->Setup(controller, &d), keep_series, control);
  r.summary.stability = Stability(controller);
  return r;
}

std::array<double, 2> LinearSimulationCase::Objectives(const ControllerConfig& controller) const {
  if (controller.delay == impl_->case_delay) {
    return RunObjectiveLoop(impl_->Setup(controller, &impl_->actuated_discrete));
  }
  const DiscretePlant d = impl_->DiscreteFor(controller);
  return RunObjectiveLoop(impl_->Setup(controller, &d));
}

LinearSimulationSummary LinearSimulationCase::Summarise(const ControllerConfig& controller) const {
  const DiscretePlant d = impl_->DiscreteFor(controller);
  return RunSimulationLoop(impl_->Setup(controller, &d), false, {}).summary;
}

void LinearSimulationCase::ObjectivesBatch(std::span<const ControllerConfig> controllers,
                                           std::span<std::array<double, 2>> out,
                                           BatchIsa isa) const {
  if (out.size() != controllers.size()) {
    throw InvalidArgument("LinearSimulationCase::ObjectivesBatch: one output per controller");
  }
  std::vector<ControllerConfig> batch;
  std::vector<std::size_t> where;
  batch.reserve(controllers.size());
  where.reserve(controllers.size());
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    if (controllers[i].delay == impl_->case_delay) {
      batch.push_back(controllers[i]);
      where.push_back(i);
    } else {
      out[i] = Objectives(controllers[i]);  // another discretisation: one at a time
    }
  }
  if (batch.empty()) return;
  ObjectiveBatchSetup setup;
  setup.discrete = &impl_->actuated_discrete;
  setup.track = &impl_->Forcing();
  setup.lever_arm = impl_->config.bogie.actuator_lever_arm;
  setup.settle_index = impl_->settle_index;
  std::vector<std::array<double, 2>> result(batch.size());
  RunObjectiveBatch(setup, batch, result, isa);
  for (std::size_t j = 0; j < batch.size(); ++j) out[where[j]] = result[j];
}

StabilityReport LinearSimulationCase::Stability(
    const std::optional<ControllerConfig>& controller) const {
  StabilityReport report;
  if (!controller) {
    const StabilityVerdict v = JudgeStability(impl_->bare_discrete.Phi, 0);
    report.stable = v.stable;
    report.spectral_radius = v.spectral_radius;
    report.note = "passive bogie: eigenvalues of the bare bogie sampled at sample_time";
    return report;
  }
  const ContinuousPlant& p = impl_->actuated;
  const DiscretePlant d = impl_->DiscreteFor(controller);
  const ClosedLoop cl =
      MakeClosedLoop(p, d, *controller, impl_->config.bogie.actuator_lever_arm);
  const StabilityVerdict v = JudgeStability(cl.A, cl.structural);
  report.stable = v.stable;
  report.spectral_radius = v.spectral_radius;
  report.structural_modes = v.structural_modes;
  if (v.structural_modes > 0) {
    report.note = fmt::format(
        "{} structural mode(s) at z = 1 excluded: the PID integrator drives an inertial "
        "actuator that passes no steady force, so the bogie never feels it; watch the stroke",
        v.structural_modes);
  } else {
    report.note = "sampled-data closed loop with the delay as shift states";
  }
  return report;
}

LinearSimulationResult SimulateLinear(const LinearSimulationConfig& config, bool keep_series,
                                      const RunControl& control,
                                      const SimulationLimits& limits) {
  LinearSimulationCase c(config, limits, control);
  return c.Run(keep_series, control);
}

}  // namespace railstab
