// The bogie with its actuator path as one continuous linear system
// (docs/model.md):
//
//   q' = A q + B_e e + B_v e' + B_c F_c
//   F_t = C_f q + D_f F_c      force of each actuator on the frame, N
//   F_a = C_a q + D_a F_c      coil force, N (INERTIAL only)
//   z   = C_z q                stroke, m (INERTIAL only)
//
// e = [e_1, e_2] track alignment at the wheelsets (m), F_c = [front, rear]
// commanded actuator forces (N). State order q = [x, x'] (12) for IDEAL, and
// q = [x, x', actuator states] for INERTIAL, the actuator block's states in
// its own order (control/actuator_path.h): [z_front, z_rear, z_front',
// z_rear'] (16) with direct force feedback, then the inner loops' integrals
// (18) with an integral or phase-lag loop.
//
// The bogie and the actuator block are coupled through the force on the
// frame (x'' gains Minv B F_t) and the mounts' acceleration
// a_m = B^T x'' (the y_m'' coupling, kept in full).
#pragma once

#include <Eigen/Dense>

#include "control/controller_config.h"
#include "model/linear_bogie.h"

namespace railstab {

struct ContinuousPlant {
  int n = 12;
  bool inertial = false;
  Eigen::MatrixXd A, B_e, B_v, B_c;
  Eigen::MatrixXd C_f, D_f;  // 2 x n, 2 x 2
  Eigen::MatrixXd C_a, D_a;  // coil force; zero rows for IDEAL
  Eigen::MatrixXd C_z;       // stroke; zero rows for IDEAL
  // Modes at s = 0 of the actuators' integral inner loops (one per
  // actuator): structural, the frame never feels them.
  int actuator_integrators = 0;

  // Frame lateral displacement and yaw are q(4) and q(5) in both layouts.
  static constexpr int kFrameLateral = 4;
  static constexpr int kFrameYaw = 5;
};

// IDEAL actuators: F_t = F_c, no actuator states. This is also the bare
// ("passive") bogie when F_c = 0.
ContinuousPlant MakePlant(const LinearBogie& bogie, const ActuatorConfig& actuator);

}  // namespace railstab
