// The plants a HIL session steps at a fixed model step h (docs/hil.md,
// "Sessions"): the linear bogie by its exact discretisation at h (the same
// matrices the offline linear_simulation uses, with the actuator forces as
// the held input), and the nonlinear vehicle by ARKODE's RK4 (substeps per
// model step). Step() does no allocation for the linear bogie; the vehicle's
// RK4 step is SUNDIALS' fixed-step ERKStep on preallocated vectors.
//
// The excitation: the track (already scaled by its amplitude_scale) is
// multiplied by a raised-cosine fade over the first v ramp_in metres ahead of
// the leading wheelset (so each wheelset meets the fade as it gets there).
#pragma once

#include <array>
#include <memory>
#include <string>

#include "hil/session/session_config.h"

namespace railstab::hil {

struct PlantMeasure {
  std::array<double, 4> frame{};  // y_b1 m, psi_b1 rad, y_b2, psi_b2
  double carbody_acc = 0;         // m/s^2, floor lateral acceleration over bogie 1 (VEHICLE)
  double carbody_acc_rear = 0;    // over bogie 2
};

class SessionPlantModel {
 public:
  virtual ~SessionPlantModel() = default;
  // The outputs at the current time.
  virtual PlantMeasure Measure() const = 0;
  // One model step with the forces at B1_FRONT, B1_REAR, B2_FRONT, B2_REAR
  // held (N, the actuator sign of docs/model.md). False with `*fault` set
  // (a static text) when the state is not finite or the model failed.
  virtual bool Step(const std::array<double, 4>& forces, const char** fault) = 0;
  virtual int bogies() const = 0;
  virtual bool has_carbody() const = 0;
  // Model steps taken.
  virtual std::uint64_t steps() const = 0;
  virtual std::string Describe() const = 0;
};

// Builds the plant of a validated configuration (the track for the whole run
// including ramp-out); throws InvalidArgument naming the field.
std::unique_ptr<SessionPlantModel> MakeSessionPlant(const SessionConfig& config);

// The raised-cosine fade, 0 at x <= 0 and 1 at x >= 1.
double RaisedCosine(double x);

}  // namespace railstab::hil
