#include "vehicle/vehicle_simulation.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "control/control_path.h"
#include "control/loop_clock.h"
#include "control/sampled_loop.h"
#include "core/errors.h"
#include "core/validate.h"
#include "vehicle/vehicle_indices.h"

namespace railstab {

namespace {

// The control paths of both bogies, stepped together: the loop's Path.
class VehicleControlPath {
 public:
  struct Commands {
    std::array<LoopCommands, 2> bogie;
    std::array<ActingCommands, 2> acting;
  };
  struct State {
    std::array<std::optional<ControlPath::State>, 2> bogie;
    std::optional<std::array<DelayLine, 2>> remote_delay;
  };

  VehicleControlPath(const ControllerConfig& c, double T, double lever_arm, int bogies,
                     const RemoteController* remote)
      : split_(SplitDelay(c.delay, T)), bogies_(bogies), remote_(remote), T_(T) {
    for (int j = 0; j < bogies; ++j) paths_[j].emplace(c, T, lever_arm);
  }
  State Start() const {
    State s;
    if (remote_) {
      s.remote_delay.emplace(std::array<DelayLine, 2>{DelayLine(split_), DelayLine(split_)});
    } else {
      for (int j = 0; j < bogies_; ++j) s.bogie[j].emplace(paths_[j]->Start());
    }
    return s;
  }
  void Step(State& s, std::size_t k, const Eigen::Vector4d& measured, Commands& c) const {
    if (remote_) {
      // The peer computes the commands; the loop delay stays here.
      const std::array<double, kActuators> u = remote_->exchange(k, static_cast<double>(k) * T_, measured);
      for (int j = 0; j < 2; ++j) {
        c.bogie[j].computed = Eigen::Vector2d(u[2 * j], u[2 * j + 1]);
        (*s.remote_delay)[j].Push(k, c.bogie[j].computed, c.bogie[j].acting);
        c.acting[j] = c.bogie[j].acting;
      }
      return;
    }
    for (int j = 0; j < bogies_; ++j) {
      paths_[j]->Step(*s.bogie[j], k, measured.segment<2>(2 * j), c.bogie[j]);
      c.acting[j] = c.bogie[j].acting;
    }
  }
  const DelaySplit& split() const { return split_; }

 private:
  std::array<std::optional<ControlPath>, 2> paths_;
  DelaySplit split_;
  int bogies_;
  const RemoteController* remote_;
  double T_;
};

// The vehicle as the loop's plant: Advance integrates over the sample
// interval, in two pieces when the delay splits it.
class VehicleSampledPlant {
 public:
  VehicleSampledPlant(const VehicleModel& model, VehicleIntegrator& integrator, double T, DelaySplit split)
      : model_(model), integrator_(integrator), T_(T), split_(split) {}
  Eigen::Vector4d Measure() const {
    const double* x = integrator_.state().data();
    Eigen::Vector4d m = Eigen::Vector4d::Zero();
    m.head<2>() = model_.Measure(0, x);
    if (model_.bogies() > 1) m.tail<2>() = model_.Measure(1, x);
    return m;
  }
  void Advance(std::size_t k, const std::array<ActingCommands, 2>& acting) {
    const double t0 = static_cast<double>(k) * T_, t1 = static_cast<double>(k + 1) * T_;
    if (split_.split()) {
      integrator_.Advance(t0 + split_.remainder, Commands(acting, true));
    }
    integrator_.Advance(t1, Commands(acting, false));
  }
  static std::array<double, kActuators> Commands(const std::array<ActingCommands, 2>& a, bool older) {
    std::array<double, kActuators> u{};
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d& c = older ? a[j].older : a[j].newer;
      u[2 * j] = c(0);
      u[2 * j + 1] = c(1);
    }
    return u;
  }
  const VehicleIntegrator& integrator() const { return integrator_; }

