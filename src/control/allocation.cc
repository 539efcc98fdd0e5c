#include "control/allocation.h"

namespace railstab {

Eigen::Matrix2d AllocationMatrix(double lm) {
  Eigen::Matrix2d a;
  a << 0.5, 0.5 / lm,
       0.5, -0.5 / lm;
  return a;
}

}  // namespace railstab
