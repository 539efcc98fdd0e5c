#include "hil/session/hil_session.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <thread>

#include <pthread.h>

#include <fmt/format.h>

#include "analysis/delay_identification.h"
#include "control/control_path.h"
#include "core/errors.h"
#include "hil/session/session_plant.h"
#include "indices/spectrum.h"
#include "indices/sperling.h"
#include "indices/statistics.h"

namespace railstab::hil {

const char* StopKindName(StopKind kind) {
  switch (kind) {
    case StopKind::kEnd: return "END";
    case StopKind::kCancel: return "CANCEL";
    case StopKind::kEmergency: return "EMERGENCY";
    case StopKind::kFault: return "FAULT";
  }
  return "?";
}

namespace {

constexpr std::int64_t kNs = 1'000'000'000;

enum class Phase : int { kStarting, kPrepared, kRunning, kRampOut, kSafe, kClosing, kDone, kRefused };

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kStarting: return "STARTING";
    case Phase::kPrepared: return "PREPARED";
    case Phase::kRunning: return "RUNNING";
    case Phase::kRampOut: return "RAMP_OUT";
    case Phase::kSafe: return "SAFE";
    case Phase::kClosing: return "STOPPING";
    case Phase::kDone: return "STOPPED";
    case Phase::kRefused: return "REFUSED";
  }
  return "?";
}

// The lever arm of the allocation for the plant.
double LeverArm(const SessionConfig& c) {
  return c.plant == SessionPlant::kLinearBogie ? c.linear.bogie.actuator_lever_arm
                                               : c.vehicle.model.parameters.actuator_lever_arm;
}

std::uint16_t RequiredCaps(const SessionConfig& c) {
  std::uint16_t caps = 0;
  for (const SessionChannel& ch : c.channels) {
    if (ch.mode != ChannelMode::kHardware) continue;
    if (ch.inner_loop == InnerLoopCode::kDirect) caps |= kCapDirect;
    if (ch.inner_loop == InnerLoopCode::kIntegral) caps |= kCapIntegral;
    if (ch.inner_loop == InnerLoopCode::kPhaseLag) caps |= kCapPhaseLag;
  }
  return caps;
}

double DryRun(const SessionConfig& c, SessionPlantModel& plant);

// The positions in CONFIG order: the HARDWARE ones; with the PID in the
// adapter all four, so that its MEAS returns F_c for each (the others with
// adapter channel 0xFF). Returns the count.
int ConfigOrder(const SessionConfig& c, std::array<int, kMaxChannels>& position_of) {
  int n = 0;
  for (int p = 0; p < kPositions; ++p)
    if (c.pid_in_adapter() || c.channels[p].mode == ChannelMode::kHardware) position_of[n++] = p;
  return n;
}

