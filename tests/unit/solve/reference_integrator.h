// An independent reference for the sampled-data runs: the bogie's second-
// order equations (and the inertial actuators in the paper's own form, eqs.
// 3-8) integrated by SUNDIALS CVODE at tight tolerance between control
// instants, with a PID and delay line written out here from docs/model.md.
#pragma once

#include <optional>
#include <vector>

#include "control/controller_config.h"
#include "model/linear_bogie.h"

namespace railstab::testing {

struct ReferenceRun {
  std::vector<double> y_f, psi_f, F_front;  // at t_k, k = 0..N
};

// track1/track2: alignment at the wheelsets at t_k (first-order hold between).
ReferenceRun IntegrateWithCvode(const LinearBogie& bogie, const ActuatorConfig& actuator,
                                const std::optional<ControllerConfig>& controller,
                                double sample_time, std::size_t steps,
                                const std::vector<double>& track1,
                                const std::vector<double>& track2);

}  // namespace railstab::testing
