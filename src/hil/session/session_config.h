// What a HIL session runs (docs/hil.md, "Sessions"): the plant, the loop's
// timing, the channel at each actuator position, the limits, watchdogs,
// overrun rules, real-time options and the excitation. Plain data: the
// conversion layer fills it from the job spec and the rig profile, and
// Validate() checks what the library itself needs.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "control/controller_config.h"
#include "hil/emulated_actuator.h"
#include "hil/wire.h"
#include "solve/linear_simulation.h"
#include "vehicle/vehicle_simulation.h"

namespace railstab::hil {

inline constexpr int kPositions = 4;  // B1_FRONT, B1_REAR, B2_FRONT, B2_REAR

enum class SessionPlant : std::uint8_t { kLinearBogie, kVehicle };
// REAL_TIME: paced by CLOCK_MONOTONIC. LOCKSTEP: each cycle waits for the
// MEAS of its CMD, no wall clock (emulator --lockstep only).
enum class Pace : std::uint8_t { kRealTime, kLockstep };
// TOP_OF_CYCLE sends the CMD computed in the cycle before at the wake-up;
// AFTER_STEP sends it as soon as it is computed.
enum class SendPhase : std::uint8_t { kTopOfCycle, kAfterStep };
enum class ChannelMode : std::uint8_t { kOff, kHardware, kIdealDelayed, kEmulated };
enum class OverrunPolicy : std::uint8_t { kFault, kCountOnly };
enum class OnMissing : std::uint8_t { kHold, kExtrapolate1 };

const char* PositionName(int position);  // "B1_FRONT", ...
const char* ChannelModeName(ChannelMode mode);

struct SessionChannel {
  ChannelMode mode = ChannelMode::kOff;
  // HARDWARE: the rig's channel and its inner loop.
  int adapter_channel = 0;
  InnerLoopCode inner_loop = InnerLoopCode::kRigDefault;
  double gain = std::numeric_limits<double>::quiet_NaN();  // NaN: the rig's default
  double omega1 = 20;                                      // rad/s, PHASE_LAG
  // IDEAL_DELAYED and EMULATED: F_c acts this long after it was computed;
  // a whole number of exchange periods.
  double delay = 0;
  // EMULATED: the in-process actuator (the emulator's classes).
  EmulatedActuatorSetup emulated;
};

struct SessionLimits {
  double force_max = 3000;    // N, |F_c| clamp
  double rate_max = 2e5;      // N/s, |dF_c/dt| clamp
  double stroke_trip = 0.025; // m, |z| beyond it for 2 cycles is a fault
  double force_trip = 0;      // N, |F_t| beyond it for 2 cycles is a fault; 0: 1.2 force_max
};

struct OverrunRules {
  OverrunPolicy policy = OverrunPolicy::kFault;
  int max_consecutive = 3;       // consecutive overruns that fault
  double max_lag_periods = 2;    // a wake later than this many periods faults at once
  double max_ratio = 0.01;       // overruns per cycle over any 1 s window
  int startup_grace_cycles = 100;  // overruns in the first cycles are counted, not fatal
};

struct RealtimeOptions {
  int cpu = -1;                 // the RT thread's core; -1: the last one
  bool lock_memory = true;      // mlockall
  bool fifo = true;             // try SCHED_FIFO
  int priority = 80;            // SCHED_FIFO priority
  bool require_fifo = false;    // a missing FIFO is FAILED_PRECONDITION
  bool dma_latency = true;      // hold /dev/cpu_dma_latency at 0
  int spin_us = 0;              // busy-wait this long before each target time
};

struct SessionConfig {
  SessionPlant plant = SessionPlant::kLinearBogie;
  LinearSimulationConfig linear;    // LINEAR_BOGIE: bogie, speed, input model, track
  VehicleSimulationConfig vehicle;  // VEHICLE: model, speed, track, channels
  double duration = 10;             // s of model time at full excitation (plus ramp-out)
  double model_step = 1e-3;         // h, s
  int substeps = 1;                 // integrator steps per model step (VEHICLE: RK4)
  int exchange_steps = 1;           // N: the exchange period P = N h
  double settle_time = 0;           // s: indices from here
  Pace pace = Pace::kRealTime;
  SendPhase send_phase = SendPhase::kTopOfCycle;
  std::optional<ControllerConfig> controller;  // absent: passive; its delay must be 0
  // SIMULATOR: the loop's PID computes F_c for every position. ADAPTER (the
  // paper's lower computer): the adapter runs the PID on the frame in each
  // CMD and returns F_c for all four positions in its MEAS; IDEAL_DELAYED and
  // EMULATED positions apply that F_c their delay after it arrived.
  ControllerLocation controller_location = ControllerLocation::kSimulator;
  std::array<SessionChannel, kPositions> channels{};
  SessionLimits limits;
  int meas_timeout_cycles = 0;      // 0: max(3, ceil(20 ms / P))
  int max_meas_age = 0;             // cycles; 0: meas_timeout_cycles (LOCKSTEP: no limit)
  int adapter_watchdog_cycles = 0;  // 0: max(3, ceil(20 ms / P)), at most 100 ms
  OnMissing on_missing = OnMissing::kHold;
  OverrunRules overruns;
  RealtimeOptions realtime;
  double ramp_in = 2;               // s, raised cosine on the excitation and the demands
  double ramp_out = 2;              // s, at the end, on Cancel and STOP(RAMP)
  double amplitude_scale = 1;       // (0, 1]: the track's amplitude_scale (recorded)
  double dry_run = 2;               // s of plant steps timed before START (REAL_TIME)
  double lockstep_timeout = 2;      // s a LOCKSTEP cycle waits for its MEAS
  double telemetry_rate = 50;       // Hz of HilTelemetry windows
  bool emulator_rig = false;        // the rig is an emulator: COUNT_ONLY is allowed

  double period() const { return model_step * exchange_steps; }
  bool has_hardware() const;
  bool pid_in_adapter() const { return controller_location == ControllerLocation::kAdapter; }
  // The session talks to an adapter: a HARDWARE channel, or its PID there.
  bool uses_link() const { return has_hardware() || pid_in_adapter(); }
  int MeasTimeoutCycles() const;
  int MaxMeasAge() const;
  int AdapterWatchdogCycles() const;
  // Whole cycles of a channel's delay.
  int DelayCycles(int position) const;
  std::uint64_t Cycles() const;     // cycles at full excitation: round(duration / P) + 1
  std::uint64_t RampOutCycles() const;

  // Throws InvalidArgument naming the field under `prefix` ("hil_session").
  void Validate(const std::string& prefix) const;
};

}  // namespace railstab::hil