// The real-time part: everything here after Start() is allocation-free.
class RtLoop {
 public:
  RtLoop(const SessionConfig& c, SessionIo& io, SessionPlantModel& plant, RecordRing& ring)
      : c_(c), io_(io), plant_(plant), ring_(ring), pacer_(c.realtime.spin_us) {
    P_ = c.period();
    P_ns_ = static_cast<std::int64_t>(std::llround(P_ * 1e9));
    cycles_ = c.Cycles();
    ramp_cycles_ = c.RampOutCycles();
    ramp_in_cycles_ = c.ramp_in / P_;
    const double lever = LeverArm(c);
    adapter_pid_ = c.pid_in_adapter();
    if (c.controller && !adapter_pid_) {
      for (int j = 0; j < plant.bogies(); ++j) {
        paths_[j].emplace(*c.controller, P_, lever);
        path_state_[j].emplace(paths_[j]->Start());
      }
    }
    int max_delay = 0;
    for (int p = 0; p < kPositions; ++p) {
      delay_cycles_[p] = c.DelayCycles(p);
      max_delay = std::max(max_delay, delay_cycles_[p]);
    }
    history_len_ = static_cast<std::size_t>(max_delay) + 2;
    fc_history_.assign(history_len_, {});
    const int n = ConfigOrder(c, position_of_cfg_);
    for (int i = 0; i < n; ++i) cfg_index_[position_of_cfg_[i]] = i;
    for (int p = 0; p < kPositions; ++p) {
      const SessionChannel& ch = c.channels[p];
      hardware_[p] = ch.mode == ChannelMode::kHardware;
      if (ch.mode == ChannelMode::kEmulated) {
        EmulatedActuatorSetup s = ch.emulated;
        s.force_limit_N = 0;  // the simulator has clamped already
        s.rate_limit_N_s = 0;
        emulated_[p].emplace(s);
        inner_steps_[p] = std::max(1, static_cast<int>(std::lround(P_ * s.inner_rate_hz)));
      }
    }
    n_cfg_ = n;
    force_trip_ = c.limits.force_trip > 0 ? c.limits.force_trip : 1.2 * c.limits.force_max;
    ratio_window_ = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(1.0 / P_)));
    overrun_window_.assign(ratio_window_, 0);
    timeout_ = c.MeasTimeoutCycles();
  }

  // On the RT thread.
  void Run() {
    {
      RealtimeScope scope(c_.realtime, &report_);
      if (c_.realtime.require_fifo && !report_.fifo) {
        Refuse("realtime.require_fifo: the real-time thread did not get SCHED_FIFO (%s)", report_.rt_policy.c_str());
        return;
      }
      // The dry run, on this thread as the loop will run: pinned, at its
      // priority, before START.
      if (dry_plant_) {
        dry_run_p999_us_ = DryRun(c_, *dry_plant_);
        if (dry_run_p999_us_ > 0.5 * P_ * 1e6) {
          Refuse("model step p99.9 %.0f us exceeds 50%% of exchange period %g ms", dry_run_p999_us_, P_ * 1e3);
          return;
        }
      }
      phase_.store(static_cast<int>(Phase::kPrepared));
      while (!go_.load()) {
        if (abort_.load()) return;
        timespec ts{0, 1'000'000};
        clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, nullptr);
      }
      if (io_.link) {
        std::string error;
        if (!io_.link->Start(0, &error)) {
          Refuse("START refused: %s", error.c_str());
          return;
        }
      }
      Loop();
      phase_.store(static_cast<int>(Phase::kClosing));
      Close();
    }
    phase_.store(static_cast<int>(Phase::kDone));
  }

  std::atomic<int> phase_{static_cast<int>(Phase::kStarting)};
  std::atomic<bool> go_{false}, abort_{false};  // after the handshake: START, or give up
  std::atomic<std::uint64_t> cycle_{0};
  char reason_[320] = "";
  StopKind stop_ = StopKind::kEnd;
  SessionCounters counters_;
  RealtimeReport report_;
  std::uint64_t full_cycles_ = 0, ran_ = 0;
  std::string close_error_;
  SessionPlantModel* dry_plant_ = nullptr;  // timed before START (REAL_TIME)
  double dry_run_p999_us_ = 0;

 private:
  __attribute__((format(printf, 2, 3))) void Refuse(const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vsnprintf(reason_, sizeof reason_, format, args);
    va_end(args);
    phase_.store(static_cast<int>(Phase::kRefused));
  }

  // A fault (or an E-stop) found in cycle k: the zero CMD and the first STOP
  // go out at once, whatever the send phase.
  __attribute__((format(printf, 4, 5))) void Fault(std::uint64_t k, StopKind kind, const char* format, ...) {
    if (safe_) return;
    va_list args;
    va_start(args, format);
    std::vsnprintf(reason_, sizeof reason_, format, args);
    va_end(args);
    stop_ = kind;
    safe_ = true;
    safe_k_ = k;
    safe_since_ns_ = MonotonicNowNs();
    if (!ramping_) full_cycles_ = k + 1;
    phase_.store(static_cast<int>(Phase::kSafe));
    if (io_.link) {
      io_.link->SafeState(k);
      ++stops_sent_;
    }
    safe_sent_ns_ = MonotonicNowNs();
  }

  void StartRampOut(std::uint64_t k, StopKind kind) {
    if (ramping_ || safe_) return;
    ramping_ = true;
    stop_ = kind;
    ramp_from_ = k;
    full_cycles_ = k;
    phase_.store(static_cast<int>(Phase::kRampOut));
    // The adapter's PID output is the adapter's to ramp: STOP(RAMP) now,
    // over CONFIG's ramp_out_s, while the CMDs (and the plant) go on.
    if (adapter_pid_ && io_.link && ramp_cycles_ > 0)
      io_.link->RequestStop(StopMode::kRamp, kind == StopKind::kCancel ? StopReason::kCancel : StopReason::kEnd);
  }

  // With the PID in the adapter, after STOP(RAMP): the adapter has ramped
  // its outputs to zero and stopped, so no more MEAS will come.
  bool AdapterStopped() const {
    return adapter_pid_ && ramping_ && io_.link && io_.link->master().phase() == MasterPhase::kStopped;
  }

  double DemandFactor(std::uint64_t k) const {
    if (safe_) return 0;
    double f = ramp_in_cycles_ > 0 ? RaisedCosine(static_cast<double>(k) / ramp_in_cycles_) : 1.0;
    if (ramping_) {
      // Zero in the last ramp-out cycle.
      f *= ramp_cycles_ > 0
               ? 1 - RaisedCosine(static_cast<double>(k + 1 - ramp_from_) / static_cast<double>(ramp_cycles_))
               : 0.0;
    }
    return f;
  }

  // F_c for cycle k from the plant's outputs at t_k: the PID of each bogie,
  // the ramp factor, then the clamps.
  void Compute(std::uint64_t k, const PlantMeasure& m) {
    if (adapter_pid_) {
      // The CMD carries the frame; the adapter's PID computes F_c from it
      // (the demands are NaN), and ramps only on STOP(RAMP).
      pending_.cycle = k;
      pending_.cmd.n_ch = static_cast<std::uint8_t>(n_cfg_);
      pending_.cmd.flags = safe_ ? 0 : kCmdForcesEnabled;
      if (ramping_) pending_.cmd.flags |= kCmdRamping;
      for (int i = 0; i < 4; ++i) pending_.cmd.frame[i] = m.frame[i];
      for (int i = 0; i < n_cfg_; ++i) pending_.cmd.demand[i] = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    std::array<double, 4>& fc = fc_history_[k % history_len_];
    fc = {};
    for (int j = 0; j < 2; ++j) {
      if (!paths_[j]) continue;
      paths_[j]->Step(*path_state_[j], static_cast<std::size_t>(k), Eigen::Vector2d(m.frame[2 * j], m.frame[2 * j + 1]),
                      loop_commands_);
      fc[2 * j] = loop_commands_.computed(0);
      fc[2 * j + 1] = loop_commands_.computed(1);
    }
    if (io_.inject) fc[io_.inject_position] = k < io_.inject->size() ? (*io_.inject)[k] : 0.0;
    const double factor = DemandFactor(k);
    const double max_step = c_.limits.rate_max * P_;
    for (int p = 0; p < kPositions; ++p) {
      double f = fc[p] * factor;
      if (std::abs(f) > c_.limits.force_max) {
        f = std::copysign(c_.limits.force_max, f);
        ++counters_.force_clamps;
      }
      const double change = f - last_fc_[p];
      if (std::abs(change) > max_step) {
        f = last_fc_[p] + std::copysign(max_step, change);
        ++counters_.rate_clamps;
      }
      if (!std::isfinite(f)) f = 0;
      fc[p] = f;
      last_fc_[p] = f;
    }
    pending_.cycle = k;
    pending_.cmd.n_ch = static_cast<std::uint8_t>(n_cfg_);
    pending_.cmd.flags = factor > 0 ? kCmdForcesEnabled : 0;
    if (factor < 1) pending_.cmd.flags |= kCmdRamping;
    for (int i = 0; i < 4; ++i) pending_.cmd.frame[i] = m.frame[i];
    for (int i = 0; i < n_cfg_; ++i) pending_.cmd.demand[i] = fc[position_of_cfg_[i]];
  }

  void SendPending(CycleRecord& r) {
    if (!io_.link || safe_) return;
    io_.link->Send(pending_);
    r.send_ns = MonotonicNowNs();
  }

  // The newest MEAS, the watchdog and the adapter's own flags.
  void Receive(std::uint64_t k, CycleRecord& r) {
    if (!io_.link) return;
    MeasFrame frame;
    bool fresh;
    const bool stopped = AdapterStopped();
    if (c_.pace == Pace::kLockstep && !safe_ && !stopped) {
      fresh = io_.link->WaitNewest(&frame, static_cast<std::int64_t>(c_.lockstep_timeout * 1e9));
      r.rx_flags |= kRxLockstep;
    } else {
      fresh = io_.link->PollNewest(&frame);
    }
    const LinkCounters lc = io_.link->Counters();
    r.rtt_ns = lc.rtt_ns;
    if (lc.rx_malformed > malformed_mark_ + 10) {
      Fault(k, StopKind::kFault, "malformed_flood: %llu malformed datagrams within 1 s",
            static_cast<unsigned long long>(lc.rx_malformed - malformed_mark_));
    }
    if (k % ratio_window_ == 0) malformed_mark_ = lc.rx_malformed;
    if (io_.link->master().phase() == MasterPhase::kFailed && !safe_) {
      Fault(k, StopKind::kFault, "adapter_error: %s (cycle %llu)", io_.link->master().failure(),
            static_cast<unsigned long long>(k));
    }
    if (fresh) {
      r.rx_flags |= kRxFresh;
      missed_ = 0;
      last_meas_k_ = k;
      have_meas_ = true;
      meas_cycle_ = frame.cycle;
      const Meas& m = frame.meas;
      if ((m.adapter_flags & kAdapterHwEstop) && !safe_)
        Fault(k, StopKind::kFault, "hw_estop: the adapter reports its hardware E-stop (cycle %llu)",
              static_cast<unsigned long long>(k));
      for (int i = 0; i < n_cfg_ && i < m.n_ch; ++i) {
        const int p = position_of_cfg_[i];
        const MeasChannel& ch = m.channels[i];
        if (adapter_pid_) TakeAdapterForce(k, p, ch.f_c);
        if (!hardware_[p]) continue;
        prev_ft_[p] = held_ft_[p];
        held_ft_[p] = ch.f_t;
        extrapolated_[p] = false;
        z_[p] = ch.z;
        status_[p] = ch.status;
        if (ch.status & kChStrokeTrip) {
          Fault(k, StopKind::kFault, "stroke_trip: %s reports STROKE_TRIP (z = %.4f m) in cycle %llu", PositionName(p),
                ch.z, static_cast<unsigned long long>(k));
        }
        stroke_over_[p] = std::abs(ch.z) > c_.limits.stroke_trip ? stroke_over_[p] + 1 : 0;
        force_over_[p] = std::abs(ch.f_t) > force_trip_ ? force_over_[p] + 1 : 0;
        if (stroke_over_[p] >= 2)
          Fault(k, StopKind::kFault, "stroke_limit: |z| of %s above %.4f m for 2 cycles (%.4f m)", PositionName(p),
                c_.limits.stroke_trip, ch.z);
        if (force_over_[p] >= 2)
          Fault(k, StopKind::kFault, "force_limit: |F_t| of %s above %.0f N for 2 cycles (%.0f N)", PositionName(p),
                force_trip_, ch.f_t);
        if (!std::isfinite(ch.f_t))
          Fault(k, StopKind::kFault, "sensor: %s measured a non-finite force", PositionName(p));
      }
    } else {
      r.rx_flags |= kRxMissed;
      ++counters_.rx_missed;
      ++missed_;
      if (c_.on_missing == OnMissing::kExtrapolate1) {
        for (int p = 0; p < kPositions; ++p) {
          if (!hardware_[p] || extrapolated_[p]) continue;
          const double next = 2 * held_ft_[p] - prev_ft_[p];
          prev_ft_[p] = held_ft_[p];
          held_ft_[p] = next;
          extrapolated_[p] = true;
        }
      }
      const bool timed_out = c_.pace == Pace::kLockstep ? true : missed_ >= static_cast<std::uint64_t>(timeout_);
      if (timed_out && !safe_ && !stopped) {
        if (have_meas_) {
          Fault(k, StopKind::kFault, "adapter_timeout: no MEAS for %llu cycles (%.1f ms) after cycle %llu",
                static_cast<unsigned long long>(k - last_meas_k_), (k - last_meas_k_) * P_ * 1e3,
                static_cast<unsigned long long>(last_meas_k_));
        } else {
          Fault(k, StopKind::kFault, "adapter_timeout: no MEAS for %llu cycles (%.1f ms) since START",
                static_cast<unsigned long long>(k + 1), (k + 1) * P_ * 1e3);
        }
      }
    }
    r.meas_cycle = meas_cycle_;
    r.meas_age = have_meas_ ? static_cast<std::int64_t>(k - meas_cycle_) : -1;
    // The adapter's F_c as held in cycle k: what its positions apply, each
    // its delay later.
    if (adapter_pid_) fc_history_[k % history_len_] = safe_ ? std::array<double, 4>{} : adapter_fc_;
  }

  // The adapter PID's F_c for position p from a MEAS. HARDWARE positions
  // report what the adapter applied; the others are applied here, so the
  // session's limits clamp them as they would the simulator's own demands.
  void TakeAdapterForce(std::uint64_t k, int p, double f) {
    if (hardware_[p]) {
      adapter_fc_[p] = f;
      return;
    }
    if (!std::isfinite(f)) {
      Fault(k, StopKind::kFault, "adapter_pid: a non-finite F_c for %s in cycle %llu", PositionName(p),
            static_cast<unsigned long long>(k));
      return;
    }
    if (std::abs(f) > c_.limits.force_max) {
      f = std::copysign(c_.limits.force_max, f);
      ++counters_.force_clamps;
    }
    const double max_step = c_.limits.rate_max * P_;
    const double change = f - adapter_fc_[p];
    if (std::abs(change) > max_step) {
      f = adapter_fc_[p] + std::copysign(max_step, change);
      ++counters_.rate_clamps;
    }
    adapter_fc_[p] = f;
  }

  // The force at each position over cycle k.
  void ChannelForces(std::uint64_t k, CycleRecord& r) {
    for (int p = 0; p < kPositions; ++p) {
      const SessionChannel& ch = c_.channels[p];
      PositionRecord& pr = r.position[p];
      pr.f_c = fc_history_[k % history_len_][p];
      pr.f_t = std::nan("");
      pr.z = std::nan("");
      double f = 0;
      const int d = delay_cycles_[p];
      const double delayed = k >= static_cast<std::uint64_t>(d) ? fc_history_[(k - d) % history_len_][p] : 0.0;
      switch (ch.mode) {
        case ChannelMode::kOff: break;
        case ChannelMode::kHardware:
          f = held_ft_[p];
          pr.f_t = held_ft_[p];
          pr.z = z_[p];
          pr.status = status_[p];
          break;
        case ChannelMode::kIdealDelayed: f = delayed; break;
        case ChannelMode::kEmulated: {
          EmulatedActuator& a = *emulated_[p];
          a.Step(safe_ ? 0.0 : delayed, inner_steps_[p]);
          const ActuatorSample s = a.Sample(true);
          f = s.f_t;
          pr.f_t = s.f_t;
          pr.z = s.z;
          pr.status = s.status;
          if (s.status & kChStrokeTrip)
            Fault(k, StopKind::kFault, "stroke_trip: the emulated actuator at %s hit its end stop", PositionName(p));
          break;
        }
      }
      if (safe_ && ch.mode != ChannelMode::kEmulated) f = 0;
      applied_[p] = f;
      pr.f_applied = f;
    }
  }

  void Loop() {
    // The thread's name while it runs cycles (top, ps; the allocation test).
    pthread_setname_np(pthread_self(), kRtThreadName);
    struct Rename {
      ~Rename() { pthread_setname_np(pthread_self(), "railstab-rt-end"); }
    } rename;
    phase_.store(static_cast<int>(Phase::kRunning));
    PlantMeasure m = plant_.Measure();
    Compute(0, m);
    const bool paced = c_.pace == Pace::kRealTime;
    const std::int64_t t0 = MonotonicNowNs() + (paced ? P_ns_ : 0);
    std::uint64_t consecutive = 0;
    std::size_t window_count = 0;
    bool plant_ok = true;
    for (std::uint64_t k = 0;; ++k) {
      cycle_.store(k, std::memory_order_relaxed);
      CycleRecord r;
      r.k = k;
      r.t = static_cast<double>(k) * P_;
      r.target_ns = t0 + static_cast<std::int64_t>(k) * P_ns_;
      r.wake_ns = paced ? pacer_.WaitUntil(r.target_ns) : MonotonicNowNs();
      if (!paced) r.target_ns = r.wake_ns;
      const std::int64_t lateness = r.wake_ns - r.target_ns;

      if (io_.estop && io_.estop->load(std::memory_order_relaxed))
        Fault(k, StopKind::kEmergency, "emergency stop in cycle %llu", static_cast<unsigned long long>(k));
      if (paced && c_.overruns.policy == OverrunPolicy::kFault &&
          static_cast<double>(lateness) > c_.overruns.max_lag_periods * static_cast<double>(P_ns_))
        Fault(k, StopKind::kFault, "lag: woke %.3f ms late in cycle %llu (limit %g periods)", lateness * 1e-6,
              static_cast<unsigned long long>(k), c_.overruns.max_lag_periods);
      if (!ramping_ && !safe_ && io_.cancel && io_.cancel->load(std::memory_order_relaxed))
        StartRampOut(k, StopKind::kCancel);
      if (!ramping_ && !safe_ && k >= cycles_) StartRampOut(k, StopKind::kEnd);
      if (ramping_ && (k - ramp_from_ >= ramp_cycles_ || AdapterStopped())) break;

      // The send phase: at the top, the CMD of this cycle (computed at the
      // end of the last one from the plant at t_k).
      if (c_.send_phase == SendPhase::kTopOfCycle || c_.pace == Pace::kLockstep) SendPending(r);
      Receive(k, r);
      if (safe_ && io_.link && k > safe_k_) {
        if (stops_sent_ < 3) {
          io_.link->SafeState(k);
          ++stops_sent_;
        } else {
          io_.link->SendZero(k);
        }
      }
      ChannelForces(k, r);
      r.y_b1 = m.frame[0];
      r.psi_b1 = m.frame[1];
      r.y_b2 = m.frame[2];
      r.psi_b2 = m.frame[3];
      r.carbody_acc = m.carbody_acc;
      r.carbody_acc_rear = m.carbody_acc_rear;
      r.excitation = ramp_in_cycles_ > 0 ? c_.amplitude_scale * RaisedCosine(static_cast<double>(k) / ramp_in_cycles_)
                                         : c_.amplitude_scale;
      // The plant over [t_k, t_{k+1}), the E-stop checked every model step.
      if (plant_ok) {
        for (int s = 0; s < c_.exchange_steps; ++s) {
          const char* fault = nullptr;
          if (!plant_.Step(applied_, &fault)) {
            plant_ok = false;
            Fault(k, StopKind::kFault, "%s at t = %.4f s (cycle %llu)", fault, r.t + s * c_.model_step,
                  static_cast<unsigned long long>(k));
            break;
          }
          if (io_.estop && io_.estop->load(std::memory_order_relaxed))
            Fault(k, StopKind::kEmergency, "emergency stop in cycle %llu", static_cast<unsigned long long>(k));
        }
        if (plant_ok) m = plant_.Measure();
      }
      if (static_cast<std::int64_t>(k) == io_.stall_at_cycle) {
        const std::int64_t until = MonotonicNowNs() + static_cast<std::int64_t>(io_.stall_s * 1e9);
        while (MonotonicNowNs() < until) {
        }
      }
      Compute(k + 1, m);
      if (c_.send_phase == SendPhase::kAfterStep && c_.pace != Pace::kLockstep) {
        // Sent now, labelled with the cycle it belongs to.
        SendPending(r);
      }
      r.state = static_cast<std::uint8_t>(safe_ ? CycleState::kSafe : ramping_ ? CycleState::kRampOut
                                                                                 : CycleState::kRunning);
      r.done_ns = MonotonicNowNs();
      if (paced) {
        const bool over = r.done_ns > r.target_ns + P_ns_;
        r.overrun = over ? 1 : 0;
        consecutive = over ? consecutive + 1 : 0;
        r.consecutive_overruns = static_cast<std::uint32_t>(consecutive);
        if (over) {
          ++counters_.overruns;
          if (k < static_cast<std::uint64_t>(c_.overruns.startup_grace_cycles)) ++counters_.grace_overruns;
        }
        counters_.max_consecutive_overruns = std::max<std::uint64_t>(counters_.max_consecutive_overruns, consecutive);
        std::uint8_t& slot = overrun_window_[k % ratio_window_];
        window_count += static_cast<std::size_t>(r.overrun) - slot;
        slot = r.overrun;
        const bool rules = c_.overruns.policy == OverrunPolicy::kFault &&
                           k >= static_cast<std::uint64_t>(c_.overruns.startup_grace_cycles);
        if (rules && consecutive >= static_cast<std::uint64_t>(c_.overruns.max_consecutive))
          Fault(k, StopKind::kFault, "overrun: %llu consecutive overruns (limit %d) ending in cycle %llu",
                static_cast<unsigned long long>(consecutive), c_.overruns.max_consecutive,
                static_cast<unsigned long long>(k));
        if (rules && static_cast<double>(window_count) > c_.overruns.max_ratio * static_cast<double>(ratio_window_))
          Fault(k, StopKind::kFault, "overrun: %zu overruns in the last 1 s (limit ratio %g)", window_count,
                c_.overruns.max_ratio);
      }
      // The fault cycle records when its zero CMD left.
      if (safe_ && k == safe_k_) r.send_ns = safe_sent_ns_;
      ring_.Push(r);
      ++ran_;
      if (safe_) {
        const bool confirmed = !io_.link || io_.link->master().phase() == MasterPhase::kStopped;
        if (stops_sent_ >= 3 && (confirmed || MonotonicNowNs() - safe_since_ns_ >= kNs)) break;
        if (!io_.link && stops_sent_ < 3) ++stops_sent_;
      }
    }
    if (!safe_ && !ramping_) full_cycles_ = ran_;
  }

  void Close() {
    if (!io_.link) return;
    std::string error;
    const StopReason reason = stop_ == StopKind::kEnd         ? StopReason::kEnd
                              : stop_ == StopKind::kCancel    ? StopReason::kCancel
                              : stop_ == StopKind::kEmergency ? StopReason::kEstop
                                                              : StopReason::kFault;
    // The demands are zero after the ramp-out; LOCKSTEP has no wall clock
    // for the adapter's own ramp, so it stops at once.
    const StopMode mode = safe_ || c_.pace == Pace::kLockstep ? StopMode::kImmediate : StopMode::kRamp;
    if (!io_.link->Close(mode, reason, &error)) close_error_ = error;
    const LinkCounters lc = io_.link->Counters();
    counters_.cmd_tx = lc.cmd_tx;
    counters_.meas_rx = lc.meas_rx;
    counters_.rx_lost = lc.meas_lost;
    counters_.rx_duplicate = lc.rx_duplicate;
    counters_.rx_reordered = lc.rx_reordered;
    counters_.rx_late = lc.rx_late;
    counters_.rx_stale = lc.rx_stale;
    counters_.rx_foreign = lc.rx_foreign;
    counters_.rx_malformed = lc.rx_malformed;
  }

  const SessionConfig& c_;
  SessionIo& io_;
  SessionPlantModel& plant_;
  RecordRing& ring_;
  Pacer pacer_;
  double P_ = 1e-3;
  std::int64_t P_ns_ = 1'000'000;
  std::uint64_t cycles_ = 0, ramp_cycles_ = 0;
  double ramp_in_cycles_ = 0;
  std::array<std::optional<ControlPath>, 2> paths_;
  std::array<std::optional<ControlPath::State>, 2> path_state_;
  LoopCommands loop_commands_;
  std::size_t history_len_ = 2;
  std::vector<std::array<double, 4>> fc_history_;
  std::array<double, 4> last_fc_{}, applied_{}, held_ft_{}, prev_ft_{}, z_{};
  std::array<std::uint32_t, 4> status_{};
  std::array<bool, 4> extrapolated_{};
  std::array<int, 4> stroke_over_{}, force_over_{};
  std::array<int, 4> cfg_index_{-1, -1, -1, -1};
  std::array<bool, 4> hardware_{};
  bool adapter_pid_ = false;
  std::array<double, 4> adapter_fc_{};  // the adapter's newest F_c per position (PID in the adapter)
  std::array<int, kMaxChannels> position_of_cfg_{};
  std::array<std::optional<EmulatedActuator>, 4> emulated_;
  std::array<int, 4> inner_steps_{};
  std::array<int, 4> delay_cycles_{};
  int n_cfg_ = 0;
  double force_trip_ = 0;
  CmdFrame pending_;
  std::size_t ratio_window_ = 1000;
  std::vector<std::uint8_t> overrun_window_;
  int timeout_ = 20;
  std::uint64_t missed_ = 0, last_meas_k_ = 0, meas_cycle_ = 0, malformed_mark_ = 0;
  bool have_meas_ = false;
  bool safe_ = false, ramping_ = false;
  std::uint64_t ramp_from_ = 0;
  int stops_sent_ = 0;
  std::uint64_t safe_k_ = 0;
  std::int64_t safe_since_ns_ = 0, safe_sent_ns_ = 0;
};

