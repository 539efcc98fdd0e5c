#include "control/actuator_path.h"

#include <complex>
#include <numbers>

namespace railstab {

ActuatorPath MakeActuatorPath(const ActuatorConfig& a, int count) {
  ActuatorPath p;
  p.count = count;
  p.ideal = a.model == ActuatorModel::kIdeal;
  if (p.ideal) {
    p.A.resize(0, 0);
    p.B.resize(0, 2 * count);
    p.C_f.resize(count, 0);
    p.C_a.resize(count, 0);
    p.C_z.resize(count, 0);
    p.D_f = Eigen::MatrixXd::Identity(count, count);
    p.D_a = Eigen::MatrixXd::Zero(count, count);
    return p;
  }
  double hd = 0, hi = 0;
  switch (a.inner_loop) {
    case InnerLoop::kDirect:
      hd = a.force_feedback_gain;
      break;
    case InnerLoop::kIntegral:
      hi = a.integral_gain;
      break;
    case InnerLoop::kPhaseLag:
      hd = a.phase_lag_gain;
      hi = a.phase_lag_gain * a.phase_lag_omega1;
      break;
  }
  const int c = count;
  p.integrators = hi != 0 ? c : 0;
  const int n = 2 * c + p.integrators;
  const double wp = 2 * std::numbers::pi * a.natural_frequency_hz;
  const double mp = a.moving_mass;
  const double kp = mp * wp * wp;
  const double cp = 2 * a.damping_ratio * mp * wp;
  p.moving_mass = mp;
  p.A = Eigen::MatrixXd::Zero(n, n);
  p.B = Eigen::MatrixXd::Zero(n, 2 * c);
  p.C_f = Eigen::MatrixXd::Zero(c, n);
  p.C_a = Eigen::MatrixXd::Zero(c, n);
  p.C_z = Eigen::MatrixXd::Zero(c, n);
  p.D_f = Eigen::MatrixXd::Identity(c, c) * (hd / (1 + hd));
  p.D_a = Eigen::MatrixXd::Identity(c, c) * (-hd / (1 + hd));
  for (int j = 0; j < c; ++j) {
    p.C_f(j, j) = kp / (1 + hd);
    p.C_f(j, c + j) = cp / (1 + hd);
    p.C_a(j, j) = hd * kp / (1 + hd);
    p.C_a(j, c + j) = hd * cp / (1 + hd);
    p.C_z(j, j) = 1;
    if (p.integrators > 0) {
      p.C_f(j, 2 * c + j) = hi / (1 + hd);
      p.C_a(j, 2 * c + j) = -hi / (1 + hd);
    }
  }
  // z' = v;  v' = -F_t / m_p - a_m;  x_i' = F_c - F_t.
  p.A.block(0, c, c, c).setIdentity();
  p.A.block(c, 0, c, n) = -p.C_f / mp;
  p.B.block(c, 0, c, c) = -p.D_f / mp;
  p.B.block(c, c, c, c) = -Eigen::MatrixXd::Identity(c, c);
  if (p.integrators > 0) {
    p.A.block(2 * c, 0, c, n) = -p.C_f;
    p.B.block(2 * c, 0, c, c) = Eigen::MatrixXd::Identity(c, c) - p.D_f;
  }
  return p;
}

std::complex<double> BlockedForceResponse(const ActuatorPath& p, std::complex<double> s) {
  if (p.ideal) return 1.0;
  using Complex = std::complex<double>;
  const int n = p.states();
  const Eigen::MatrixXcd lhs = s * Eigen::MatrixXcd::Identity(n, n) - p.A.cast<Complex>();
  const Eigen::VectorXcd x = lhs.partialPivLu().solve(p.B.col(0).cast<Complex>());
  return (p.C_f.row(0).cast<Complex>() * x)(0) + p.D_f(0, 0);
}

}  // namespace railstab
