#include "optimise/exact_stability.h"

#include <cmath>

namespace railstab {

ExactVerdict ExactStability(const ContinuousPlant& plant, const DiscretePlant& discrete,
                            const ControllerConfig& controller, double lever_arm) {
  const ClosedLoop cl = MakeClosedLoop(plant, discrete, controller, lever_arm);
  const int structural = plant.inertial ? cl.integrating_channels : 0;
  const ClassifiedEigenvalues c = ClassifyEigenvalues(cl.A, structural);
  ExactVerdict v;
  for (Eigen::Index i = 0; i < c.z.size(); ++i) {
    if (c.structural[i]) continue;
    const double r = std::abs(c.z[i]);
    v.spectral_radius = std::max(v.spectral_radius, r);
    if (r >= 1) ++v.unstable_poles;
  }
  v.stable = v.unstable_poles == 0;
  return v;
}

}  // namespace railstab
