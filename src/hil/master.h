// The simulator (master) side of RSHL as a pure state machine (docs/hil.md,
// "States and handshake"): no sockets, no clock, no allocation, so the
// server's real-time thread can run it between its clock reads.
//
//   Begin: HELLO -> HELLO_ACK checked (rig id, limits, caps) -> CONFIG -> ACK
//   heartbeats every 100 ms until STATUS shows READY, AMP_ENABLED, TARED
//   Start: START -> ACK -> RUNNING: SendCmd per cycle, TakeMeas the newest
//   Stop: STOP -> ACK -> STATUS STOPPED (+ STATS);  Bye: BYE -> ACK
//
// Control PDUs are resent every 50 ms with the same seq and RETRANSMIT set,
// at most 10 times; then the session fails "adapter_unresponsive in <state>".
#pragma once

#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <span>

#include "hil/codec.h"
#include "hil/receiver.h"
#include "hil/slave.h"  // Outbox

namespace railstab::hil {

struct MasterSetup {
  std::uint64_t session_id = 1;
  RigId expected_rig_id{};
  Config config{};  // binding; its limits are the job's
  std::uint16_t required_caps = 0;
  std::int64_t resend_interval_ns = 50'000'000;
  int max_resends = 10;
  std::int64_t heartbeat_interval_ns = 100'000'000;
  std::int64_t ready_timeout_ns = 30'000'000'000;
  std::uint64_t max_meas_age = 20;  // cycles; older MEAS are late
};

enum class MasterPhase : std::uint8_t {
  kIdle, kHello, kConfig, kWaitReady, kReady, kStart, kRunning, kStop, kStopped, kBye, kDone,
  kFailed,
};

inline const char* MasterPhaseName(MasterPhase p) {
  static constexpr const char* kNames[] = {"IDLE", "HELLO", "CONFIG", "WAIT_READY", "READY",
                                           "START", "RUNNING", "STOP", "STOPPED", "BYE",
                                           "DONE", "FAILED"};
  return kNames[static_cast<int>(p)];
}

struct MasterCounters {
  std::array<std::uint64_t, kDropCount> malformed{};
  std::uint64_t foreign = 0, duplicate = 0, reordered = 0, stale = 0, late = 0;
  std::uint64_t meas_rx = 0, resends = 0, cmd_tx = 0;
};

class Master {
 public:
  explicit Master(const MasterSetup& setup) : setup_(setup) {}

  void Begin(std::int64_t now, Outbox& out) {
    Hello h;
    h.period_us = setup_.config.period_us;
    h.expected_rig_id = setup_.expected_rig_id;
    SendControl(h, kAnyState, now, out);
    phase_ = MasterPhase::kHello;
  }

  // A received datagram; returns true when the phase changed.
  bool OnDatagram(std::span<const std::uint8_t> bytes, std::int64_t now, Outbox& out) {
    const MasterPhase before = phase_;
    Header h;
    Drop d = DecodeHeader(bytes, &h);
    if (d != Drop::kNone) {
      ++counters_.malformed[static_cast<int>(d)];
      return false;
    }
    if (h.session_id != setup_.session_id) {
      ++counters_.foreign;
      return false;
    }
    Body body;
    d = DecodeBody(h, bytes, Role::kSimulator, &body);
    if (d != Drop::kNone) {
      ++counters_.malformed[static_cast<int>(d)];
      return false;
    }
    const SeqVerdict v = window_.Accept(h.seq);
    if (v == SeqVerdict::kDuplicate) {
      ++counters_.duplicate;
      return false;
    }
    if (v == SeqVerdict::kTooOld) {
      ++counters_.stale;
      return false;
    }
    last_rx_ = {true, h.seq, h.t_send_ns, now};
    // The peer's times are untrusted: wrapping arithmetic, never overflow.
    if (h.t_echo_ns != 0 && h.echo_seq != kNoEchoSeq)
      rtt_ns_ = static_cast<std::int64_t>(static_cast<std::uint64_t>(now) -
                                          static_cast<std::uint64_t>(h.t_echo_ns) -
                                          static_cast<std::uint64_t>(h.t_hold_ns));
    adapter_state_ = static_cast<State>(h.sender_state < kStateCount ? h.sender_state : 0);
    if (h.type == PduType::kMeas) {
      meas_cycles_.Received(h.cycle);
      if (v == SeqVerdict::kReordered) {
        ++counters_.reordered;  // newer data was already used
        return false;
      }
      OnMeas(h, std::get<Meas>(body));
      return false;
    }
    switch (h.type) {
      case PduType::kHelloAck: OnHelloAck(h, std::get<HelloAck>(body), now, out); break;
      case PduType::kAck: OnAck(std::get<Ack>(body), now, out); break;
      case PduType::kNack: OnNack(std::get<Nack>(body)); break;
      case PduType::kStatus: OnStatus(std::get<Status>(body), now, out); break;
      case PduType::kStats:
        stats_ = std::get<Stats>(body);
        has_stats_ = true;
        break;
      case PduType::kError: {
        const Error& e = std::get<Error>(body);
        adapter_error_ = e.code;
        if (phase_ != MasterPhase::kBye && phase_ != MasterPhase::kDone)
          Fail("adapter ERROR 0x%04X %s: %.*s", static_cast<unsigned>(e.code), ErrorCodeName(e.code),
               static_cast<int>(e.text_len), e.text.data());
        break;
      }
      default: break;
    }
    return phase_ != before;
  }

