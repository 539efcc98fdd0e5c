#include "adapter/hil_conversion.h"

#include <cmath>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include "adapter/spec_conversion.h"
#include "adapter/vehicle_conversion.h"
#include "core/errors.h"
#include "core/read_file.h"
#include "core/validate.h"
#include "hil/session/session_plant.h"

namespace railstab::jobs {
namespace {

std::string Field(std::string_view prefix, std::string_view name) { return JoinField(prefix, name); }

hil::InnerLoopCode InnerCode(v1::InnerLoop loop) {
  switch (loop) {
    case v1::DIRECT: return hil::InnerLoopCode::kDirect;
    case v1::INTEGRAL: return hil::InnerLoopCode::kIntegral;
    case v1::PHASE_LAG: return hil::InnerLoopCode::kPhaseLag;
    default: return hil::InnerLoopCode::kRigDefault;
  }
}

}  // namespace

HilSessionJobConfig ValidatedHilSession(std::string_view prefix, const v1::HilSession& s,
                                        const ServiceLimits& limits) {
  HilSessionJobConfig out;
  hil::SessionConfig& c = out.session;
  out.rig = s.rig();
  if (s.has_solver() && s.solver() != v1::RK4) {
    throw InvalidArgument(fmt::format("{} must be fixed-step (RK4): a real-time cycle needs bounded work",
                                      Field(prefix, "solver")));
  }
  c.plant = s.plant() == v1::HilSession::VEHICLE ? hil::SessionPlant::kVehicle : hil::SessionPlant::kLinearBogie;
  if (s.plant() != v1::HilSession::VEHICLE && s.plant() != v1::HilSession::LINEAR_BOGIE) {
    throw InvalidArgument(fmt::format("{} must be LINEAR_BOGIE or VEHICLE", Field(prefix, "plant")));
  }
  if (s.has_duration()) c.duration = s.duration();
  if (s.has_model_step()) c.model_step = s.model_step();
  c.substeps = s.has_substeps() ? static_cast<int>(s.substeps()) : (c.plant == hil::SessionPlant::kVehicle ? 2 : 1);
  if (s.has_exchange_period()) {
    const double n = s.exchange_period() / c.model_step;
    if (!(n >= 1 - 1e-9) || std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) > 10) {
      throw InvalidArgument(fmt::format("{} must be N model_step with N = 1..10 ({} s), got {} s",
                                        Field(prefix, "exchange_period"), c.model_step, s.exchange_period()));
    }
    c.exchange_steps = static_cast<int>(std::lround(n));
  }
  if (s.has_settle_time()) c.settle_time = s.settle_time();
  c.pace = s.pace() == v1::HilSession::LOCKSTEP ? hil::Pace::kLockstep : hil::Pace::kRealTime;
  c.send_phase = s.send_phase() == v1::HilSession::AFTER_STEP ? hil::SendPhase::kAfterStep : hil::SendPhase::kTopOfCycle;
  c.on_missing = s.on_missing() == v1::HilSession::EXTRAPOLATE_1 ? hil::OnMissing::kExtrapolate1 : hil::OnMissing::kHold;
  if (s.has_ramp_in()) c.ramp_in = s.ramp_in();
  if (s.has_ramp_out()) c.ramp_out = s.ramp_out();
  if (s.has_dry_run()) c.dry_run = s.dry_run();
  if (s.has_lockstep_timeout()) c.lockstep_timeout = s.lockstep_timeout();
  if (s.has_telemetry_rate()) c.telemetry_rate = s.telemetry_rate();
  c.amplitude_scale = s.track().has_amplitude_scale() ? s.track().amplitude_scale() : 1.0;
  const double P = c.model_step * c.exchange_steps;

