// A HIL session (docs/hil.md, "Sessions"): the sampled control loop of
// docs/model.md paced by the real-time clock, with a fixed-step plant, the
// channel mapping per actuator position, the link to an actuator adapter,
// and the safety rules.
//
// Threads: RunHilSession starts one real-time thread (pinned, SCHED_FIFO
// when permitted) that runs the plant, the controller, the channels and the
// UDP link and writes one CycleRecord per cycle into a preallocated SPSC
// ring; it never allocates, locks, logs or touches protobuf. The calling
// thread drains the ring into cycles.bin (flushed every 100 ms), keeps the
// records for the indices, and calls the SessionEvents callbacks
// (telemetry windows, timing each second, state changes, the fault).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/actuator_link.h"
#include "hil/session/cycle_record.h"
#include "hil/session/rt_support.h"
#include "hil/session/session_config.h"

namespace railstab::hil {

// The real-time thread's name while it runs cycles (after its set-up and
// START, before STOP): nothing on it allocates then.
inline constexpr const char* kRtThreadName = "railstab-rt";

// A session refused before START (rig, readiness, privileges, dry run):
// the job maps it to FAILED_PRECONDITION.
class SessionRefused : public std::runtime_error {
 public:
  explicit SessionRefused(const std::string& message) : std::runtime_error(message) {}
};

enum class StopKind : std::uint8_t { kEnd, kCancel, kEmergency, kFault };
const char* StopKindName(StopKind kind);  // "END", "CANCEL", "EMERGENCY", "FAULT"

// One telemetry window: min, max and last of each signal over the window,
// so that peaks survive the decimation.
struct TelemetrySignal {
  double min = 0, max = 0, last = 0;
};
struct TelemetryWindow {
  double t_start = 0, t_end = 0;  // model time, s
  std::uint64_t first_cycle = 0, cycles = 0;
  std::vector<std::string> names;  // the same every window
  std::vector<TelemetrySignal> signals;
};

struct TimingSnapshot {
  double t = 0;  // model time, s
  std::uint64_t cycles = 0;
  double lateness_p50_us = 0, lateness_p99_us = 0, lateness_max_us = 0;
  double exec_p99_us = 0;
  std::uint64_t overruns = 0, rx_missed = 0, rx_lost = 0;
  double rtt_p50_us = 0, rtt_p99_us = 0;
};

struct SessionEvents {  // all called on RunHilSession's calling thread
  std::function<void(const std::string& state, const std::string& detail)> on_state;
  std::function<void(const std::string& reason)> on_fault;
  std::function<void(const TelemetryWindow&)> on_telemetry;
  std::function<void(const TimingSnapshot&)> on_timing;
  std::function<void(double fraction)> on_progress;
};

struct SessionIo {
  ActuatorLink* link = nullptr;   // required with HARDWARE channels
  std::string rig_id;             // expected in HELLO_ACK
  std::uint64_t session_id = 0;   // 0: random
  std::string cycles_path;        // cycles.bin; empty: records kept in memory only
  const std::atomic<bool>* cancel = nullptr;
  const std::atomic<bool>* estop = nullptr;
  // A test signal (hil_delay_identification on a rig): the demand at
  // position `inject_position` in cycle k is (*inject)[k], 0 past its end,
  // before the ramps and clamps. Read-only on the real-time thread.
  const std::vector<double>* inject = nullptr;
  int inject_position = 0;
  // Test aid: busy-waits `stall_s` inside cycle `stall_at_cycle` (T12).
  std::int64_t stall_at_cycle = -1;
  double stall_s = 0;
};

struct SessionCounters {
  std::uint64_t overruns = 0, grace_overruns = 0, max_consecutive_overruns = 0;
  std::uint64_t force_clamps = 0, rate_clamps = 0;
  std::uint64_t rx_missed = 0, rx_late = 0, rx_lost = 0, rx_duplicate = 0, rx_reordered = 0;
  std::uint64_t rx_malformed = 0, rx_foreign = 0, rx_stale = 0, meas_rx = 0, cmd_tx = 0;
  std::uint64_t log_dropped = 0;
};

struct SessionResult {
  StopKind stop = StopKind::kEnd;
  std::string reason;           // quantified for a fault; "" for a normal end
  std::uint64_t cycles = 0;     // cycles run (records written)
  std::uint64_t full_cycles = 0;  // of those, before any ramp-out or safe phase
  double model_time = 0;        // s: cycles x P
  LogHistogram lateness, exec, period_error, rtt, meas_age;
  SessionCounters counters;
  RealtimeReport realtime;
  std::string plant;            // what ran
  double dry_run_p999_us = 0;
  // The adapter, from HELLO_ACK, STATUS and STATS.
  std::string adapter_rig_id;
  bool adapter_emulated = false;
  std::uint16_t adapter_caps = 0;
  bool has_adapter_stats = false;
  Stats adapter_stats{};
  std::string close_error;      // the STOP/BYE exchange, when it failed
  bool recording_complete = true;
  std::vector<CycleRecord> records;
};

// Runs a validated configuration. Throws InvalidArgument (the plant),
// SessionRefused (before START); once started, every outcome is a result.
SessionResult RunHilSession(const SessionConfig& config, SessionIo& io, const SessionEvents& events);

// The indices of a session (docs/hil.md, "Session results") from its
// records: y_s and phi_s per bogie, the ride index (VEHICLE), force RMS and
// peak, the tracking error, the identified delay; and the force PSD rows.
struct SessionIndices {
  std::map<std::string, double> values;
  std::vector<double> psd_frequency;             // Hz
  std::vector<std::vector<double>> psd;          // per position with a measured or applied force, N^2/Hz
  std::vector<std::string> psd_names;
};
SessionIndices ComputeSessionIndices(const SessionConfig& config, const std::vector<CycleRecord>& records,
                                     std::uint64_t full_cycles);

}  // namespace railstab::hil
