// A time-domain run of the nonlinear vehicle (docs/vehicle.md): the sampled
// control loop (control/sampled_loop.h) with the vehicle as its plant, one
// control path per bogie (the same PID, allocation and delay blocks as the
// linear model), the indices of the paper's Table 3 and the ride indices.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "control/controller_config.h"
#include "core/run_control.h"
#include "core/time_series.h"
#include "track/track_config.h"
#include "vehicle/vehicle_integrator.h"
#include "vehicle/vehicle_model.h"

namespace railstab {

// TrackChannel: track/track_irregularity.h.

struct VehicleSimulationConfig {
  VehicleModelConfig model;
  double speed = 100;               // m/s, at t = 0
  double deceleration = 0;          // m/s^2: the speed falls linearly (a ramp-down); 0 = constant
  double duration = 9;              // s
  double output_sample_time = 1e-3; // s: the loop's step and the records' interval
  double settle_time = 1;           // s: statistics from here
  TrackConfig track;                // source of every channel (spectrum or table)
  // The channels the vehicle runs on; empty = DefaultTrackChannels(model.dof).
  std::vector<TrackChannel> channels;
  std::optional<ControllerConfig> controller;  // absent: passive
  IntegratorSettings integrator;
  bool gravity_in_ride_index = true;  // the floor accelerometer sees g phi_c
  // The vehicle's state at t = 0 (VehicleModel layout); empty = at rest.
  // The controller always starts afresh (integrators zero, no command in
  // the delay line).
  Eigen::VectorXd initial_state;

  // Throws InvalidArgument naming the field.
  void Validate() const;  // field names relative to the block
};

// Thrown by RemoteController::exchange to end the run early with the
// records up to the sample before: `cancelled` for a peer that went away or
// a cancel (the run ends incomplete), otherwise a failure whose message
// becomes the result's `failure` (a late or wrong reply, naming the step).
class RemoteControllerError : public std::runtime_error {
 public:
  RemoteControllerError(const std::string& message, bool cancelled)
      : std::runtime_error(message), cancelled_(cancelled) {}
  bool cancelled() const { return cancelled_; }

 private:
  bool cancelled_;
};

// Remote control (co-simulation): at each sample the measured outputs go
// out and the four actuator commands [front1, rear1, front2, rear2] (N) come
// back; throws RemoteControllerError to end the run (a timeout, a closed peer).
struct RemoteController {
  // Outputs at sample k: measured [y, psi] of each bogie and the time.
  std::function<std::array<double, kActuators>(std::size_t k, double t, const Eigen::Vector4d& measured)> exchange;
};

struct VehicleSimulationResult {
  TimeSeries series;    // timeseries.csv
  TimeSeries contact;   // contact.csv
  TimeSeries force_psd; // force_psd.csv
  std::map<std::string, double> summary;
  bool stable = true;
  bool complete = false;        // every sample recorded
  std::string failure;          // physical or solver failure, with the time ("" = none)
  double failure_time = 0;
  double wall_time_s = 0;
  long rhs_evaluations = 0;
  long solver_steps = 0;
  IntegratorStatistics statistics;  // the solver's counters (Jacobians, factorisations, restarts)
  Eigen::VectorXd final_state;  // the vehicle's state at the last sample
};

// Runs the case. A physical or solver failure ends the run early with the
// records up to it and `failure` set; a cancel stops it with complete =
// false. Throws InvalidArgument for a configuration that cannot run.
VehicleSimulationResult RunVehicleSimulation(const VehicleSimulationConfig& config, const RunControl& control,
                                             const RemoteController* remote = nullptr);

// The channels a run takes when its spec names none (docs/vehicle.md,
// "Track"): alignment and cross-level, plus the vertical in FULL; BOGIE6, the
// linear model's validation mode, takes the linear model's alignment only.
std::vector<TrackChannel> DefaultTrackChannels(VehicleDof dof);
// config.channels, or the default for its dof when it is empty.
std::vector<TrackChannel> EffectiveTrackChannels(const VehicleSimulationConfig& config);

// The track a configuration runs on (every channel it asks for), covering
// every wheelset over the run.
std::shared_ptr<const VehicleTrack> BuildVehicleTrack(const VehicleSimulationConfig& config,
                                                      const VehicleModel& model);

}  // namespace railstab