  if (s.has_controller()) {
    if (s.controller().location() == v1::ADAPTER) c.controller_location = hil::ControllerLocation::kAdapter;
    if (s.controller().has_sample_time() && std::abs(s.controller().sample_time() - P) > 1e-12) {
      throw InvalidArgument(fmt::format("{} must equal the exchange period ({} s) or be left out, got {} s",
                                        Field(prefix, "controller.sample_time"), P, s.controller().sample_time()));
    }
    v1::Controller linear;
    linear.ParseFromString(s.controller().SerializeAsString());
    if (!linear.has_delay()) linear.set_delay(0);
    c.controller = ConvertController(Field(prefix, "controller"), linear);
  }

  // The plant, through the conversions of the offline kinds, over the whole
  // session (the run, the ramp-out and the safe phase).
  const double span = c.duration + c.ramp_out + 2.0;
  if (c.plant == hil::SessionPlant::kLinearBogie) {
    v1::LinearSimulation ls;
    *ls.mutable_bogie() = s.bogie();
    if (s.has_speed()) ls.set_speed(s.speed());
    ls.set_input_model(s.input_model());
    *ls.mutable_track() = s.track();
    ls.set_duration(span);
    ls.set_sample_time(c.model_step);
    c.linear = ConvertLinearSimulation(prefix, ls);
    c.linear.Validate(prefix);
    if (!s.preset().empty() || s.parameters_size() > 0 || s.has_contact()) {
      throw InvalidArgument(fmt::format("{}: preset, parameters and contact are for plant VEHICLE; LINEAR_BOGIE "
                                        "takes bogie and input_model",
                                        Field(prefix, "plant")));
    }
  } else {
    v1::VehicleSimulation vs;
    vs.set_preset(s.preset());
    vs.set_dof(s.dof());
    *vs.mutable_contact() = s.contact();
    *vs.mutable_parameters() = s.parameters();
    if (s.has_speed()) vs.set_speed(s.speed());
    *vs.mutable_track() = s.track();
    vs.set_duration(span);
    vs.set_settle_time(0);
    vs.set_output_sample_time(P);
    if (s.has_controller()) {
      v1::VehicleController vc = s.controller();
      vc.clear_location();
      vc.clear_sample_time();
      vc.set_delay(0);
      *vs.mutable_controller() = vc;
    }
    vs.set_integrator(v1::RK4);
    vs.set_fixed_step(c.model_step / c.substeps);
    if (s.has_bogie()) {
      throw InvalidArgument(fmt::format("{}: bogie is for plant LINEAR_BOGIE; VEHICLE takes preset and parameters",
                                        Field(prefix, "plant")));
    }
    c.vehicle = ValidatedVehicleSimulation(prefix, vs, limits);
    c.vehicle.controller.reset();
  }