  // Resends, heartbeats and the ready timeout.
  void Tick(std::int64_t now, Outbox& out) {
    if (phase_ == MasterPhase::kFailed || phase_ == MasterPhase::kDone) return;
    if (pending_.valid && now - pending_.sent_ns >= setup_.resend_interval_ns) {
      if (pending_.resends >= setup_.max_resends) {
        Fail("adapter_unresponsive in %s", StateName(adapter_state_));
        return;
      }
      ++pending_.resends;
      ++counters_.resends;
      pending_.sent_ns = now;
      Header h = pending_.header;
      h.flags |= kFlagRetransmit;
      Emit(h, pending_.body, now, out);
    }
    if (phase_ != MasterPhase::kRunning && phase_ >= MasterPhase::kWaitReady &&
        now - last_heartbeat_ns_ >= setup_.heartbeat_interval_ns) {
      last_heartbeat_ns_ = now;
      Header h = NextHeader(PduType::kHeartbeat, now);
      Emit(h, Heartbeat{}, now, out);
    }
    if (phase_ == MasterPhase::kWaitReady && now - configured_ns_ > setup_.ready_timeout_ns)
      Fail("ready_timeout: adapter not READY within %.0f s", setup_.ready_timeout_ns * 1e-9);
  }

  // Only in READY; the phase becomes RUNNING at the ACK.
  bool Start(std::uint64_t first_cycle, std::int64_t now, Outbox& out) {
    if (phase_ != MasterPhase::kReady) return false;
    SendControl(hil::Start{first_cycle}, static_cast<std::uint8_t>(State::kReady), now, out);
    phase_ = MasterPhase::kStart;
    return true;
  }
  // One CMD for cycle k; never resent.
  void SendCmd(std::uint64_t k, const Cmd& cmd, std::int64_t now, Outbox& out, bool safe = false) {
    Header h = NextHeader(PduType::kCmd, now);
    h.cycle = k;
    if (safe) h.flags |= kFlagSafe;
    ++counters_.cmd_tx;
    Emit(h, cmd, now, out);
    cycle_ = k;
  }
  // The safe state's first datagram: a zero CMD, FORCES_ENABLED clear, SAFE set.
  void SendZeroCmd(std::uint64_t k, std::int64_t now, Outbox& out) {
    Cmd zero;
    zero.n_ch = setup_.config.n_ch;
    SendCmd(k, zero, now, out, /*safe=*/true);
  }
  // STOP(IMMEDIATE, FAULT) is sent on three cycles as new datagrams, not resends.
  void SendStop(StopMode mode, StopReason reason, std::int64_t now, Outbox& out,
                bool as_control = true) {
    const Stop stop{mode, reason};
    if (as_control) {
      SendControl(stop, kAnyState, now, out);
      if (phase_ != MasterPhase::kFailed) phase_ = MasterPhase::kStop;
    } else {
      Header h = NextHeader(PduType::kStop, now);
      h.flags |= kFlagAckReq;
      Emit(h, stop, now, out);
    }
  }
  void Bye(std::int64_t now, Outbox& out) {
    SendControl(hil::Bye{}, kAnyState, now, out);
    if (phase_ != MasterPhase::kFailed) phase_ = MasterPhase::kBye;
  }

