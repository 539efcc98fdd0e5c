// The exact sampled-data stability check for one PID candidate: balanced
// eigenvalues of the closed loop of solve/sampled_data.h (delay as shift
// states), with the count of unstable poles the optimiser's violation uses,
// the least damping ratio of its modes and the roots outside a margin region.
#pragma once

#include <Eigen/Dense>

#include "control/controller_config.h"
#include "optimise/stability_screen.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"

namespace railstab {

struct ExactVerdict {
  bool stable = false;
  double spectral_radius = 0;  // over non-structural modes
  int unstable_poles = 0;      // non-structural eigenvalues with |z| >= 1
  // Least damping ratio over the non-structural modes (SampledModeDamping)
  // and that mode's damped frequency, Hz.
  double least_damping_ratio = 1;
  double least_damping_frequency_hz = 0;
  int outside_region = 0;  // non-structural eigenvalues outside `region`
};

ExactVerdict ExactStability(const ContinuousPlant& plant, const DiscretePlant& discrete,
                            const ControllerConfig& controller, double lever_arm,
                            const ScreenRegion& region = {});

}  // namespace railstab