  // Channels: each position at most once; absent positions are OFF.
  std::set<int> seen;
  for (int i = 0; i < s.channels_size(); ++i) {
    const v1::HilSession::Channel& ch = s.channels(i);
    const std::string f = Field(prefix, fmt::format("channels[{}]", i));
    const int p = static_cast<int>(ch.position());
    if (p < 0 || p >= hil::kPositions) throw InvalidArgument(fmt::format("{}.position is not a position", f));
    if (!seen.insert(p).second) {
      throw InvalidArgument(fmt::format("{}.position {} is mapped twice", f, hil::PositionName(p)));
    }
    hil::SessionChannel& sc = c.channels[p];
    switch (ch.mode()) {
      case v1::HilSession::Channel::OFF: sc.mode = hil::ChannelMode::kOff; break;
      case v1::HilSession::Channel::HARDWARE: sc.mode = hil::ChannelMode::kHardware; break;
      case v1::HilSession::Channel::IDEAL_DELAYED: sc.mode = hil::ChannelMode::kIdealDelayed; break;
      case v1::HilSession::Channel::EMULATED: sc.mode = hil::ChannelMode::kEmulated; break;
      default: throw InvalidArgument(fmt::format("{}.mode is not a mode", f));
    }
    if (ch.has_adapter_channel()) {
      if (sc.mode != hil::ChannelMode::kHardware)
        throw InvalidArgument(fmt::format("{}.adapter_channel is for mode HARDWARE", f));
      RequireInRange(f + ".adapter_channel", ch.adapter_channel(), 0, hil::kMaxChannels - 1);
      sc.adapter_channel = static_cast<int>(ch.adapter_channel());
    } else if (sc.mode == hil::ChannelMode::kHardware) {
      throw InvalidArgument(fmt::format("{}.adapter_channel is required with mode HARDWARE", f));
    }
    if (ch.has_inner_loop()) sc.inner_loop = InnerCode(ch.inner_loop());
    if (ch.has_gain()) sc.gain = ch.gain();
    if (ch.has_omega1()) sc.omega1 = ch.omega1();
    if (ch.has_delay() && !ch.delay_from_job().empty())
      throw InvalidArgument(fmt::format("{}: give delay or delay_from_job, not both", f));
    if ((ch.has_delay() || !ch.delay_from_job().empty()) && sc.mode != hil::ChannelMode::kIdealDelayed &&
        sc.mode != hil::ChannelMode::kEmulated)
      throw InvalidArgument(fmt::format("{}.delay is for modes IDEAL_DELAYED and EMULATED", f));
    if (ch.has_delay()) sc.delay = ch.delay();
    out.delay_from_job[p] = ch.delay_from_job();
    if (sc.mode == hil::ChannelMode::kEmulated) {
      v1::Actuator a = ch.actuator();
      a.set_model(v1::INERTIAL);
      sc.emulated.actuator = ConvertActuator(f + ".actuator", a);
      sc.emulated.coil_limit_N = sc.emulated.actuator.coil_force_limit;
      sc.emulated.stroke_trip_m = sc.emulated.actuator.stroke_limit;
      if (ch.has_noise()) {
        RequireNonNegative(f + ".noise", ch.noise());
        sc.emulated.noise_N = ch.noise();
      }
      sc.emulated.seed = 1 + static_cast<std::uint64_t>(p);
    } else if (ch.has_actuator() || ch.has_noise()) {
      throw InvalidArgument(fmt::format("{}.actuator and noise are for mode EMULATED", f));
    }
  }

  const auto& l = s.limits();
  if (l.has_force_max()) c.limits.force_max = l.force_max();
  if (l.has_rate_max()) c.limits.rate_max = l.rate_max();
  if (l.has_stroke_trip()) c.limits.stroke_trip = l.stroke_trip();
  if (l.has_force_trip()) c.limits.force_trip = l.force_trip();
  const auto& w = s.watchdog();
  if (w.has_meas_timeout_cycles()) c.meas_timeout_cycles = static_cast<int>(w.meas_timeout_cycles());
  if (w.has_max_meas_age()) c.max_meas_age = static_cast<int>(w.max_meas_age());
  if (w.has_adapter_watchdog_cycles()) c.adapter_watchdog_cycles = static_cast<int>(w.adapter_watchdog_cycles());
  const auto& o = s.overruns();
  c.overruns.policy = o.policy() == v1::HilSession::COUNT_ONLY ? hil::OverrunPolicy::kCountOnly : hil::OverrunPolicy::kFault;
  if (o.has_max_consecutive()) c.overruns.max_consecutive = static_cast<int>(o.max_consecutive());
  if (o.has_max_lag_periods()) c.overruns.max_lag_periods = o.max_lag_periods();
  if (o.has_max_ratio()) c.overruns.max_ratio = o.max_ratio();
  if (o.has_startup_grace_cycles()) c.overruns.startup_grace_cycles = static_cast<int>(o.startup_grace_cycles());
  const auto& r = s.realtime();
  if (r.has_cpu()) c.realtime.cpu = r.cpu();
  if (r.has_lock_memory()) c.realtime.lock_memory = r.lock_memory();
  if (r.has_fifo()) c.realtime.fifo = r.fifo();
  if (r.has_priority()) c.realtime.priority = r.priority();
  if (r.has_require_fifo()) c.realtime.require_fifo = r.require_fifo();
  if (r.has_spin_us()) c.realtime.spin_us = r.spin_us();
  if (r.has_cpu() && r.cpu() >= 0) {
    const unsigned cores = std::thread::hardware_concurrency();
    if (cores > 0 && static_cast<unsigned>(r.cpu()) >= cores) {
      throw InvalidArgument(fmt::format("{} must be a core of this machine (0..{}), got {}",
                                        Field(prefix, "realtime.cpu"), cores - 1, r.cpu()));
    }
  }
  out.emulator_args.assign(s.emulator().args().begin(), s.emulator().args().end());
  if (s.has_fault_injection()) {
    out.stall_at = s.fault_injection().stall_at();
    out.stall = s.fault_injection().stall();
    RequireNonNegative(Field(prefix, "fault_injection.stall_at"), out.stall_at);
    RequireInRange(Field(prefix, "fault_injection.stall"), out.stall, 0, 1);
  }
  // A channel that takes its delay from a job is checked when it runs; it
  // validates here with one period.
  hil::SessionConfig check = c;
  check.emulator_rig = true;  // COUNT_ONLY is checked against the rig's kind in ApplyRig
  for (int p = 0; p < hil::kPositions; ++p)
    if (!out.delay_from_job[p].empty()) check.channels[p].delay = P;
  check.Validate(std::string(prefix));
  const double cycles = (c.duration + c.ramp_out) / P;
  if (cycles > static_cast<double>(limits.max_samples)) {
    throw ResourceExhausted(fmt::format("{} / exchange_period gives {:.0f} cycles, the server's limit is {}",
                                        Field(prefix, "duration"), cycles, limits.max_samples));
  }
  if (c.duration > limits.max_duration) {
    throw ResourceExhausted(fmt::format("{} is {} s, the server's limit is {} s", Field(prefix, "duration"),
                                        c.duration, limits.max_duration));
  }
  return out;
}

