// The exact sampled-data stability check for one PID candidate: balanced
// eigenvalues of the closed loop of solve/sampled_data.h (delay as shift
// states), with the count of unstable poles the optimiser's penalty uses.
#pragma once

#include <Eigen/Dense>

#include "control/controller_config.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"

namespace railstab {

struct ExactVerdict {
  bool stable = false;
  double spectral_radius = 0;  // over non-structural modes
  int unstable_poles = 0;      // non-structural eigenvalues with |z| >= 1
};

ExactVerdict ExactStability(const ContinuousPlant& plant, const DiscretePlant& discrete,
                            const ControllerConfig& controller, double lever_arm);

}  // namespace railstab
