#include "control/controller_config.h"

#include "control/loop_limits.h"
#include "core/validate.h"

namespace railstab {

namespace {
void ValidateGains(std::string_view prefix, const PidGains& g) {
  RequireInRange(JoinField(prefix, "kp"), g.kp, -kMaxGain, kMaxGain);
  RequireInRange(JoinField(prefix, "ki"), g.ki, -kMaxGain, kMaxGain);
  RequireInRange(JoinField(prefix, "kd"), g.kd, -kMaxGain, kMaxGain);
}
}  // namespace

void ControllerConfig::Validate(std::string_view prefix) const {
  ValidateGains(JoinField(prefix, "lateral"), lateral);
  if (!shared_gains) ValidateGains(JoinField(prefix, "yaw"), yaw);
  RequireInRange(JoinField(prefix, "measurement_scale_y"), measurement_scale_y, kMinScale,
                 kMaxScale);
  RequireInRange(JoinField(prefix, "measurement_scale_psi"), measurement_scale_psi, kMinScale,
                 kMaxScale);
  RequireInRange(JoinField(prefix, "derivative_filter_time"), derivative_filter_time, 0, 10);
  RequireInRange(JoinField(prefix, "delay"), delay, 0, 10);
}

void ActuatorConfig::Validate(std::string_view prefix) const {
  if (model == ActuatorModel::kIdeal) return;
  RequirePositive(JoinField(prefix, "moving_mass"), moving_mass);
  RequirePositive(JoinField(prefix, "natural_frequency_hz"), natural_frequency_hz);
  RequireInRange(JoinField(prefix, "damping_ratio"), damping_ratio, 0, 100);
  switch (inner_loop) {
    case InnerLoop::kDirect:
      RequireInRange(JoinField(prefix, "force_feedback_gain"), force_feedback_gain, 0, kMaxGain);
      break;
    case InnerLoop::kIntegral:
      RequireInRange(JoinField(prefix, "integral_gain"), integral_gain, 0, kMaxGain);
      break;
    case InnerLoop::kPhaseLag:
      RequireInRange(JoinField(prefix, "phase_lag_gain"), phase_lag_gain, 0, kMaxGain);
      RequireInRange(JoinField(prefix, "phase_lag_omega1"), phase_lag_omega1, 0, 1e6);
      break;
  }
  RequirePositive(JoinField(prefix, "stroke_limit"), stroke_limit);
  RequirePositive(JoinField(prefix, "coil_force_limit"), coil_force_limit);
}

}  // namespace railstab
