// The simulator's seam to an actuator adapter (docs/hil.md, "Hardware
// seam"): the master state machine (hil/master.h) over a transport.
//
//   UdpActuatorLink     RSHL over a non-blocking UDP socket (a rig's adapter,
//                       or railstab-actuator-emulator)
//   LocalEmulatorLink   the same bytes to an in-process slave with emulated
//                       actuators: no sockets, a virtual clock (unit tests)
//
// Open, Start and Close block (they run before and after the real-time
// loop). Send, PollNewest and SafeState are for the real-time thread: no
// allocation, no locks, no blocking, no logging.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hil/emulated_actuator.h"
#include "hil/master.h"
#include "hil/sdk/udp.h"

namespace railstab::hil {

struct CmdFrame {
  std::uint64_t cycle = 0;  // k
  Cmd cmd;
};

struct MeasFrame {
  std::uint64_t cycle = 0;  // k of the newest CMD the adapter had applied
  Meas meas;
};

struct LinkCounters {
  std::uint64_t cmd_tx = 0, meas_rx = 0, meas_lost = 0;
  std::uint64_t rx_duplicate = 0, rx_reordered = 0, rx_late = 0, rx_stale = 0;
  std::uint64_t rx_foreign = 0, rx_malformed = 0, resends = 0;
  std::int64_t rtt_ns = 0;  // of the newest datagram with an echo
};

class ActuatorLink {
 public:
  virtual ~ActuatorLink() = default;
  // HELLO, CONFIG, heartbeats until the adapter is READY (or the session
  // fails: *error says why, e.g. "NOT_READY: ...", "CONFIG refused: NACK 0x5006").
  virtual bool Open(const MasterSetup& setup, std::string* error) = 0;
  // START; true once it is ACKed (RUNNING).
  virtual bool Start(std::uint64_t first_cycle, std::string* error) = 0;
  // Real-time: one CMD for its cycle.
  virtual void Send(const CmdFrame& frame) = 0;
  // Real-time: drains what has arrived; the newest valid MEAS since the
  // last call, if any.
  virtual bool PollNewest(MeasFrame* frame) = 0;
  // Real-time, LOCKSTEP: waits up to `timeout_ns` for a MEAS newer than the
  // last one taken; false on timeout or when the master failed.
  virtual bool WaitNewest(MeasFrame* frame, std::int64_t timeout_ns) = 0;
  // Real-time: a zero CMD with SAFE set for `cycle` (after the fault sequence).
  virtual void SendZero(std::uint64_t cycle) = 0;
  // Real-time, once per cycle of the fault sequence: a zero CMD with SAFE
  // set for `cycle`, then STOP(IMMEDIATE, FAULT) as a new datagram.
  virtual void SafeState(std::uint64_t cycle) = 0;
  // Real-time: STOP(mode, reason) as a control PDU while the CMDs go on (the
  // adapter's own ramp with the PID in the adapter); PollNewest resends it
  // until it is ACKed, and Close then waits for its STOPPED.
  virtual void RequestStop(StopMode mode, StopReason reason) = 0;
  // STOP(mode, reason) unless RequestStop sent one, then the adapter's
  // STOPPED (or SAFE) and STATS, then BYE. False with *error if the adapter
  // did not answer.
  virtual bool Close(StopMode mode, StopReason reason, std::string* error) = 0;
  virtual LinkCounters Counters() const = 0;
  // The adapter's description, status and STATS as last received.
  virtual const Master& master() const = 0;
};

// The shared part: the master machine, an outbox and blocking waits over a
// transport the subclasses provide.
class MasterLink : public ActuatorLink {
 public:
  bool Open(const MasterSetup& setup, std::string* error) override;
  bool Start(std::uint64_t first_cycle, std::string* error) override;
  void Send(const CmdFrame& frame) override;
  bool PollNewest(MeasFrame* frame) override;
  bool WaitNewest(MeasFrame* frame, std::int64_t timeout_ns) override;
  void SendZero(std::uint64_t cycle) override;
  void SafeState(std::uint64_t cycle) override;
  void RequestStop(StopMode mode, StopReason reason) override;
  bool Close(StopMode mode, StopReason reason, std::string* error) override;
  LinkCounters Counters() const override;
  const Master& master() const override { return *master_; }

 protected:
  virtual bool OpenTransport(std::string* error) = 0;
  virtual void Transmit(std::span<const std::uint8_t> bytes) = 0;
  // One received datagram if there is one, without waiting, and when it
  // arrived (CLOCK_MONOTONIC ns): the RTT and MEAS age are taken from that.
  virtual bool ReceiveOne(Buffer& buffer, std::size_t* size, std::int64_t* arrival_ns) = 0;
  // Waits up to 1 ms for traffic (the local link runs its slave instead).
  virtual void Idle() = 0;
  virtual std::int64_t Now() = 0;

 private:
  void Flush();
  void Drain();
  // Runs Tick/receive until `done` or the master fails; `guard_ns` bounds a
  // dead adapter (the master's own resend limit fails it sooner).
  template <class Done>
  bool Pump(Done done, std::int64_t guard_ns, std::string* error);

  std::optional<Master> master_;
  Outbox out_;
  bool stop_requested_ = false;
};

class UdpActuatorLink : public MasterLink {
 public:
  // `endpoint` the adapter ("127.0.0.1:47800"); `local` the bind address.
  explicit UdpActuatorLink(std::string endpoint, std::string local = "127.0.0.1:0")
      : endpoint_(std::move(endpoint)), local_(std::move(local)) {}

 protected:
  bool OpenTransport(std::string* error) override;
  void Transmit(std::span<const std::uint8_t> bytes) override;
  bool ReceiveOne(Buffer& buffer, std::size_t* size, std::int64_t* arrival_ns) override;
  void Idle() override { socket_.Wait(1); }
  std::int64_t Now() override { return MonotonicNs(); }

 private:
  std::string endpoint_, local_;
  sockaddr_in peer_{};
  UdpSocket socket_;
};

struct LocalEmulatorSetup {
  SlaveSetup rig;
  EmulatedActuatorSetup actuator;  // every channel alike; CONFIG sets limits
  std::int64_t idle_step_ns = 1'000'000;  // virtual time per Idle()
};

// In process: every datagram is encoded, handed to a Slave and its answer
// decoded, exactly as on the wire; a CMD is applied, the actuators advance
// one period, and the MEAS comes back at once (lockstep, no delay).
class LocalEmulatorLink : public MasterLink {
 public:
  explicit LocalEmulatorLink(const LocalEmulatorSetup& setup);
  Slave& slave() { return slave_; }
  std::int64_t now() const { return now_; }
  // Tests: the next datagrams to the slave are dropped.
  void DropToSlave(int count) { drop_to_slave_ = count; }

 protected:
  bool OpenTransport(std::string*) override { return true; }
  void Transmit(std::span<const std::uint8_t> bytes) override;
  bool ReceiveOne(Buffer& buffer, std::size_t* size, std::int64_t* arrival_ns) override;
  void Idle() override;
  std::int64_t Now() override { return now_; }

 private:
  void Deliver(const Outbox& out);
  void OnSlaveEvent(SlaveEvent e);

  LocalEmulatorSetup setup_;
  Slave slave_;
  std::vector<EmulatedActuator> actuators_;
  std::vector<Buffer> inbox_;          // slave -> master
  std::vector<std::size_t> inbox_size_;
  std::size_t inbox_read_ = 0;
  Outbox slave_out_;
  std::int64_t now_ = 1'000'000'000;
  int drop_to_slave_ = 0;
};

}  // namespace railstab::hil
