#include "emulator.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include <spdlog/spdlog.h>

#include "control/allocation.h"

namespace railstab::emulator {

using namespace railstab::hil;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

const char* FaultName(FaultKind kind) {
  switch (kind) {
    case FaultKind::kNone: return "none";
    case FaultKind::kFreeze: return "freeze";
    case FaultKind::kCrash: return "crash";
    case FaultKind::kStrokeTrip: return "stroke-trip";
    case FaultKind::kNack: return "nack";
  }
  return "unknown";
}

bool ParseFaultAt(const std::string& text, double* seconds, FaultKind* kind, std::string* error) {
  const auto colon = text.find(':');
  const auto fail = [&] {
    *error = "--fault-at '" + text +
             "' must be TIME:KIND, TIME in s (10, 10s, 250ms) >= 0, KIND freeze|crash|stroke-trip|nack";
    return false;
  };
  if (colon == std::string::npos) return fail();
  std::string time = text.substr(0, colon);
  const std::string what = text.substr(colon + 1);
  double scale = 1;
  if (time.size() > 2 && time.ends_with("ms")) {
    scale = 1e-3;
    time.resize(time.size() - 2);
  } else if (time.size() > 1 && time.ends_with("s")) {
    time.resize(time.size() - 1);
  }
  char* end = nullptr;
  const double t = std::strtod(time.c_str(), &end);
  if (time.empty() || *end != '\0' || !(t >= 0)) return fail();
  if (what == "freeze") *kind = FaultKind::kFreeze;
  else if (what == "crash") *kind = FaultKind::kCrash;
  else if (what == "stroke-trip") *kind = FaultKind::kStrokeTrip;
  else if (what == "nack") *kind = FaultKind::kNack;
  else return fail();
  *seconds = t * scale;
  return true;
}

// ---- the rig ---------------------------------------------------------------

bool EmulatedRig::Open(SlaveSetup* d, std::string* error) {
  if (options_.channels < 1 || options_.channels > kMaxChannels) {
    *error = "--channels must be 1.." + std::to_string(kMaxChannels);
    return false;
  }
  d->rig_id = MakeRigId(options_.rig_id);
  d->n_ch = static_cast<std::uint8_t>(options_.channels);
  d->caps = kCapPidInAdapter | kCapDirect | kCapIntegral | kCapPhaseLag | kCapEmulator;
  d->min_period_us = options_.min_period_us;
  d->inner_rate_hz = static_cast<std::uint32_t>(std::lround(options_.inner_rate));
  for (int i = 0; i < options_.channels; ++i) d->limits[i] = {options_.coil_limit, options_.stroke};
  d->base_flags = kAdapterEmulated;
  d->cmd_watchdog = !options_.lockstep;
  return true;
}

EmulatedActuatorSetup EmulatedRig::ChannelSetup(const ChannelConfig& c, int index) const {
  EmulatedActuatorSetup s;
  ActuatorConfig& a = s.actuator;
  a.model = options_.inertial ? ActuatorModel::kInertial : ActuatorModel::kIdeal;
  a.moving_mass = options_.mp;
  a.natural_frequency_hz = options_.fp;
  a.damping_ratio = options_.xi;
  switch (c.inner_loop) {
    case InnerLoopCode::kDirect: a.inner_loop = InnerLoop::kDirect; break;
    case InnerLoopCode::kIntegral: a.inner_loop = InnerLoop::kIntegral; break;
    case InnerLoopCode::kPhaseLag: a.inner_loop = InnerLoop::kPhaseLag; break;
    case InnerLoopCode::kRigDefault: a.inner_loop = options_.inner; break;
  }
  // NaN (or 0 for omega1): the rig's default.
  const double gain = std::isnan(c.gain) ? options_.h : c.gain;
  a.force_feedback_gain = a.integral_gain = a.phase_lag_gain = gain;
  a.phase_lag_omega1 = c.omega1_rad_s > 0 ? c.omega1_rad_s : options_.omega1;
  s.inner_rate_hz = options_.inner_rate;
  s.coil_limit_N = options_.coil_limit;
  s.stroke_trip_m = c.stroke_trip_m > 0 ? std::min(c.stroke_trip_m, options_.stroke) : options_.stroke;
  s.force_limit_N = c.force_limit_N;
  s.rate_limit_N_s = c.rate_limit_N_s;
  s.noise_N = options_.noise_N;
  s.seed = options_.seed * 1000003u + static_cast<std::uint64_t>(index);
  return s;
}

bool EmulatedRig::Configure(const Config& config) {
  config_ = config;
  period_s_ = config.period_us * 1e-6;
  // The period must be whole inner steps, or the ZOH grid would drift.
  const double steps = period_s_ * options_.inner_rate;
  if (std::abs(steps - std::round(steps)) > 1e-9 || std::round(steps) < 1) {
    spdlog::error("CONFIG period_us {} is not a whole number of inner steps at {} Hz",
                  config.period_us, options_.inner_rate);
    return false;
  }
  actuators_.clear();
  applied_.assign(config.n_ch, 0.0);
  for (int i = 0; i < config.n_ch; ++i) {
    const ChannelConfig& c = config.channels[i];
    if (c.adapter_channel == kNoAdapterChannel) actuators_.emplace_back();
    else actuators_.emplace_back(EmulatedActuator(ChannelSetup(c, c.adapter_channel)));
  }
  pid_.reset();
  pid_state_.clear();
  if (config.controller_location == ControllerLocation::kAdapter) {
    if (!(config.pid.lever_arm_m > 0)) {
      spdlog::error("CONFIG lever_arm_m {} must be > 0 with the PID in the adapter",
                    config.pid.lever_arm_m);
      return false;
    }
    ControllerConfig c;
    c.shared_gains = false;
    c.lateral = {config.pid.kp_y, config.pid.ki_y, config.pid.kd_y};
    c.yaw = {config.pid.kp_psi, config.pid.ki_psi, config.pid.kd_psi};
    // Gains arrive in SI units (docs/hil.md): no measurement scale, no
    // derivative filter, no delay.
    c.measurement_scale_y = c.measurement_scale_psi = 1;
    c.derivative_filter_time = 0;
    c.delay = 0;
    pid_.emplace(c, period_s_);
  }
  return true;
}

void EmulatedRig::WriteOutputs(const Config& config, const Cmd& cmd, double scale) {
  const bool enabled = (cmd.flags & kCmdForcesEnabled) != 0 && scale > 0;
  std::array<double, kMaxChannels> demand{};
  if (pid_) {
    if (pid_state_.empty()) pid_state_ = {pid_->Start(), pid_->Start()};
    // F_y/2 +- M/(2 l_m) per bogie, front and rear.
    const Eigen::Matrix2d alloc = AllocationMatrix(config.pid.lever_arm_m);
    std::array<double, 4> by_position{};
    for (int b = 0; b < 2; ++b) {
      const Eigen::Vector2d fm =
          pid_->Step(pid_state_[b], Eigen::Vector2d(cmd.frame[2 * b], cmd.frame[2 * b + 1]));
      const Eigen::Vector2d fr = alloc * fm;
      by_position[2 * b] = fr(0);      // B1_FRONT / B2_FRONT
      by_position[2 * b + 1] = fr(1);  // B1_REAR / B2_REAR
    }
    for (int i = 0; i < config.n_ch; ++i)
      demand[i] = by_position[static_cast<int>(config.channels[i].position)];
  } else {
    for (int i = 0; i < config.n_ch; ++i) demand[i] = cmd.demand[i];
  }
  for (int i = 0; i < config.n_ch && i < static_cast<int>(actuators_.size()); ++i) {
    const double d = enabled ? demand[i] * scale : 0.0;
    applied_[i] = actuators_[i] ? actuators_[i]->LimitDemand(d, period_s_) : d;
  }
}

void EmulatedRig::Step(int steps) {
  for (std::size_t i = 0; i < actuators_.size(); ++i)
    if (actuators_[i]) actuators_[i]->Step(applied_[i], steps);
}

void EmulatedRig::ReadInputs(const Config& config, Meas* meas) {
  meas->n_ch = config.n_ch;
  for (int i = 0; i < config.n_ch && i < static_cast<int>(actuators_.size()); ++i) {
    MeasChannel& m = meas->channels[i];
    if (!actuators_[i]) {
      m = {applied_[i], kNaN, kNaN, kNaN, 0};  // no hardware at this position
      continue;
    }
    const ActuatorSample s = actuators_[i]->Sample(true);
    m = {s.f_c, s.f_t, s.f_a, s.z, s.status};
  }
}

void EmulatedRig::EnterSafeState() {
  // The emulated coil has no slew limit: zero at once (within 10 ms).
  std::fill(applied_.begin(), applied_.end(), 0.0);
  pid_state_.clear();
}

RigHealth EmulatedRig::Health() {
  RigHealth h;
  h.amp_enabled = true;
  h.tared = true;
  h.not_ready = options_.not_ready;
  for (const auto& a : actuators_)
    if (a && a->tripped()) h.limit_trip = true;
  for (std::size_t i = 0; i < actuators_.size() && i < kMaxChannels; ++i) {
    const int ch = config_.channels[i].adapter_channel;
    if (actuators_[i] && ch < kMaxChannels) h.channels[ch].stroke_m = actuators_[i]->z();
  }
  return h;
}

void EmulatedRig::TripAll() {
  for (auto& a : actuators_)
    if (a) a->Trip();
}

// ---- the loop --------------------------------------------------------------

Emulator::Emulator(const EmulatorOptions& options)
    : options_(options),
      rig_(options),
      rng_(options.seed),
      inject_rng_(options.seed ^ 0x9E3779B97F4A7C15ull) {}

std::int64_t Emulator::Delay(double seconds) {
  const double jitter = options_.jitter > 0 ? options_.jitter * uniform_(rng_) : 0.0;
  return static_cast<std::int64_t>(std::llround((seconds + jitter) * 1e9));
}

void Emulator::Flush() {
  if (has_peer_)
    for (int i = 0; i < out_.count; ++i) socket_.SendTo(out_[i], peer_);
  out_.Clear();
}

void Emulator::LogState() {
  if (slave_->state() == logged_state_) return;
  spdlog::info("state {} -> {}", StateName(logged_state_), StateName(slave_->state()));
  const bool was_live = logged_state_ == State::kRunning || logged_state_ == State::kStopping;
  logged_state_ = slave_->state();
  if (was_live && !slave_->OutputsLive()) {
    cmd_line_.clear();  // CMDs still in transit never reach a stopped actuator
    FlushMeasLine(MonotonicNs());
    Flush();
  }
}

int Emulator::Run(const std::atomic<bool>& stop) {
  SlaveSetup setup;
  std::string error;
  if (!rig_.Open(&setup, &error) || !socket_.Open(options_.listen, &error)) {
    spdlog::error("{}", error);
    return 1;
  }
  slave_.emplace(setup);
  if (!options_.port_file.empty()) {
    std::ofstream(options_.port_file) << socket_.LocalPort() << "\n";
  }
  spdlog::info("listening on {} (port {}), rig '{}', {} channel(s), {}{}", options_.listen,
               socket_.LocalPort(), options_.rig_id, options_.channels,
               options_.inertial ? "inertial" : "ideal", options_.lockstep ? ", lockstep" : "");
  std::int64_t last_tick = MonotonicNs();
  while (!stop.load(std::memory_order_relaxed)) {
    if (frozen_) {
      ::usleep(10000);  // hung: reads nothing, sends nothing
      continue;
    }
    std::int64_t now = MonotonicNs();
    // Sleep until the next due datagram, at most 1 ms (the tick).
    std::int64_t next = now + 1'000'000;
    if (!cmd_line_.empty()) next = std::min(next, cmd_line_.front().due_ns);
    if (!meas_line_.empty()) next = std::min(next, meas_line_.front().due_ns);
    if (next > now) socket_.WaitNs(next - now);

    std::array<std::uint8_t, kMaxDatagram + 1> buffer;
    sockaddr_in from{};
    ssize_t n;
    while (!frozen_ && (n = socket_.Receive(buffer, &from)) >= 0) {
      const std::span<const std::uint8_t> bytes(
          buffer.data(), std::min(static_cast<std::size_t>(n), buffer.size()));
      // The simulator is the sender of a HELLO, and only its datagrams count;
      // while outputs are zero a HELLO from elsewhere (a restarted server)
      // takes the rig over.
      if (!has_peer_ || !SameEndpoint(from, peer_)) {
        Header h;
        if (DecodeHeader(bytes, &h) != Drop::kNone || h.type != PduType::kHello) continue;
        if (has_peer_ && slave_->OutputsLive()) continue;
        peer_ = from;
        has_peer_ = true;
        spdlog::info("simulator at {}", EndpointText(peer_));
      }
      now = MonotonicNs();
      out_.Clear();
      const SlaveEvent e = slave_->OnDatagram(bytes, now, out_);
      OnEvent(e, now);
      Flush();
      LogState();
      // Lockstep: a CMD is one cycle, and the cycle's tick (health, trips,
      // the fault schedule) runs before the next CMD, however fast the
      // master answers.
      if (options_.lockstep && e == SlaveEvent::kCmd) break;
    }
    now = MonotonicNs();
    // Delayed CMDs reach the actuator when they are due.
    while (!cmd_line_.empty() && cmd_line_.front().due_ns <= now) {
      const PendingCmd p = cmd_line_.front();
      cmd_line_.pop_front();
      AdvancePhysics(p.due_ns);
      ApplyCmd(p.cmd, p.cycle, p.due_ns);
    }
    if (!options_.lockstep) AdvancePhysics(now);
    SendDue(now);
    out_.Clear();
    // STOP(RAMP)'s ramp runs on wall time; CMDs continue meanwhile and each
    // applies its demand with the ramp's factor (the PID steps per CMD).
    if (!options_.lockstep) slave_->AdvanceRamp((now - last_tick) * 1e-9, now, out_);
    last_tick = now;
    OnEvent(slave_->Tick(now, rig_.Health(), out_), now);
    Flush();
    LogState();
    CheckFault(now);
  }
  rig_.EnterSafeState();
  return 0;
}

void Emulator::OnEvent(SlaveEvent e, std::int64_t now) {
  switch (e) {
    case SlaveEvent::kHello:
      rig_.EnterSafeState();
      cmd_line_.clear();
      meas_line_.clear();
      held_.reset();
      injected_ = {};
      slave_->SetInjected(0, 0, 0);
      fault_done_ = nacking_ = false;
      spdlog::info("HELLO: session {:#x}", slave_->session_id());
      break;
    case SlaveEvent::kConfigured: {
      if (!rig_.Configure(slave_->config())) {
        slave_->Fault(ErrorCode::kConfigUnsupported, "the emulator cannot run this CONFIG", now,
                      out_);
        break;
      }
      const double period = slave_->period_s();
      cmd_cycles_ = static_cast<int>(std::lround(options_.delay_cmd / period));
      meas_cycles_ = static_cast<int>(std::lround(options_.delay_meas / period));
      spdlog::info("CONFIG: {} channel(s), period {} us{}", slave_->config().n_ch,
                   slave_->config().period_us,
                   options_.lockstep ? fmt::format(", delays {} + {} cycles", cmd_cycles_,
                                                   meas_cycles_)
                                     : "");
      break;
    }
    case SlaveEvent::kStarted:
      spdlog::info("START accepted: first cycle {}", slave_->start_cycle());
      started_ns_ = now;
      cycles_run_ = 0;
      phys_ns_ = now;
      applied_any_ = false;
      lock_cmd_.assign(cmd_cycles_, Cmd{});  // zero demands until the first arrives
      lock_meas_.clear();
      for (int i = 0; i < meas_cycles_; ++i) {
        Meas rest;
        rig_.ReadInputs(slave_->config(), &rest);
        lock_meas_.push_back(rest);
      }
      break;
    case SlaveEvent::kCmd:
      OnCmd(now);
      break;
    case SlaveEvent::kStop:
      spdlog::info("STOP accepted: {}", StateName(slave_->state()));
      if (slave_->state() == State::kStopped) rig_.EnterSafeState();
      break;
    case SlaveEvent::kBye:
      spdlog::info("BYE");
      rig_.EnterSafeState();
      break;
    case SlaveEvent::kSafe:
      spdlog::warn("SAFE: fault {:#06x}", slave_->fault_code());
      rig_.EnterSafeState();
      cmd_line_.clear();
      break;
    default:
      break;
  }
}

void Emulator::OnCmd(std::int64_t now) {
  if (nacking_) {
    slave_->NackNewest(ErrorCode::kInvalidPayload, now, out_);
    return;
  }
  ++cycles_run_;
  if (!options_.lockstep) {
    // FIFO: jitter delays a CMD but never lets it overtake the previous one.
    const std::int64_t due = std::max(now + Delay(options_.delay_cmd), last_cmd_due_);
    last_cmd_due_ = due;
    cmd_line_.push_back({due, slave_->cmd(), slave_->cmd_cycle()});
    return;
  }
  // Lockstep: each CMD advances exactly one period; delays in whole cycles.
  const Config& config = slave_->config();
  const int steps = static_cast<int>(std::lround(slave_->period_s() * options_.inner_rate));
  lock_cmd_.push_back(slave_->cmd());
  const Cmd applied = lock_cmd_.front();
  lock_cmd_.pop_front();
  if (slave_->state() == State::kStopping) {
    Outbox ramp_out;
    slave_->AdvanceRamp(slave_->period_s(), now, ramp_out);
    for (int i = 0; i < ramp_out.count; ++i) socket_.SendTo(ramp_out[i], peer_);
  }
  rig_.WriteOutputs(config, applied, slave_->OutputScale());
  rig_.Step(steps);
  Meas meas;
  rig_.ReadInputs(config, &meas);
  // The meas line holds d_meas snapshots (the rest state at START).
  lock_meas_.push_back(meas);
  const Meas out = lock_meas_.front();
  lock_meas_.pop_front();
  // MEAS.cycle: the newest CMD applied when it was sampled, k - d_cmd -
  // d_meas; before the lines fill that precedes the first cycle, and u64
  // arithmetic keeps the age k - cycle right.
  const std::uint64_t cycle = slave_->cmd_cycle() - static_cast<std::uint64_t>(cmd_cycles_) -
                              static_cast<std::uint64_t>(meas_cycles_);
  Buffer bytes;
  const std::size_t size = slave_->EncodeMeas(out, cycle, now, bytes);
  QueueMeas(bytes, size, now);
  SendDue(now);
}

void Emulator::ApplyCmd(const Cmd& cmd, std::uint64_t cycle, std::int64_t due) {
  rig_.WriteOutputs(slave_->config(), cmd, slave_->OutputScale());
  Meas meas;
  rig_.ReadInputs(slave_->config(), &meas);
  meas.cmds_missed = applied_any_ && cycle > last_applied_cycle_ + 1
                         ? static_cast<std::uint32_t>(cycle - last_applied_cycle_ - 1) : 0;
  last_applied_cycle_ = cycle;
  applied_any_ = true;
  Buffer bytes;
  const std::size_t size = slave_->EncodeMeas(meas, cycle, due, bytes);
  QueueMeas(bytes, size, due + Delay(options_.delay_meas));
}

void Emulator::AdvancePhysics(std::int64_t to_ns) {
  if (!slave_->OutputsLive() && slave_->state() != State::kStopped &&
      slave_->state() != State::kSafe) {
    phys_ns_ = to_ns;
    return;
  }
  const std::int64_t step_ns = static_cast<std::int64_t>(std::llround(rig_.inner_step() * 1e9));
  if (to_ns <= phys_ns_) return;
  const std::int64_t steps = (to_ns - phys_ns_) / step_ns;
  if (steps <= 0) return;
  rig_.Step(static_cast<int>(std::min<std::int64_t>(steps, 1'000'000)));
  phys_ns_ += steps * step_ns;
}

// The MEAS path's impairments: loss, duplicates, reordering (one MEAS held
// back until the next has gone), each counted for STATS.
void Emulator::QueueMeas(const Buffer& bytes, std::size_t size, std::int64_t due) {
  if (size == 0) return;
  if (options_.loss > 0 && uniform_(inject_rng_) < options_.loss) {
    ++injected_.drops;
  } else {
    due = options_.lockstep ? due : std::max(due, last_meas_due_);
    last_meas_due_ = due;
    PendingMeas p{due, bytes, size};
    const bool hold = !held_ && options_.reorder > 0 && uniform_(inject_rng_) < options_.reorder;
    if (hold) {
      ++injected_.reorders;
      held_ = p;
    } else {
      // The pair goes out as p then the held one, with the held one's seq
      // the lower: the simulator sees it arrive late.
      if (held_) p.role = Role::kBeforeHeld;
      meas_line_.push_back(p);
      // A copy right behind the original (never of a held one, which would
      // make the late original a duplicate instead of a reordered datagram).
      if (options_.dup > 0 && uniform_(inject_rng_) < options_.dup) {
        ++injected_.dups;
        PendingMeas copy = p;
        copy.role = Role::kDuplicate;
        meas_line_.push_back(copy);
      }
      if (held_) {
        held_->due_ns = due;
        held_->role = Role::kHeld;
        meas_line_.push_back(*held_);
        held_.reset();
      }
    }
  }
  slave_->SetInjected(injected_.drops, injected_.dups, injected_.reorders);
}

// At STOP or SAFE every MEAS still on its delay line goes out at once, a
// held one in order (it was not reordered after all), and a STATS follows
// them, so the simulator's last STATS counts every MEAS it will get.
void Emulator::FlushMeasLine(std::int64_t now) {
  if (held_) {
    held_->role = Role::kOriginal;
    meas_line_.push_back(*held_);
    held_.reset();
    --injected_.reorders;
    slave_->SetInjected(injected_.drops, injected_.dups, injected_.reorders);
  }
  SendDue(std::numeric_limits<std::int64_t>::max());
  slave_->SendStats(now, out_);
}

void Emulator::SendDue(std::int64_t now) {
  while (!meas_line_.empty() && meas_line_.front().due_ns <= now) {
    PendingMeas& p = meas_line_.front();
    std::uint32_t seq = 0;
    switch (p.role) {
      case Role::kOriginal: seq = last_original_seq_ = slave_->TakeSeq(); break;
      case Role::kBeforeHeld:
        held_seq_ = slave_->TakeSeq();
        seq = last_original_seq_ = slave_->TakeSeq();
        break;
      case Role::kDuplicate: seq = last_original_seq_; break;
      case Role::kHeld: seq = held_seq_; break;
    }
    slave_->Restamp(p.bytes, p.size, seq, MonotonicNs());
    if (has_peer_) socket_.SendTo(std::span<const std::uint8_t>(p.bytes.data(), p.size), peer_);
    meas_line_.pop_front();
  }
}

void Emulator::CheckFault(std::int64_t now) {
  if (fault_done_ || options_.fault == FaultKind::kNone || !slave_->OutputsLive()) return;
  const double since_start = options_.lockstep
                                 ? static_cast<double>(cycles_run_) * slave_->period_s()
                                 : (now - started_ns_) * 1e-9;
  if (since_start < options_.fault_at) return;
  fault_done_ = true;
  spdlog::warn("injecting fault '{}' at {:.3f} s after START", FaultName(options_.fault),
               since_start);
  switch (options_.fault) {
    case FaultKind::kFreeze:
      frozen_ = true;
      break;
    case FaultKind::kCrash:
      spdlog::default_logger()->flush();
      ::kill(::getpid(), SIGKILL);
      break;
    case FaultKind::kStrokeTrip:
      rig_.TripAll();
      break;
    case FaultKind::kNack:
      nacking_ = true;
      break;
    case FaultKind::kNone:
      break;
  }
}

}  // namespace railstab::emulator
