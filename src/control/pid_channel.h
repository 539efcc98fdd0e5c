// One digital PID channel (docs/model.md, "Control"), sampled at T:
//
//   I_k = I_{k-1} + T e_k                              (I_0 = T e_0)
//   D_k = (T_f D_{k-1} + e_k - e_{k-1}) / (T_f + T)    (D_0 = 0)
//   out_k = kp e_k + ki I_k + kd D_k
//
// The one definition of the law, with every face the loop needs:
//  - time step: PidChannel;
//  - state space: DiscretePid (states [I, e_prev, D], only those the gains
//    need), equal to PidChannel from rest;
//  - frequency response: DiscretePidTerms, the law's three terms at z, so
//    that D(z) = kp + ki T z/(z-1) + kd (z-1)/((T_f+T) z - T_f) is linear in
//    the gains (the optimiser's screens evaluate many gains per z);
//  - the continuous limit T -> 0, kp + ki/s + kd s/(T_f s + 1), which the
//    frequency-response analysis uses.
#pragma once

#include <complex>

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

// The three terms of D(z): out = kp e + ki integral e + kd derivative e.
struct DiscretePidTerms {
  std::complex<double> integral;    // T z / (z - 1); undefined at z = 1
  std::complex<double> derivative;  // (z - 1) / ((T_f + T) z - T_f)
  std::complex<double> weight;      // w = (z - 1) / z
  std::complex<double> weighted_derivative;  // w times the derivative term
  double sample_time = 0;
  DiscretePidTerms() = default;
  DiscretePidTerms(std::complex<double> z, double sample_time, double filter_time);
  std::complex<double> Response(const PidGains& g) const {
    return g.kp + g.ki * integral + g.kd * derivative;
  }
  // w D(z), which removes the integrator's pole: finite at z = 1, where it
  // is ki T.
  std::complex<double> WeightedResponse(const PidGains& g) const {
    return g.kp * weight + g.kd * weighted_derivative + g.ki * sample_time;
  }
};

// kp + ki / s + kd s / (T_f s + 1).
std::complex<double> ContinuousPid(const PidGains& gains, double filter_time,
                                   std::complex<double> s);

}  // namespace railstab