 private:
  const VehicleModel& model_;
  VehicleIntegrator& integrator_;
  double T_;
  DelaySplit split_;
};

// Passive runs step with no path: zero commands.
struct PassivePath {
  struct Commands {
    std::array<LoopCommands, 2> bogie;
    std::array<ActingCommands, 2> acting;
  };
  struct State {};
  State Start() const { return {}; }
  void Step(State&, std::size_t, const Eigen::Vector4d&, Commands&) const {}
};

// Which recorded columns and how to fill them.
class Recorder {
 public:
  Recorder(const VehicleModel& model, const VehicleSimulationConfig& config) : model_(model), config_(config) {
    const char* bodies[] = {"carbody", "frame1", "frame2", "wheelset1", "wheelset2", "wheelset3", "wheelset4"};
    Add("t");
    auto wanted = [&](int b) { return model.has_bogie(b == 2 || b >= 5 ? 1 : 0); };
    for (int b = 0; b < kBodies; ++b) {
      if (!wanted(b)) continue;
      for (int c = 0; c < kCoordinates; ++c) {
        if (model.Index(static_cast<Body>(b), static_cast<Coordinate>(c)) < 0) continue;
        static const char* coords[] = {"y", "z", "roll", "pitch", "yaw"};
        Add(fmt::format("{}_{}", coords[c], bodies[b]));
        positions_.push_back({b, c});
      }
    }
    for (int b = 0; b < 3; ++b) {
      if (!wanted(b) || model.Index(static_cast<Body>(b), Coordinate::kY) < 0) continue;
      for (int c : {0, 2, 4}) {
        if (model.Index(static_cast<Body>(b), static_cast<Coordinate>(c)) < 0) continue;
        static const char* coords[] = {"acc_y", "", "acc_roll", "", "acc_yaw"};
        Add(fmt::format("{}_{}", coords[c], bodies[b]));
        accelerations_.push_back({b, c});
      }
    }
    if (model.bogies() == 2) {
      Add("floor_acc_front");
      Add("floor_acc_rear");
    }
    for (int j = 0; j < model.bogies(); ++j) {
      for (const char* a : {"front", "rear"}) Add(fmt::format("F_{}{}", a, j + 1));
    }
    for (int j = 0; j < model.bogies(); ++j) {
      for (const char* a : {"front", "rear"}) Add(fmt::format("F_cmd_{}{}", a, j + 1));
    }
    if (model.actuator_path()) {
      for (int j = 0; j < model.bogies(); ++j) {
        for (const char* a : {"front", "rear"}) Add(fmt::format("z_{}{}", a, j + 1));
        for (const char* a : {"front", "rear"}) Add(fmt::format("F_a_{}{}", a, j + 1));
      }
    }
    for (int w = 0; w < model.wheelsets(); ++w) Add(fmt::format("track_wheelset{}", w + 1));
    {
      for (int d = 0; d < 2 * model.bogies(); ++d) Add(fmt::format("yaw_damper{}_force", d + 1));
    }
    contact_.columns.push_back("t");
    for (int w = 0; w < model.wheelsets(); ++w) {
      for (const char* side : {"left", "right"}) {
        for (const char* q : {"N", "xi", "eta", "spin", "Tx", "Ty", "Y", "Q"}) {
          contact_.columns.push_back(fmt::format("{}_{}{}", q, side, w + 1));
        }
      }
    }
    contact_.values.assign(contact_.columns.size(), {});
  }

  void Record(double t, const VehicleOutputs& o, const std::array<LoopCommands, 2>& cmd) {
    std::size_t i = 0;
    Push(i, t);
    for (auto [b, c] : positions_) Push(i, o.position(b, c));
    for (auto [b, c] : accelerations_) Push(i, o.acceleration(b, c));
    const VehicleParameters& p = model_.config().parameters;
    if (model_.bogies() == 2) {
      const double zp = p.floor_height - p.carbody_cg_height;
      for (int j = 0; j < 2; ++j) {
        const double xp = j == 0 ? p.bogie_pivot_half_distance : -p.bogie_pivot_half_distance;
        double a = o.acceleration(0, 0) + xp * o.acceleration(0, 4) - zp * o.acceleration(0, 2);
        if (config_.gravity_in_ride_index) a += 9.81 * o.position(0, 2);
        Push(i, a);
      }
    }
    for (int j = 0; j < model_.bogies(); ++j) {
      for (int a = 0; a < 2; ++a) Push(i, o.actuator_force[2 * j + a]);
    }
    for (int j = 0; j < model_.bogies(); ++j) {
      for (int a = 0; a < 2; ++a) Push(i, cmd[j].computed(a));
    }
    if (model_.actuator_path()) {
      for (int j = 0; j < model_.bogies(); ++j) {
        for (int a = 0; a < 2; ++a) Push(i, o.actuator_stroke[2 * j + a]);
        for (int a = 0; a < 2; ++a) Push(i, o.coil_force[2 * j + a]);
      }
    }
    for (int w = 0; w < model_.wheelsets(); ++w) Push(i, o.track_lateral[w]);
    {
      for (int d = 0; d < 2 * model_.bogies(); ++d) Push(i, o.yaw_damper_force[d]);
    }
    std::size_t c = 0;
    contact_.values[c++].push_back(t);
    for (int w = 0; w < model_.wheelsets(); ++w) {
      for (int s = 0; s < 2; ++s) {
        const WheelOutputs& h = o.wheels[w][s];
        for (double v : {h.normal, h.longitudinal_creepage, h.lateral_creepage, h.spin, h.longitudinal_force,
                         h.lateral_force, h.track_lateral, h.track_vertical}) {
          contact_.values[c++].push_back(v);
        }
      }
    }
  }

