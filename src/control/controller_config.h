// Digital PID control of the frame's lateral displacement and yaw
// (docs/model.md), and the actuator path that turns its commands
// into forces on the frame (§5).
//
// Sign convention: the error is e = -y_f * measurement_scale_y (lateral) and
// e = -psi_f * measurement_scale_psi (yaw), so positive gains restore. With the
// default scales (1000: mm and mrad) the paper's Table 1 gains are entered as
// printed: kp in N/mm, ki in N/(mm s), kd in N s/mm (N m/mrad ... for yaw).
#pragma once

#include <string_view>

namespace railstab {

struct PidGains {
  double kp = 0;  // N per scaled unit
  double ki = 0;  // N per scaled unit per s
  double kd = 0;  // N s per scaled unit
};

struct ControllerConfig {
  bool shared_gains = true;   // the paper: one (kp, ki, kd) for both channels
  PidGains lateral;           // also used for yaw when shared_gains
  PidGains yaw;
  double measurement_scale_y = 1000;    // 1/m -> error in mm
  double measurement_scale_psi = 1000;  // 1/rad -> error in mrad
  double derivative_filter_time = 0;    // T_f, s (0: pure backward difference)
  double delay = 0.03;                  // whole loop delay tau, s

  const PidGains& yaw_gains() const { return shared_gains ? lateral : yaw; }
  // Throws InvalidArgument naming the field under `prefix` ("controller").
  void Validate(std::string_view prefix) const;
};

enum class ActuatorModel { kIdeal, kInertial };

// The inner force loop of an inertial actuator (paper §3.2):
// F_a = -H(s) (F_c - F_t) with
//   kDirect:   H = h_f                  (the paper's choice, eq. 8)
//   kIntegral: H = h_if / s
//   kPhaseLag: H = h_pl (s + omega_1) / s
enum class InnerLoop { kDirect, kIntegral, kPhaseLag };

// Inertial actuator (paper eqs. 3-8): a moving mass on a spring and damper,
// driven by a coil force, with an inner force loop around it.
struct ActuatorConfig {
  ActuatorModel model = ActuatorModel::kIdeal;
  double moving_mass = 50;           // m_p, kg
  double natural_frequency_hz = 3;   // f_p, Hz
  double damping_ratio = 0.2;        // xi_p, -
  InnerLoop inner_loop = InnerLoop::kDirect;
  double force_feedback_gain = 10;   // h_f, - (kDirect)
  double integral_gain = 100;        // h_if, 1/s (kIntegral)
  double phase_lag_gain = 10;        // h_pl, - (kPhaseLag)
  double phase_lag_omega1 = 20;      // omega_1, rad/s (kPhaseLag)
  double stroke_limit = 0.025;       // |z| limit, m (reported, not enforced)
  double coil_force_limit = 3000;    // |F_a| limit, N (reported, not enforced)

  // Throws InvalidArgument naming the field under `prefix` ("actuator").
  void Validate(std::string_view prefix) const;
};

}  // namespace railstab
