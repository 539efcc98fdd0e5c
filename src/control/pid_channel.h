// One digital PID channel (spec/linear-bogie.md §4), sampled at T:
//
//   I_k = I_{k-1} + T e_k                       (I_0 = T e_0)
//   D_k = (T_f D_{k-1} + e_k - e_{k-1}) / (T_f + T)   (D_0 = 0)
//   out_k = kp e_k + ki I_k + kd D_k
//
// PidChannel is the run-time form; DiscretePid the same law as a discrete
// state-space (states [I, e_prev, D], only those the gains need) for the
// closed-loop eigenvalues.
#pragma once

#include <Eigen/Dense>

#include "control/controller_config.h"

namespace railstab {

class PidChannel {
 public:
  PidChannel(const PidGains& gains, double sample_time, double filter_time)
      : g_(gains), T_(sample_time), Tf_(filter_time) {}

  double Update(double e) {
    if (first_) {
      integral_ = T_ * e;
      derivative_ = 0;
      first_ = false;
    } else {
      integral_ += T_ * e;
      derivative_ = (Tf_ * derivative_ + e - previous_) / (Tf_ + T_);
    }
    previous_ = e;
    return g_.kp * e + g_.ki * integral_ + g_.kd * derivative_;
  }

 private:
  PidGains g_;
  double T_, Tf_;
  double integral_ = 0, derivative_ = 0, previous_ = 0;
  bool first_ = true;
};

// c_k = Ac c_{k-1} + Bc e_k,  out_k = Cc c_{k-1} + Dc e_k.
// Equal to PidChannel from rest (e_{-1} = 0, as every run starts at rest).
struct DiscretePid {
  Eigen::MatrixXd Ac, Bc, Cc, Dc;  // Dc is 1 x 1
  int integrators = 0;             // 1 when ki != 0 (a pole at z = 1)

  DiscretePid(const PidGains& gains, double sample_time, double filter_time);
  int states() const { return static_cast<int>(Ac.rows()); }
};

}  // namespace railstab