  // The newest MEAS accepted since the last call.
  bool TakeMeas(Meas* meas, std::uint64_t* cycle) {
    if (!meas_fresh_) return false;
    meas_fresh_ = false;
    *meas = meas_;
    *cycle = meas_cycle_;
    return true;
  }

  MasterPhase phase() const { return phase_; }
  State adapter_state() const { return adapter_state_; }
  const char* failure() const { return failure_; }
  const HelloAck& rig() const { return rig_; }
  const Status& status() const { return status_; }
  bool has_stats() const { return has_stats_; }
  const Stats& stats() const { return stats_; }
  const MasterCounters& counters() const { return counters_; }
  std::uint64_t meas_lost() const { return meas_cycles_.lost(); }
  std::uint64_t meas_newest_cycle() const { return meas_cycles_.newest(); }
  std::int64_t rtt_ns() const { return rtt_ns_; }
  ErrorCode last_nack() const { return last_nack_; }

 private:
  struct Pending {
    bool valid = false;
    Header header;
    Body body;
    std::int64_t sent_ns = 0;
    int resends = 0;
  };
  struct LastRx {
    bool valid = false;
    std::uint32_t seq = 0;
    std::int64_t t_send_ns = 0, local_ns = 0;
  };

  void OnHelloAck(const Header& h, const HelloAck& a, std::int64_t now, Outbox& out) {
    if (phase_ != MasterPhase::kHello || !Acks(h)) return;
    pending_.valid = false;
    rig_ = a;
    if (RigIdText(setup_.expected_rig_id) != RigIdText(a.rig_id) &&
        !RigIdText(setup_.expected_rig_id).empty())
      return Fail("rig_id mismatch: expected '%.*s', the adapter is '%.*s'",
                  static_cast<int>(RigIdText(setup_.expected_rig_id).size()),
                  RigIdText(setup_.expected_rig_id).data(),
                  static_cast<int>(RigIdText(a.rig_id).size()), RigIdText(a.rig_id).data());
    if ((a.caps & setup_.required_caps) != setup_.required_caps)
      return Fail("adapter caps 0x%04X lack 0x%04X", a.caps, setup_.required_caps);
    const Config& c = setup_.config;
    for (int i = 0; i < c.n_ch; ++i) {
      const ChannelConfig& ch = c.channels[i];
      if (ch.adapter_channel == kNoAdapterChannel) continue;
      if (ch.adapter_channel >= a.n_ch)
        return Fail("channels[%d].adapter_channel %u not on the rig (0..%d)", i,
                    ch.adapter_channel, a.n_ch - 1);
      const RigChannelLimits& lim = a.channels[ch.adapter_channel];
      if (lim.force_max_N < ch.force_limit_N || lim.stroke_max_m < ch.stroke_trip_m)
        return Fail("channels[%d] (adapter channel %u): the rig declares force_max %.0f N and stroke_max %.4f m, "
                    "below the job's %.0f N and %.4f m", i, ch.adapter_channel, lim.force_max_N, lim.stroke_max_m,
                    ch.force_limit_N, ch.stroke_trip_m);
    }
    SendControl(c, static_cast<std::uint8_t>(State::kConfiguration), now, out);
    phase_ = MasterPhase::kConfig;
  }
  void OnAck(const Ack& a, std::int64_t now, Outbox&) {
    if (!pending_.valid || a.acked_seq != pending_.header.seq) return;
    const PduType acked = pending_.header.type;
    pending_.valid = false;
    if (acked == PduType::kConfig && phase_ == MasterPhase::kConfig) {
      phase_ = MasterPhase::kWaitReady;
      configured_ns_ = now;
      last_heartbeat_ns_ = now - setup_.heartbeat_interval_ns;  // a heartbeat at once
    } else if (acked == PduType::kStart && phase_ == MasterPhase::kStart) {
      phase_ = MasterPhase::kRunning;
    } else if (acked == PduType::kBye && phase_ == MasterPhase::kBye) {
      phase_ = MasterPhase::kDone;
    }
  }
  void OnNack(const Nack& n) {
    if (!pending_.valid || n.nacked_seq != pending_.header.seq) return;
    last_nack_ = n.code;
    const PduType refused = pending_.header.type;
    pending_.valid = false;
    Fail("%s refused: NACK 0x%04X", PduName(refused), static_cast<unsigned>(n.code));
  }
  void OnStatus(const Status& s, std::int64_t, Outbox&) {
    status_ = s;
    if (s.fault_code == static_cast<std::uint32_t>(ErrorCode::kNotReady) &&
        phase_ == MasterPhase::kWaitReady)
      return Fail("NOT_READY: the adapter cannot become ready (fault 0x5005)");
    if (phase_ == MasterPhase::kWaitReady && s.state == State::kReady &&
        (s.adapter_flags & kAdapterAmpEnabled) && (s.adapter_flags & kAdapterTared) &&
        !(s.adapter_flags & kAdapterHwEstop) && s.fault_code == 0)
      phase_ = MasterPhase::kReady;
    if ((phase_ == MasterPhase::kStop || phase_ == MasterPhase::kRunning) &&
        (s.state == State::kStopped || s.state == State::kSafe))
      phase_ = MasterPhase::kStopped;
  }
  void OnMeas(const Header& h, const Meas& m) {
    if (cycle_ >= h.cycle && cycle_ - h.cycle > setup_.max_meas_age) {
      ++counters_.late;
      return;
    }
    ++counters_.meas_rx;
    meas_ = m;
    meas_cycle_ = h.cycle;
    meas_fresh_ = true;
  }

