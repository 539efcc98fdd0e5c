#include "optimise/exact_stability.h"

#include <cmath>

namespace railstab {

ExactVerdict ExactStability(const ContinuousPlant& plant, const DiscretePlant& discrete,
                            const ControllerConfig& controller, double lever_arm,
                            const ScreenRegion& region) {
  const ClosedLoop cl = MakeClosedLoop(plant, discrete, controller, lever_arm);
  const int structural = cl.structural;
  const ClassifiedEigenvalues c = ClassifyEigenvalues(cl.A, structural);
  ExactVerdict v;
  for (Eigen::Index i = 0; i < c.z.size(); ++i) {
    if (c.structural[i]) continue;
    const double r = std::abs(c.z[i]);
    // A NaN modulus counts as unstable: never "stable" by a failed comparison.
    v.spectral_radius = std::isnan(r) ? r : std::max(v.spectral_radius, r);
    if (!(r < 1)) ++v.unstable_poles;
    if (!(region.RadialGap(c.z[i]) <= 0)) ++v.outside_region;
    const ModeDamping m = SampledModeDamping(c.z[i], discrete.T);
    if (!(m.ratio >= v.least_damping_ratio)) {
      v.least_damping_ratio = m.ratio;
      v.least_damping_frequency_hz = m.frequency_hz;
    }
  }
  v.stable = v.unstable_poles == 0;
  return v;
}

}  // namespace railstab
