// The actuator path of one bogie: how commanded forces F_c become forces F_t
// on the frame (docs/model.md, "Actuators"), as a continuous linear block.
//
// IDEAL: F_t = F_c, no states.
// INERTIAL (paper eqs. 3-8): each actuator is a moving mass m_p on a spring
// k_p = m_p w_p^2 and damper c_p = 2 xi_p m_p w_p, driven by a coil force F_a,
// mounted on the frame; z is the mass's displacement relative to its mount
// (positive as y_f), a_m the mount's lateral acceleration:
//
//   m_p (z'' + a_m) + c_p z' + k_p z = F_a
//   F_t = c_p z' + k_p z - F_a          (= -m_p (z'' + a_m), force on the frame)
//   F_a = -H(s) (F_c - F_t),  H(s) = h_d + h_i / s
//
// with (h_d, h_i) = (h_f, 0) for direct force feedback, (0, h_if) for the
// integral loop and (h_pl, h_pl omega_1) for the phase-lag loop
// h_pl (s + omega_1) / s. With x_i the integral of F_c - F_t, solving the
// loop for F_t gives
//
//   F_t = (k_p z + c_p z' + h_d F_c + h_i x_i) / (1 + h_d)
//   z'' = -F_t / m_p - a_m,   x_i' = F_c - F_t,   F_a = k_p z + c_p z' - F_t.
//
// F_t does not depend on a_m, so the block couples to the frame without an
// algebraic loop. With a blocked base (a_m = 0) F_t / F_c is
//   h_f s^2 / ((1 + h_f) s^2 + 2 xi_p w_p s + w_p^2)                 direct
//   h_if s / (s^2 + (2 xi_p w_p + h_if) s + w_p^2)                   integral
//   h_pl s (s + omega_1) / ((1 + h_pl) s^2 + (2 xi_p w_p + h_pl omega_1) s + w_p^2)
// With an integral term the block has one mode at s = 0 per actuator (the
// mass may rest at any offset that x_i balances): a structural mode that the
// frame never feels, excluded from stability verdicts and shown in the stroke.
//
// States of `count` actuators: [z_1..z_n, z'_1..z'_n, x_i,1..x_i,n] (x_i only
// with an integral term). Inputs [F_c (count), a_m (count)].
#pragma once

#include <Eigen/Dense>

#include "control/controller_config.h"

namespace railstab {

struct ActuatorPath {
  int count = 2;       // actuators
  bool ideal = true;   // F_t = F_c, no states
  int integrators = 0; // structural modes at s = 0 (one per actuator with h_i != 0)
  double moving_mass = 0;
  // x' = A x + B [F_c; a_m];  F_t = C_f x + D_f F_c;  F_a = C_a x + D_a F_c;  z = C_z x
  Eigen::MatrixXd A, B;
  Eigen::MatrixXd C_f, D_f, C_a, D_a, C_z;
  int states() const { return static_cast<int>(A.rows()); }
  // Column blocks of B.
  Eigen::MatrixXd B_command() const { return B.leftCols(count); }
  Eigen::MatrixXd B_mount() const { return B.rightCols(count); }
};

ActuatorPath MakeActuatorPath(const ActuatorConfig& config, int count = 2);

// The blocked-base transfer F_t / F_c at s of one actuator of the path, from
// its state space (the closed forms in the header are the test of it).
std::complex<double> BlockedForceResponse(const ActuatorPath& path, std::complex<double> s);

}  // namespace railstab