MasterSetup MakeMasterSetup(const SessionConfig& c, const SessionIo& io) {
  MasterSetup s;
  std::random_device rd;
  s.session_id = io.session_id ? io.session_id : (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ 1;
  s.expected_rig_id = MakeRigId(io.rig_id);
  s.required_caps = RequiredCaps(c);
  s.max_meas_age = static_cast<std::uint64_t>(c.MaxMeasAge());
  Config& cfg = s.config;
  cfg.period_us = static_cast<std::uint32_t>(std::llround(c.period() * 1e6));
  cfg.adapter_watchdog_cycles = static_cast<std::uint16_t>(c.AdapterWatchdogCycles());
  cfg.controller_location = c.pid_in_adapter() ? ControllerLocation::kAdapter : ControllerLocation::kSimulator;
  // SIMULATOR: the simulator ramps its own demands out before STOP; the
  // adapter's ramp then only has zeros to ramp. ADAPTER: the adapter ramps
  // its PID's output over the session's ramp_out.
  cfg.ramp_out_s = c.pid_in_adapter() ? c.ramp_out : std::min(0.1, std::max(c.ramp_out, c.period()));
  if (c.pid_in_adapter()) {
    // SI gains (N/m, N/(m s), N s/m; N/rad, ...): the job's gains act on the
    // scaled measurement, so each is multiplied by its scale.
    s.required_caps |= kCapPidInAdapter;
    const ControllerConfig& k = *c.controller;
    const PidGains& yaw = k.yaw_gains();
    cfg.pid = {k.lateral.kp * k.measurement_scale_y,  k.lateral.ki * k.measurement_scale_y,
               k.lateral.kd * k.measurement_scale_y,  yaw.kp * k.measurement_scale_psi,
               yaw.ki * k.measurement_scale_psi,      yaw.kd * k.measurement_scale_psi,
               LeverArm(c)};
  }
  std::array<int, kMaxChannels> position_of{};
  const int n = ConfigOrder(c, position_of);
  for (int i = 0; i < n; ++i) {
    const int p = position_of[i];
    const SessionChannel& ch = c.channels[p];
    ChannelConfig& cc = cfg.channels[i];
    cc.adapter_channel = ch.mode == ChannelMode::kHardware ? static_cast<std::uint8_t>(ch.adapter_channel)
                                                           : kNoAdapterChannel;
    cc.inner_loop = ch.inner_loop;
    cc.position = static_cast<Position>(p);
    cc.force_limit_N = c.limits.force_max;
    cc.rate_limit_N_s = c.limits.rate_max;
    cc.stroke_trip_m = c.limits.stroke_trip;
    cc.gain = ch.gain;
    cc.omega1_rad_s = ch.omega1;
  }
  cfg.n_ch = static_cast<std::uint8_t>(n);
  return s;
}

// Timing and telemetry from the records, on the calling thread.
class Consumer {
 public:
  Consumer(const SessionConfig& c, const SessionEvents& events, SessionResult& result)
      : c_(c), events_(events), result_(result) {
    window_cycles_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (c.telemetry_rate * c.period()))));
    timing_cycles_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / c.period())));
    names_ = {"y_b1", "psi_b1", "y_b2", "psi_b2", "carbody_acc"};
    for (int p = 0; p < kPositions; ++p) {
      if (c.channels[p].mode == ChannelMode::kOff) continue;
      positions_.push_back(p);
      names_.push_back(fmt::format("{}.f_c", PositionName(p)));
      names_.push_back(fmt::format("{}.f_applied", PositionName(p)));
    }
  }
  void Take(const CycleRecord& r) {
    result_.records.push_back(r);
    result_.lateness.Add(r.wake_ns - r.target_ns);
    result_.exec.Add(r.done_ns - r.wake_ns);
    if (have_prev_) result_.period_error.Add(std::llabs(r.wake_ns - prev_wake_ - static_cast<std::int64_t>(std::llround(c_.period() * 1e9))));
    prev_wake_ = r.wake_ns;
    have_prev_ = true;
    if (r.rx_flags & kRxFresh) {
      if (r.rtt_ns > 0) result_.rtt.Add(r.rtt_ns);
      if (r.meas_age >= 0) result_.meas_age.Add(r.meas_age * 1000);  // stored as "us" = cycles
    }
    if (r.rx_flags & kRxMissed) ++missed_;
    if (r.overrun) ++overruns_;
    Window(r);
    if ((r.k + 1) % timing_cycles_ == 0 && events_.on_timing) {
      TimingSnapshot t;
      t.t = r.t;
      t.cycles = r.k + 1;
      t.lateness_p50_us = result_.lateness.QuantileUs(0.5);
      t.lateness_p99_us = result_.lateness.QuantileUs(0.99);
      t.lateness_max_us = result_.lateness.QuantileUs(1);
      t.exec_p99_us = result_.exec.QuantileUs(0.99);
      t.overruns = overruns_;
      t.rx_missed = missed_;
      t.rtt_p50_us = result_.rtt.QuantileUs(0.5);
      t.rtt_p99_us = result_.rtt.QuantileUs(0.99);
      events_.on_timing(t);
    }
  }

 private:
  void Window(const CycleRecord& r) {
    double values[5 + 2 * kPositions];
    std::size_t n = 0;
    for (double v : {r.y_b1, r.psi_b1, r.y_b2, r.psi_b2, r.carbody_acc}) values[n++] = v;
    for (int p : positions_) {
      values[n++] = r.position[p].f_c;
      values[n++] = r.position[p].f_applied;
    }
    if (window_.cycles == 0) {
      window_.t_start = r.t;
      window_.first_cycle = r.k;
      window_.names = names_;
      window_.signals.assign(n, {});
      for (std::size_t i = 0; i < n; ++i) window_.signals[i] = {values[i], values[i], values[i]};
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        TelemetrySignal& s = window_.signals[i];
        s.min = std::min(s.min, values[i]);
        s.max = std::max(s.max, values[i]);
        s.last = values[i];
      }
    }
    window_.t_end = r.t;
    if (++window_.cycles >= window_cycles_) {
      if (events_.on_telemetry) events_.on_telemetry(window_);
      window_.cycles = 0;
    }
  }

  const SessionConfig& c_;
  const SessionEvents& events_;
  SessionResult& result_;
  std::uint64_t window_cycles_ = 20, timing_cycles_ = 1000;
  std::vector<std::string> names_;
  std::vector<int> positions_;
  TelemetryWindow window_;
  std::int64_t prev_wake_ = 0;
  bool have_prev_ = false;
  std::uint64_t missed_ = 0, overruns_ = 0;
};

