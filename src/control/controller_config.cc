#include "control/controller_config.h"

#include "core/validate.h"

namespace railstab {

namespace {
void ValidateGains(std::string_view prefix, const PidGains& g) {
  RequireFinite(JoinField(prefix, "kp"), g.kp);
  RequireFinite(JoinField(prefix, "ki"), g.ki);
  RequireFinite(JoinField(prefix, "kd"), g.kd);
}
}  // namespace

void ControllerConfig::Validate(std::string_view prefix) const {
  ValidateGains(JoinField(prefix, "lateral"), lateral);
  if (!shared_gains) ValidateGains(JoinField(prefix, "yaw"), yaw);
  RequirePositive(JoinField(prefix, "measurement_scale_y"), measurement_scale_y);
  RequirePositive(JoinField(prefix, "measurement_scale_psi"), measurement_scale_psi);
  RequireNonNegative(JoinField(prefix, "derivative_filter_time"), derivative_filter_time);
  RequireInRange(JoinField(prefix, "delay"), delay, 0, 10);
}

void ActuatorConfig::Validate(std::string_view prefix) const {
  if (model == ActuatorModel::kIdeal) return;
  RequirePositive(JoinField(prefix, "moving_mass"), moving_mass);
  RequirePositive(JoinField(prefix, "natural_frequency_hz"), natural_frequency_hz);
  RequireNonNegative(JoinField(prefix, "damping_ratio"), damping_ratio);
  RequireNonNegative(JoinField(prefix, "force_feedback_gain"), force_feedback_gain);
  RequirePositive(JoinField(prefix, "stroke_limit"), stroke_limit);
  RequirePositive(JoinField(prefix, "coil_force_limit"), coil_force_limit);
}

}  // namespace railstab