const v1::HilRig* ApplyRig(std::string_view prefix, const v1::HilRigs& rigs, const v1::HilSession& spec,
                           HilSessionJobConfig& config) {
  hil::SessionConfig& c = config.session;
  if (config.rig.empty()) {
    if (c.has_hardware()) {
      throw InvalidArgument(fmt::format("{} is required with a HARDWARE channel", Field(prefix, "rig")));
    }
    if (c.pid_in_adapter()) {
      throw InvalidArgument(fmt::format("{} is required with controller.location ADAPTER (the adapter runs the PID)",
                                        Field(prefix, "rig")));
    }
    return nullptr;
  }
  const v1::HilRig* rig = nullptr;
  std::string known;
  for (const v1::HilRig& r : rigs.rigs()) {
    known += (known.empty() ? "" : ", ") + r.id();
    if (r.id() == config.rig) rig = &r;
  }
  if (!rig) {
    throw InvalidArgument(fmt::format("{} '{}' is not a rig of this server ({})", Field(prefix, "rig"), config.rig,
                                      known.empty() ? "it has none: start it with --hil-rigs FILE"
                                                    : "rigs: " + known));
  }
  c.emulator_rig = rig->kind() == v1::HilRig::EMULATOR;
  auto tighten = [&](const char* name, bool job_has, double& job, bool rig_has, double rig_value, const char* unit) {
    if (!rig_has) return;
    if (!job_has) {
      job = rig_value;
    } else if (job > rig_value) {
      throw InvalidArgument(fmt::format("{} {} {} exceeds the rig's {} {}: a job may only tighten the rig's limits",
                                        Field(prefix, std::string("limits.") + name), job, unit, rig_value, unit));
    }
  };
  const auto& jl = spec.limits();
  const auto& rl = rig->limits();
  tighten("force_max", jl.has_force_max(), c.limits.force_max, rl.has_force_max(), rl.force_max(), "N");
  tighten("rate_max", jl.has_rate_max(), c.limits.rate_max, rl.has_rate_max(), rl.rate_max(), "N/s");
  tighten("stroke_trip", jl.has_stroke_trip(), c.limits.stroke_trip, rl.has_stroke_trip(), rl.stroke_trip(), "m");
  const auto& jw = spec.watchdog();
  const auto& rw = rig->watchdog();
  if (rw.has_meas_timeout_cycles()) {
    if (!jw.has_meas_timeout_cycles()) {
      c.meas_timeout_cycles = static_cast<int>(rw.meas_timeout_cycles());
    } else if (jw.meas_timeout_cycles() > rw.meas_timeout_cycles()) {
      throw InvalidArgument(fmt::format("{} {} exceeds the rig's {}: a job may only tighten it",
                                        Field(prefix, "watchdog.meas_timeout_cycles"), jw.meas_timeout_cycles(),
                                        rw.meas_timeout_cycles()));
    }
  }
  if (rw.has_adapter_watchdog_cycles()) {
    if (!jw.has_adapter_watchdog_cycles()) {
      c.adapter_watchdog_cycles = static_cast<int>(rw.adapter_watchdog_cycles());
    } else if (jw.adapter_watchdog_cycles() > rw.adapter_watchdog_cycles()) {
      throw InvalidArgument(fmt::format("{} {} exceeds the rig's {}: a job may only tighten it",
                                        Field(prefix, "watchdog.adapter_watchdog_cycles"),
                                        jw.adapter_watchdog_cycles(), rw.adapter_watchdog_cycles()));
    }
  }
  const bool rig_fifo = rig->has_require_fifo() ? rig->require_fifo() : rig->kind() == v1::HilRig::UDP;
  if (spec.realtime().has_require_fifo() && !spec.realtime().require_fifo() && rig_fifo) {
    throw InvalidArgument(fmt::format("{} false: rig '{}' requires SCHED_FIFO", Field(prefix, "realtime.require_fifo"),
                                      rig->id()));
  }
  if (!spec.realtime().has_require_fifo()) c.realtime.require_fifo = rig_fifo;
  if (c.pace == hil::Pace::kLockstep && rig->kind() != v1::HilRig::EMULATOR) {
    throw InvalidArgument(fmt::format("{} LOCKSTEP is for EMULATOR rigs only; rig '{}' is UDP hardware",
                                      Field(prefix, "pace"), rig->id()));
  }
  c.Validate(std::string(prefix));
  return rig;
}