// p99.9 of one cycle's plant work over dry_run seconds of model time, us.
double DryRun(const SessionConfig& c, SessionPlantModel& plant) {
  const std::uint64_t cycles = static_cast<std::uint64_t>(std::llround(c.dry_run / c.period()));
  LogHistogram h;
  const std::array<double, 4> zero{};
  for (std::uint64_t k = 0; k < cycles; ++k) {
    const std::int64_t t0 = MonotonicNowNs();
    for (int s = 0; s < c.exchange_steps; ++s) {
      const char* fault = nullptr;
      if (!plant.Step(zero, &fault)) return 0;  // the session itself will report it
    }
    plant.Measure();
    h.Add(MonotonicNowNs() - t0);
  }
  return h.QuantileUs(0.999);
}

}  // namespace

SessionResult RunHilSession(const SessionConfig& config, SessionIo& io, const SessionEvents& events) {
  SessionResult result;
  auto plant = MakeSessionPlant(config);
  result.plant = plant->Describe();
  if (config.has_hardware() && !io.link) throw SessionRefused("a HARDWARE channel needs a rig link");
  if (config.pid_in_adapter() && !io.link) throw SessionRefused("controller.location ADAPTER needs a rig link");
  std::unique_ptr<SessionPlantModel> dry_plant;
  if (config.pace == Pace::kRealTime && config.dry_run > 0) dry_plant = MakeSessionPlant(config);
  const std::size_t capacity =
      std::max<std::size_t>(1024, static_cast<std::size_t>(std::ceil(10.0 / config.period())) + 1);
  RecordRing ring(capacity);
  const std::uint64_t expected = config.Cycles() + config.RampOutCycles() +
                                 static_cast<std::uint64_t>(std::ceil(1.0 / config.period())) + 4;
  result.records.reserve(static_cast<std::size_t>(expected));
  RtLoop loop(config, io, *plant, ring);
  loop.dry_plant_ = dry_plant.get();

  std::ofstream file;
  if (!io.cycles_path.empty()) {
    file.open(io.cycles_path, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error("cannot write " + io.cycles_path);
  }
  Consumer consumer(config, events, result);
  // The RT thread prepares itself and times the plant (the dry run); then
  // the handshake, here (it sends heartbeats while it waits for READY), and
  // only then START.
  std::thread rt([&] { loop.Run(); });
  auto stop_rt = [&] {
    loop.abort_.store(true);
    rt.join();
  };
  while (static_cast<Phase>(loop.phase_.load()) == Phase::kStarting)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (static_cast<Phase>(loop.phase_.load()) == Phase::kRefused) {
    stop_rt();
    throw SessionRefused(loop.reason_);
  }
  if (io.link) {
    std::string error;
    if (!io.link->Open(MakeMasterSetup(config, io), &error)) {
      stop_rt();
      throw SessionRefused(error);
    }
    const Master& m = io.link->master();
    result.adapter_rig_id = std::string(RigIdText(m.rig().rig_id));
    result.adapter_caps = m.rig().caps;
    result.adapter_emulated = (m.rig().caps & kCapEmulator) != 0;
    if (events.on_state) events.on_state("READY", fmt::format("adapter '{}' is READY", result.adapter_rig_id));
  }
  loop.go_.store(true);
  std::vector<CycleRecord> batch(4096);
  Phase reported = Phase::kPrepared;
  std::int64_t last_flush = MonotonicNowNs();
  const double total = static_cast<double>(config.Cycles() + config.RampOutCycles());
  auto drain = [&] {
    std::size_t n;
    while ((n = ring.Pop(batch.data(), batch.size())) > 0) {
      if (file.is_open()) file.write(reinterpret_cast<const char*>(batch.data()), static_cast<std::streamsize>(n * sizeof(CycleRecord)));
      for (std::size_t i = 0; i < n; ++i) consumer.Take(batch[i]);
    }
  };
  while (true) {
    const Phase phase = static_cast<Phase>(loop.phase_.load());
    drain();
    if (phase != reported) {
      if (phase == Phase::kSafe && events.on_fault) events.on_fault(loop.reason_);
      if (phase != Phase::kRefused && events.on_state) events.on_state(PhaseName(phase), "");
      reported = phase;
    }
    const std::int64_t now = MonotonicNowNs();
    if (file.is_open() && now - last_flush >= 100'000'000) {
      file.flush();
      last_flush = now;
    }
    if (events.on_progress) events.on_progress(std::min(1.0, static_cast<double>(loop.cycle_.load()) / total));
    if (phase == Phase::kDone || phase == Phase::kRefused) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  rt.join();
  drain();
  if (file.is_open()) file.flush();
  if (static_cast<Phase>(loop.phase_.load()) == Phase::kRefused) {
    std::string close;
    if (io.link) io.link->Close(StopMode::kImmediate, StopReason::kFault, &close);
    throw SessionRefused(loop.reason_);
  }
  result.stop = loop.stop_;
  result.reason = loop.stop_ == StopKind::kEnd || loop.stop_ == StopKind::kCancel ? "" : loop.reason_;
  result.cycles = loop.ran_;
  result.full_cycles = loop.full_cycles_;
  result.model_time = static_cast<double>(loop.ran_) * config.period();
  result.counters = loop.counters_;
  result.counters.log_dropped = ring.dropped();
  result.recording_complete = ring.dropped() == 0;
  result.realtime = loop.report_;
  result.dry_run_p999_us = loop.dry_run_p999_us_;
  result.close_error = loop.close_error_;
  if (io.link) {
    result.has_adapter_stats = io.link->master().has_stats();
    result.adapter_stats = io.link->master().stats();
  }
  return result;
}

// ---- indices ------------------------------------------------------------------

namespace {

// mean + 3 std (1/n), linear-bogie.md's eq. 11, and the RMS: the indices
// library's statistics over the samples given (already settled).
double MeanPlus3Std(const std::vector<double>& x) {
  if (x.empty()) return 0;
  const indices::SignalStatistics s = indices::Statistics(x, 1.0);
  return s.mean + 3 * s.std;
}

double Rms(const std::vector<double>& x) { return x.empty() ? 0 : indices::Statistics(x, 1.0).rms; }

}  // namespace

SessionIndices ComputeSessionIndices(const SessionConfig& c, const std::vector<CycleRecord>& records,
                                     std::uint64_t full_cycles) {
  SessionIndices out;
  auto& v = out.values;
  const double P = c.period();
  const double fs = 1.0 / P;
  std::vector<const CycleRecord*> use;
  for (const CycleRecord& r : records) {
    if (r.k < full_cycles && r.t >= c.settle_time - 1e-12) use.push_back(&r);
  }
  v["samples"] = static_cast<double>(use.size());
  if (use.empty()) return out;
  const int bogies = c.plant == SessionPlant::kLinearBogie ? 1 : 2;
  auto column = [&](auto get) {
    std::vector<double> x;
    x.reserve(use.size());
    for (const CycleRecord* r : use) x.push_back(get(*r));
    return x;
  };
  double ys = 0, phis = 0;
  for (int j = 0; j < bogies; ++j) {
    const double y = MeanPlus3Std(column([&](const CycleRecord& r) { return j == 0 ? r.y_b1 : r.y_b2; }));
    const double p = MeanPlus3Std(column([&](const CycleRecord& r) { return j == 0 ? r.psi_b1 : r.psi_b2; }));
    v[fmt::format("y_s_bogie{}", j + 1)] = y;
    v[fmt::format("phi_s_bogie{}", j + 1)] = p;
    ys = std::max(ys, y);
    phis = std::max(phis, p);
  }
  v["y_s"] = ys;
  v["phi_s"] = phis;
  if (c.plant == SessionPlant::kVehicle && use.size() >= indices::kMinSpectrumSamples) {
    double gb = 0, uic = 0;
    for (int j = 0; j < 2; ++j) {
      const auto a = column([&](const CycleRecord& r) { return j == 0 ? r.carbody_acc : r.carbody_acc_rear; });
      const double w_gb = indices::SperlingGb(a, fs, indices::RideDirection::kLateral).wz;
      const double w_uic = indices::SperlingUic(a, fs, indices::RideDirection::kLateral).wz;
      v[j == 0 ? "ride_index_lateral_front" : "ride_index_lateral_rear"] = w_gb;
      v[j == 0 ? "ride_index_lateral_uic_front" : "ride_index_lateral_uic_rear"] = w_uic;
      gb = std::max(gb, w_gb);
      uic = std::max(uic, w_uic);
    }
    v["ride_index_lateral"] = gb;
    v["ride_index_lateral_uic"] = uic;
  }
  // Forces: every position with a channel.
  double sum_sq = 0, peak = 0;
  std::size_t n_force = 0;
  double err_sq = 0, err_aligned_sq = 0;
  std::size_t n_err = 0;
  std::vector<double> fc_all, ft_all;
  bool have_delay = false;
  for (int p = 0; p < kPositions; ++p) {
    if (c.channels[p].mode == ChannelMode::kOff) continue;
    const auto f = column([&](const CycleRecord& r) { return r.position[p].f_applied; });
    for (double x : f) {
      sum_sq += x * x;
      peak = std::max(peak, std::abs(x));
    }
    n_force += f.size();
    v[fmt::format("actuator_force_rms_{}", PositionName(p))] = Rms(f);
    if (f.size() >= indices::kMinSpectrumSamples) {
      const indices::Spectrum s = indices::WelchPsd(f, fs, std::min<std::size_t>(4096, f.size()));
      if (out.psd_frequency.empty()) out.psd_frequency = s.frequency;
      if (s.frequency.size() == out.psd_frequency.size()) {
        out.psd.push_back(s.density);
        out.psd_names.push_back(PositionName(p));
      }
    }
    const bool measured = c.channels[p].mode == ChannelMode::kHardware || c.channels[p].mode == ChannelMode::kEmulated;
    if (measured) {
      const auto fc = column([&](const CycleRecord& r) { return r.position[p].f_c; });
      const auto ft = column([&](const CycleRecord& r) { return r.position[p].f_t; });
      for (std::size_t i = 0; i < fc.size(); ++i) {
        if (!std::isfinite(ft[i])) continue;
        err_sq += (ft[i] - fc[i]) * (ft[i] - fc[i]);
        ++n_err;
      }
      if (!have_delay) {
        fc_all = fc;
        ft_all = ft;
        have_delay = true;
      }
    }
  }
  v["actuator_force_rms"] = n_force ? std::sqrt(sum_sq / static_cast<double>(n_force)) : 0;
  v["actuator_force_peak"] = peak;
  if (n_err > 0) v["force_tracking_error_rms"] = std::sqrt(err_sq / static_cast<double>(n_err));
  if (have_delay && fc_all.size() > 64) {
    bool finite = std::all_of(ft_all.begin(), ft_all.end(), [](double x) { return std::isfinite(x); });
    if (finite) {
      DelayIdentificationConfig dc;
      dc.sample_time = P;
      dc.max_delay = std::min(0.2, 0.25 * static_cast<double>(fc_all.size()) * P);
      dc.bootstrap_samples = 200;
      double peak_value = 0;
      const DelayEstimate e = CrossCorrelationDelay(fc_all, ft_all, dc, &peak_value);
      v["identified_delay_s"] = e.delay;
      v["identified_delay_correlation"] = peak_value;
      if (std::isfinite(e.delay)) {
        const std::size_t d = static_cast<std::size_t>(std::llround(e.delay / P));
        for (std::size_t i = d; i < fc_all.size(); ++i) {
          const double x = ft_all[i] - fc_all[i - d];
          err_aligned_sq += x * x;
        }
        if (fc_all.size() > d)
          v["force_tracking_error_rms_aligned"] = std::sqrt(err_aligned_sq / static_cast<double>(fc_all.size() - d));
      }
    }
  }
  return out;
}

}  // namespace railstab::hil
