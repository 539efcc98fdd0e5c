#include "hil/actuator_link.h"

#include <cmath>

namespace railstab::hil {

// ---- MasterLink --------------------------------------------------------------

void MasterLink::Flush() {
  for (int i = 0; i < out_.count; ++i) Transmit(out_[i]);
  out_.Clear();
}

void MasterLink::Drain() {
  Buffer buffer;
  std::size_t size = 0;
  std::int64_t arrival = 0;
  while (ReceiveOne(buffer, &size, &arrival)) {
    master_->OnDatagram(std::span<const std::uint8_t>(buffer.data(), size), arrival, out_);
    Flush();
  }
}

template <class Done>
bool MasterLink::Pump(Done done, std::int64_t guard_ns, std::string* error) {
  const std::int64_t start = Now();
  while (!done()) {
    if (master_->phase() == MasterPhase::kFailed) {
      if (error) *error = master_->failure();
      return false;
    }
    if (Now() - start > guard_ns) {
      if (error)
        *error = std::string("adapter_unresponsive in ") + StateName(master_->adapter_state());
      return false;
    }
    master_->Tick(Now(), out_);
    Flush();
    Idle();
    Drain();
  }
  return true;
}

bool MasterLink::Open(const MasterSetup& setup, std::string* error) {
  if (!OpenTransport(error)) return false;
  master_.emplace(setup);
  master_->Begin(Now(), out_);
  Flush();
  return Pump([&] { return master_->phase() == MasterPhase::kReady; },
              setup.ready_timeout_ns + 1'000'000'000, error);
}

bool MasterLink::Start(std::uint64_t first_cycle, std::string* error) {
  if (!master_->Start(first_cycle, Now(), out_)) {
    if (error) *error = std::string("START needs READY; the link is ") +
                        MasterPhaseName(master_->phase());
    return false;
  }
  Flush();
  return Pump([&] { return master_->phase() == MasterPhase::kRunning; }, 2'000'000'000, error);
}

void MasterLink::Send(const CmdFrame& frame) {
  master_->SendCmd(frame.cycle, frame.cmd, Now(), out_);
  Flush();
}

// A STOP sent from the real-time loop is resent here until it is ACKed.
void MasterLink::RequestStop(StopMode mode, StopReason reason) {
  if (master_->phase() != MasterPhase::kRunning) return;
  master_->SendStop(mode, reason, Now(), out_);
  stop_requested_ = true;
  Flush();
}

bool MasterLink::PollNewest(MeasFrame* frame) {
  if (stop_requested_) {
    master_->Tick(Now(), out_);
    Flush();
  }
  Drain();
  return master_->TakeMeas(&frame->meas, &frame->cycle);
}

bool MasterLink::WaitNewest(MeasFrame* frame, std::int64_t timeout_ns) {
  const std::int64_t start = Now();
  while (true) {
    if (stop_requested_) {
      master_->Tick(Now(), out_);
      Flush();
    }
    Drain();
    if (master_->TakeMeas(&frame->meas, &frame->cycle)) return true;
    if (master_->phase() == MasterPhase::kFailed || Now() - start > timeout_ns) return false;
    Idle();
  }
}

void MasterLink::SendZero(std::uint64_t cycle) {
  master_->SendZeroCmd(cycle, Now(), out_);
  Flush();
}

void MasterLink::SafeState(std::uint64_t cycle) {
  master_->SendZeroCmd(cycle, Now(), out_);
  master_->SendStop(StopMode::kImmediate, StopReason::kFault, Now(), out_, false);
  Flush();
}

bool MasterLink::Close(StopMode mode, StopReason reason, std::string* error) {
  const bool running = master_->phase() == MasterPhase::kRunning;
  if (running || (stop_requested_ && master_->phase() != MasterPhase::kFailed)) {
    if (running) master_->SendStop(mode, reason, Now(), out_);
    Flush();
    // STOPPED (or SAFE), and the STATS that follows it.
    if (!Pump([&] { return master_->phase() == MasterPhase::kStopped && master_->has_stats(); },
              2'000'000'000, error))
      return false;
  }
  if (master_->phase() == MasterPhase::kFailed) {
    if (error) *error = master_->failure();
    return false;
  }
  master_->Bye(Now(), out_);
  Flush();
  return Pump([&] { return master_->phase() == MasterPhase::kDone; }, 2'000'000'000, error);
}

LinkCounters MasterLink::Counters() const {
  LinkCounters c;
  const MasterCounters& m = master_->counters();
  c.cmd_tx = m.cmd_tx;
  c.meas_rx = m.meas_rx;
  c.meas_lost = master_->meas_lost();
  c.rx_duplicate = m.duplicate;
  c.rx_reordered = m.reordered;
  c.rx_late = m.late;
  c.rx_stale = m.stale;
  c.rx_foreign = m.foreign;
  for (std::uint64_t n : m.malformed) c.rx_malformed += n;
  c.resends = m.resends;
  c.rtt_ns = master_->rtt_ns();
  return c;
}

// ---- UdpActuatorLink ---------------------------------------------------------

bool UdpActuatorLink::OpenTransport(std::string* error) {
  if (!ParseEndpoint(endpoint_, &peer_, error)) return false;
  if (!socket_.Open(local_, error)) return false;
  socket_.EnableTimestamps();  // without it the RTT includes the wait to the next poll
  return true;
}

void UdpActuatorLink::Transmit(std::span<const std::uint8_t> bytes) { socket_.SendTo(bytes, peer_); }

bool UdpActuatorLink::ReceiveOne(Buffer& buffer, std::size_t* size, std::int64_t* arrival_ns) {
  sockaddr_in from{};
  // Datagrams from anyone but the adapter are not ours to look at.
  while (true) {
    const ssize_t n = socket_.ReceiveTimed(buffer, &from, arrival_ns);
    if (n < 0) return false;
    if (!SameEndpoint(from, peer_)) continue;
    // A truncated oversize datagram keeps a size the codec refuses.
    *size = static_cast<std::size_t>(n) > buffer.size() ? 0 : static_cast<std::size_t>(n);
    return true;
  }
}

// ---- LocalEmulatorLink -------------------------------------------------------

LocalEmulatorLink::LocalEmulatorLink(const LocalEmulatorSetup& setup)
    : setup_(setup), slave_(setup.rig) {
  inbox_.reserve(64);
  inbox_size_.reserve(64);
}

void LocalEmulatorLink::Deliver(const Outbox& out) {
  for (int i = 0; i < out.count; ++i) {
    Buffer b{};
    std::copy(out.data[i].begin(), out.data[i].begin() + static_cast<std::ptrdiff_t>(out.size[i]),
              b.begin());
    inbox_.push_back(b);
    inbox_size_.push_back(out.size[i]);
  }
}

void LocalEmulatorLink::OnSlaveEvent(SlaveEvent e) {
  const Config& c = slave_.config();
  if (e == SlaveEvent::kConfigured) {
    actuators_.clear();
    for (int i = 0; i < c.n_ch; ++i) {
      EmulatedActuatorSetup s = setup_.actuator;
      s.force_limit_N = c.channels[i].force_limit_N;
      s.rate_limit_N_s = c.channels[i].rate_limit_N_s;
      if (c.channels[i].stroke_trip_m > 0) s.stroke_trip_m = c.channels[i].stroke_trip_m;
      s.seed = setup_.actuator.seed + static_cast<std::uint64_t>(i);
      actuators_.emplace_back(s);
    }
  } else if (e == SlaveEvent::kCmd) {
    const double period = slave_.period_s();
    const int steps =
        static_cast<int>(std::lround(period * setup_.actuator.inner_rate_hz));
    Meas meas;
    meas.n_ch = c.n_ch;
    const Cmd& cmd = slave_.cmd();
    const bool enabled = (cmd.flags & kCmdForcesEnabled) != 0;
    for (int i = 0; i < c.n_ch && i < static_cast<int>(actuators_.size()); ++i) {
      const double demand = enabled ? cmd.demand[i] * slave_.OutputScale() : 0.0;
      const double f = actuators_[i].LimitDemand(demand, period);
      actuators_[i].Step(f, steps);
      const ActuatorSample s = actuators_[i].Sample(true);
      meas.channels[i] = {s.f_c, s.f_t, s.f_a, s.z, s.status};
    }
    slave_.SendMeas(meas, slave_.cmd_cycle(), now_, slave_out_);
    // The virtual clock: each CMD is one period.
    now_ += static_cast<std::int64_t>(std::llround(period * 1e9));
    slave_.AdvanceRamp(period, now_, slave_out_);
  }
}

void LocalEmulatorLink::Transmit(std::span<const std::uint8_t> bytes) {
  if (drop_to_slave_ > 0) {
    --drop_to_slave_;
    return;
  }
  slave_out_.Clear();
  OnSlaveEvent(slave_.OnDatagram(bytes, now_, slave_out_));
  Deliver(slave_out_);
}

bool LocalEmulatorLink::ReceiveOne(Buffer& buffer, std::size_t* size, std::int64_t* arrival_ns) {
  *arrival_ns = now_;
  if (inbox_read_ >= inbox_.size()) {
    inbox_.clear();
    inbox_size_.clear();
    inbox_read_ = 0;
    return false;
  }
  buffer = inbox_[inbox_read_];
  *size = inbox_size_[inbox_read_];
  ++inbox_read_;
  return true;
}

void LocalEmulatorLink::Idle() {
  now_ += setup_.idle_step_ns;
  slave_out_.Clear();
  slave_.AdvanceRamp(setup_.idle_step_ns * 1e-9, now_, slave_out_);
  RigHealth health;
  health.amp_enabled = health.tared = true;
  for (const auto& a : actuators_)
    if (a.tripped()) health.limit_trip = true;
  OnSlaveEvent(slave_.Tick(now_, health, slave_out_));
  Deliver(slave_out_);
}

}  // namespace railstab::hil