v1::HilRigs LoadHilRigs(const std::filesystem::path& path) {
  const auto text = ReadFileBytes(path);
  if (!text) throw InvalidArgument(fmt::format("--hil-rigs: cannot read {}", path.string()));
  v1::HilRigs rigs;
  google::protobuf::util::JsonParseOptions options;
  const auto status = google::protobuf::util::JsonStringToMessage(*text, &rigs, options);
  if (!status.ok()) {
    throw InvalidArgument(fmt::format("--hil-rigs {}: {}", path.string(), std::string(status.message())));
  }
  std::set<std::string> ids;
  for (int i = 0; i < rigs.rigs_size(); ++i) {
    const v1::HilRig& r = rigs.rigs(i);
    const std::string f = fmt::format("--hil-rigs {}: rigs[{}]", path.string(), i);
    if (r.id().empty() || r.id().size() > 32) throw InvalidArgument(f + ".id must be 1..32 characters");
    if (!ids.insert(r.id()).second) throw InvalidArgument(fmt::format("{}.id '{}' is given twice", f, r.id()));
    if (r.kind() == v1::HilRig::UDP && r.endpoint().empty())
      throw InvalidArgument(f + ".endpoint is required for kind UDP (\"host:port\")");
    if (r.kind() == v1::HilRig::EMULATOR && !r.endpoint().empty())
      throw InvalidArgument(f + ".endpoint is for kind UDP; an EMULATOR rig is spawned on loopback");
    const auto& l = r.limits();
    if (l.has_force_max()) RequirePositive(f + ".limits.force_max", l.force_max());
    if (l.has_rate_max()) RequirePositive(f + ".limits.rate_max", l.rate_max());
    if (l.has_stroke_trip()) RequirePositive(f + ".limits.stroke_trip", l.stroke_trip());
  }
  return rigs;
}

}  // namespace railstab::jobs