  // Room for `rows` records in every column, so that recording never moves them.
  void Reserve(std::size_t rows) {
    for (auto* table : {&series_, &contact_}) {
      for (auto& column : table->values) column.reserve(rows);
    }
  }

  TimeSeries& series() { return series_; }
  TimeSeries& contact() { return contact_; }

 private:
  void Add(std::string name) {
    series_.columns.push_back(std::move(name));
    series_.values.emplace_back();
  }
  void Push(std::size_t& i, double v) { series_.values[i++].push_back(v); }
  const VehicleModel& model_;
  const VehicleSimulationConfig& config_;
  TimeSeries series_, contact_;
  std::vector<std::pair<int, int>> positions_, accelerations_;
};

}  // namespace

void VehicleSimulationConfig::Validate() const {
  RequirePositive("speed", speed);
  RequireInRange("speed", speed, 1e-3, 150);
  RequirePositive("duration", duration);
  RequireInRange("output_sample_time", output_sample_time, 1e-4, 0.01);
  RequireNonNegative("settle_time", settle_time);
  if (!(settle_time < duration)) {
    throw InvalidArgument(fmt::format("settle_time must be < duration ({} s), got {}", duration, settle_time));
  }
  const double samples = duration / output_sample_time;
  if (samples > 2e7) {
    throw ResourceExhausted(fmt::format("duration / output_sample_time = {:.0f} samples exceeds the limit of 2e7",
                                        samples));
  }
  if (controller) controller->Validate("controller");
  if (integrator.kind == VehicleIntegratorKind::kRk4) {
    const double ratio = output_sample_time / integrator.fixed_step;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1) {
      throw InvalidArgument(fmt::format(
          "integrator: the RK4 step {} s must divide output_sample_time {} s into whole steps",
          integrator.fixed_step, output_sample_time));
    }
  }
  for (TrackChannel c : EffectiveTrackChannels(*this)) {
    if (c == TrackChannel::kVertical && model.dof != VehicleDof::kFull) {
      throw InvalidArgument("track.channels: VERTICAL needs dof FULL (LATERAL has no vertical motion)");
    }
  }
}

std::vector<TrackChannel> DefaultTrackChannels(VehicleDof dof) {
  switch (dof) {
    case VehicleDof::kBogie6: return {TrackChannel::kAlignment};
    case VehicleDof::kFull: return {TrackChannel::kAlignment, TrackChannel::kCrossLevel, TrackChannel::kVertical};
    case VehicleDof::kLateral: break;
  }
  return {TrackChannel::kAlignment, TrackChannel::kCrossLevel};
}

std::vector<TrackChannel> EffectiveTrackChannels(const VehicleSimulationConfig& config) {
  return config.channels.empty() ? DefaultTrackChannels(config.model.dof) : config.channels;
}

std::shared_ptr<const VehicleTrack> BuildVehicleTrack(const VehicleSimulationConfig& config,
                                                      const VehicleModel& model) {
  double x_min = 0, x_max = 0;
  for (int b = 3; b < 3 + (model.wheelsets() == 2 ? 2 : 4); ++b) {
    x_min = std::min(x_min, model.BodyX(static_cast<Body>(b)));
    x_max = std::max(x_max, model.BodyX(static_cast<Body>(b)));
  }
  const double s_min = x_min, s_max = config.speed * config.duration + x_max;
  // Each channel asked for, from the one TrackConfig; the spectral channels
  // draw their phases from seed + ChannelSeedOffset (track_irregularity.h).
  std::shared_ptr<const TrackIrregularity> channel[3];
  for (TrackChannel c : EffectiveTrackChannels(config)) {
    const int index = static_cast<int>(c);
    if (index < 0 || index > 2) throw InvalidArgument(fmt::format("track.channels: unknown channel {}", index));
    auto& built = channel[index];
    if (built) continue;
    built = config.track.Build("track", c);
    if (config.track.source == TrackConfig::Source::kTable) {
      static_cast<const TabulatedIrregularity&>(*built).RequireCovers(s_min, s_max, "track.file");
    }
  }
  auto get = [&](TrackChannel c) { return channel[static_cast<int>(c)].get(); };
  return std::make_shared<VehicleTrack>(get(TrackChannel::kAlignment), get(TrackChannel::kVertical),
                                        get(TrackChannel::kCrossLevel), s_min, s_max);
}

