// The sampled controller of one bogie (docs/model.md, "Control"): two PID
// channels, lateral and yaw, on the frame's measured lateral displacement
// y_f (m) and yaw psi_f (rad), sampled at T:
//
//   e_lat = -measurement_scale_y y_f,   e_yaw = -measurement_scale_psi psi_f
//   [F_y, M] = [PID_lat(e_lat), PID_yaw(e_yaw)]   (N, N m)
//
// (negative feedback: positive gains restore). With shared gains both
// channels use the lateral gains. The model is immutable; a run keeps its
// own State, so one controller serves many runs at once.
//
// Faces: Step (time), StateSpace (discrete, input [y_f, psi_f], output
// [F_y, M]), ContinuousResponse (at s, the T -> 0 limit); at z the gains
// and error_gain with DiscretePidTerms (control/pid_channel.h).
#pragma once

#include <complex>

#include <Eigen/Dense>

#include "control/controller_config.h"
#include "control/pid_channel.h"

namespace railstab {

// x_{k+1} = A x_k + B y_k, out_k = C x_k + D y_k (x the channels' states).
struct ControllerStateSpace {
  Eigen::MatrixXd A, B, C, D;
  int integrators = 0;  // channels with ki != 0
  int states() const { return static_cast<int>(A.rows()); }
};

class SampledController {
 public:
  SampledController(const ControllerConfig& config, double sample_time);

  struct State {
    PidChannel lateral, yaw;
  };
  State Start() const {
    return {PidChannel(lateral_, T_, Tf_), PidChannel(yaw_, T_, Tf_)};
  }
  // [F_y, M] from the measurement [y_f, psi_f] at this sample.
  Eigen::Vector2d Step(State& s, const Eigen::Vector2d& measurement) const {
    return {s.lateral.Update(error_gain_(0) * measurement(0)),
            s.yaw.Update(error_gain_(1) * measurement(1))};
  }

  ControllerStateSpace StateSpace() const;
  // diag entries of the transfer from [y_f, psi_f] to [F_y, M] of the
  // continuous law (at z the screens use DiscretePidTerms with error_gain).
  Eigen::Vector2cd ContinuousResponse(std::complex<double> s) const;

  const PidGains& lateral() const { return lateral_; }
  const PidGains& yaw() const { return yaw_; }
  // e = error_gain .* [y_f, psi_f]: the scales with the feedback sign.
  const Eigen::Vector2d& error_gain() const { return error_gain_; }
  double sample_time() const { return T_; }
  double filter_time() const { return Tf_; }

 private:
  PidGains lateral_, yaw_;
  Eigen::Vector2d error_gain_;
  double T_, Tf_;
};

}  // namespace railstab
