#include "control/sampled_controller.h"

namespace railstab {

SampledController::SampledController(const ControllerConfig& c, double sample_time)
    : lateral_(c.lateral),
      yaw_(c.yaw_gains()),
      error_gain_(-c.measurement_scale_y, -c.measurement_scale_psi),
      T_(sample_time),
      Tf_(c.derivative_filter_time) {}

ControllerStateSpace SampledController::StateSpace() const {
  const DiscretePid lat(lateral_, T_, Tf_);
  const DiscretePid yaw(yaw_, T_, Tf_);
  const int nl = lat.states(), ny = yaw.states(), nc = nl + ny;
  ControllerStateSpace ss;
  ss.A = Eigen::MatrixXd::Zero(nc, nc);
  ss.B = Eigen::MatrixXd::Zero(nc, 2);
  ss.C = Eigen::MatrixXd::Zero(2, nc);
  ss.D = Eigen::MatrixXd::Zero(2, 2);
  ss.A.block(0, 0, nl, nl) = lat.Ac;
  ss.A.block(nl, nl, ny, ny) = yaw.Ac;
  ss.B.block(0, 0, nl, 1) = lat.Bc * error_gain_(0);
  ss.B.block(nl, 1, ny, 1) = yaw.Bc * error_gain_(1);
  ss.C.block(0, 0, 1, nl) = lat.Cc;
  ss.C.block(1, nl, 1, ny) = yaw.Cc;
  ss.D(0, 0) = lat.Dc(0, 0) * error_gain_(0);
  ss.D(1, 1) = yaw.Dc(0, 0) * error_gain_(1);
  ss.integrators = lat.integrators + yaw.integrators;
  return ss;
}

Eigen::Vector2cd SampledController::ContinuousResponse(std::complex<double> s) const {
  return {ContinuousPid(lateral_, Tf_, s) * error_gain_(0),
          ContinuousPid(yaw_, Tf_, s) * error_gain_(1)};
}

}  // namespace railstab