VehicleSimulationResult RunVehicleSimulation(const VehicleSimulationConfig& config, const RunControl& control,
                                             const RemoteController* remote) {
  config.Validate();
  const auto start = std::chrono::steady_clock::now();
  VehicleModel model(config.model, config.speed);
  if (config.deceleration != 0) {
    if (config.deceleration < 0 || config.speed - config.deceleration * config.duration <= 0) {
      throw InvalidArgument(fmt::format("deceleration must be >= 0 and leave a positive speed at the end, got {} m/s^2",
                                        config.deceleration));
    }
    model.set_deceleration(-config.deceleration);
  }
  model.set_track(BuildVehicleTrack(config, model));
  if (config.integrator.kind == VehicleIntegratorKind::kRk4) {
    const double measure = Rk4StabilityMeasure(model, config.integrator.fixed_step);
    if (measure >= 2.5) {
      throw InvalidArgument(fmt::format(
          "integrator: RK4 with a {} s step is unstable for this case (h |lambda_max| = {:.2f}, needs < 2.5); "
          "use a smaller fixed_step or CVODE",
          config.integrator.fixed_step, measure));
    }
  }
  const double T = config.output_sample_time;
  const std::size_t steps = static_cast<std::size_t>(std::llround(config.duration / T));
  if (config.initial_state.size() != 0 && config.initial_state.size() != model.states()) {
    throw InvalidArgument(fmt::format("initial_state has {} values, the model has {} states",
                                      config.initial_state.size(), model.states()));
  }
  VehicleIntegrator integrator(model, config.integrator,
                               config.initial_state.size() ? config.initial_state
                                                           : Eigen::VectorXd::Zero(model.states()));
  const double lever = config.model.parameters.actuator_lever_arm;
  std::optional<VehicleControlPath> path;
  DelaySplit split;
  if (config.controller || remote) {
    ControllerConfig c = config.controller.value_or(ControllerConfig{});
    path.emplace(c, T, lever, model.bogies(), remote);
    split = path->split();
  }
  VehicleSampledPlant plant(model, integrator, T, split);
  Recorder recorder(model, config);
  recorder.Reserve(steps + 1);
  VehicleOutputs outputs;
  Eigen::VectorXd scratch(model.states());
  VehicleSimulationResult result;
  OfflineClock clock(&control, steps + 1, [&](std::size_t) {
    if (control.on_series) control.on_series(recorder.series(), steps + 1);
  });
  auto observe = [&](std::size_t k, const VehicleSampledPlant& p, const auto& commands) {
    std::array<double, kActuators> acting{};
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d& a = commands.acting[j].at_sample(split);
      acting[2 * j] = a(0);
      acting[2 * j + 1] = a(1);
    }
    const double t = static_cast<double>(k) * T;
    const VehicleFault f = model.Derivative(t, p.integrator().state().data(), acting, scratch.data(), &outputs);
    if (f) throw VehicleRunError(f.Describe(), t);
    recorder.Record(t, outputs, commands.bogie);
  };
  std::size_t recorded = 0;
  try {
    if (path) {
      recorded = RunSampledLoop(plant, &*path, clock, steps, observe);
    } else {
      PassivePath passive;
      recorded = RunSampledLoop(plant, &passive, clock, steps, observe);
    }
  } catch (const VehicleRunError& e) {
    result.failure = fmt::format("{} at t = {:.4f} s", e.what(), e.time());
    result.failure_time = e.time();
    result.stable = false;
  } catch (const RemoteControllerError& e) {
    // Not the vehicle's failure: the records up to here stay, and the
    // message already names the step.
    if (!e.cancelled()) {
      result.failure = e.what();
      result.failure_time = recorder.series().values.front().empty() ? 0 : recorder.series().values.front().back();
    }
  }
  if (control.on_series) control.on_series(recorder.series(), steps + 1);
  result.complete = result.failure.empty() && recorded == steps + 1;
  result.series = std::move(recorder.series());
  result.contact = std::move(recorder.contact());
  result.statistics = integrator.statistics();
  result.rhs_evaluations = result.statistics.rhs_evaluations;
  result.solver_steps = result.statistics.steps;
  result.final_state = integrator.state();
  if (result.complete) control.ReportProgress(1.0);
  ComputeVehicleIndices(model, config, result);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace railstab