  bool Acks(const Header&) const { return pending_.valid; }

  Header NextHeader(PduType type, std::int64_t now) {
    Header h;
    h.type = type;
    h.seq = tx_seq_++;
    h.session_id = setup_.session_id;
    h.cycle = cycle_;
    h.t_send_ns = now;
    h.t_echo_ns = last_rx_.valid ? last_rx_.t_send_ns : 0;
    h.t_hold_ns = last_rx_.valid ? now - last_rx_.local_ns : 0;
    h.echo_seq = last_rx_.valid ? last_rx_.seq : kNoEchoSeq;
    h.sender_state = kSimulatorState;
    return h;
  }
  void SendControl(const Body& body, std::uint8_t expected, std::int64_t now, Outbox& out) {
    Header h = NextHeader(TypeOf(body), now);
    h.flags = kFlagAckReq;
    h.expected_state = expected;
    pending_ = {true, h, body, now, 0};
    Emit(h, body, now, out);
  }
  // A resend keeps its seq but refreshes its times and echo.
  void Emit(Header h, const Body& body, std::int64_t now, Outbox& out) {
    h.t_send_ns = now;
    h.t_echo_ns = last_rx_.valid ? last_rx_.t_send_ns : 0;
    h.t_hold_ns = last_rx_.valid ? now - last_rx_.local_ns : 0;
    h.echo_seq = last_rx_.valid ? last_rx_.seq : kNoEchoSeq;
    if (out.count >= Outbox::kCapacity) {
      ++out.overflow;
      return;
    }
    const std::size_t n = Encode(h, body, out.data[out.count]);
    if (n == 0) {
      ++out.overflow;
      return;
    }
    out.size[out.count] = n;
    out.type[out.count] = TypeOf(body);
    ++out.count;
  }
  __attribute__((format(printf, 2, 3))) void Fail(const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vsnprintf(failure_, sizeof failure_, format, args);
    va_end(args);
    phase_ = MasterPhase::kFailed;
    pending_.valid = false;
  }

  MasterSetup setup_;
  MasterPhase phase_ = MasterPhase::kIdle;
  State adapter_state_ = State::kAlive;
  HelloAck rig_{};
  Status status_{};
  Stats stats_{};
  bool has_stats_ = false;
  Pending pending_;
  LastRx last_rx_;
  SeqWindow window_;
  CycleLoss meas_cycles_;
  std::uint32_t tx_seq_ = 0;
  std::uint64_t cycle_ = 0;
  std::int64_t last_heartbeat_ns_ = 0, configured_ns_ = 0, rtt_ns_ = 0;
  Meas meas_{};
  std::uint64_t meas_cycle_ = 0;
  bool meas_fresh_ = false;
  ErrorCode last_nack_ = ErrorCode::kNone, adapter_error_ = ErrorCode::kNone;
  MasterCounters counters_;
  char failure_[160] = "";
};

}  // namespace railstab::hil
