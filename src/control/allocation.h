// Allocation of the controller's outputs to the two actuators on the end
// beams (docs/model.md, "Control"): a total lateral force F_y (N) and a yaw
// moment M (N m) become the commanded forces of the front actuator at +l_m
// and the rear one at -l_m,
//
//   F_front = F_y / 2 + M / (2 l_m),   F_rear = F_y / 2 - M / (2 l_m),
//
// so that the pair produces exactly F_y and M on the frame. It is a static
// gain: its time step and its state-space form are the same matrix.
#pragma once

#include <Eigen/Dense>

namespace railstab {

// [F_front, F_rear]^T = AllocationMatrix(l_m) [F_y, M]^T; l_m > 0 in m.
Eigen::Matrix2d AllocationMatrix(double lever_arm);

}  // namespace railstab
