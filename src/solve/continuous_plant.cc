#include "solve/continuous_plant.h"

#include <numbers>

namespace railstab {

ContinuousPlant MakePlant(const LinearBogie& bogie, const ActuatorConfig& actuator) {
  const Matrix6 Minv = bogie.M().diagonal().cwiseInverse().asDiagonal();
  ContinuousPlant p;
  p.inertial = actuator.model == ActuatorModel::kInertial;
  p.n = p.inertial ? 16 : 12;
  const int n = p.n;
  p.A = Eigen::MatrixXd::Zero(n, n);
  p.B_e = Eigen::MatrixXd::Zero(n, 2);
  p.B_v = Eigen::MatrixXd::Zero(n, 2);
  p.B_c = Eigen::MatrixXd::Zero(n, 2);
  p.C_f = Eigen::MatrixXd::Zero(2, n);
  p.D_f = Eigen::MatrixXd::Zero(2, 2);
  p.C_a = Eigen::MatrixXd::Zero(2, n);
  p.D_a = Eigen::MatrixXd::Zero(2, 2);
  p.C_z = Eigen::MatrixXd::Zero(2, n);

  // Rows of x'' = Minv (-K x - C x' + E_d e + E_v e' + B F_t).
  p.A.block<6, 6>(0, 6).setIdentity();
  p.A.block<6, 6>(6, 0) = -Minv * bogie.K();
  p.A.block<6, 6>(6, 6) = -Minv * bogie.C();
  p.B_e.block<6, 2>(6, 0) = Minv * bogie.E_d();
  p.B_v.block<6, 2>(6, 0) = Minv * bogie.E_v();

  if (!p.inertial) {
    p.B_c.block<6, 2>(6, 0) = Minv * bogie.B();
    p.D_f.setIdentity();
    return p;
  }

  const double wp = 2 * std::numbers::pi * actuator.natural_frequency_hz;
  const double mp = actuator.moving_mass;
  const double kp = mp * wp * wp;
  const double cp = 2 * actuator.damping_ratio * mp * wp;
  const double hf = actuator.force_feedback_gain;
  // F_t = (k_p z + c_p z' + h_f F_c) / (1 + h_f)
  Eigen::MatrixXd Ft_q = Eigen::MatrixXd::Zero(2, n);
  for (int j = 0; j < 2; ++j) {
    Ft_q(j, 12 + j) = kp / (1 + hf);
    Ft_q(j, 14 + j) = cp / (1 + hf);
  }
  const Eigen::Matrix2d Ft_c = Eigen::Matrix2d::Identity() * (hf / (1 + hf));
  p.C_f = Ft_q;
  p.D_f = Ft_c;
  // F_a = h_f (k_p z + c_p z' - F_c) / (1 + h_f) = F_t_spring-part * h_f - ...
  for (int j = 0; j < 2; ++j) {
    p.C_a(j, 12 + j) = hf * kp / (1 + hf);
    p.C_a(j, 14 + j) = hf * cp / (1 + hf);
    p.D_a(j, j) = -hf / (1 + hf);
    p.C_z(j, 12 + j) = 1;
  }

  // Frame accelerations gain Minv B F_t.
  const Eigen::Matrix<double, 6, 2> MinvB = Minv * bogie.B();
  p.A.block(6, 0, 6, n) += MinvB * Ft_q;
  p.B_c.block<6, 2>(6, 0) = MinvB * Ft_c;
  p.A.block<2, 2>(12, 14).setIdentity();
  // z'' = -F_t / m_p - y_m'', y_m'' = B^T x'' (the mount's acceleration).
  const Eigen::Matrix<double, 2, 6> Bt = bogie.B().transpose();
  p.A.block(14, 0, 2, n) = -Ft_q / mp - Bt * p.A.block(6, 0, 6, n);
  p.B_e.block<2, 2>(14, 0) = -Bt * p.B_e.block<6, 2>(6, 0);
  p.B_v.block<2, 2>(14, 0) = -Bt * p.B_v.block<6, 2>(6, 0);
  p.B_c.block<2, 2>(14, 0) = -Ft_c / mp - Bt * p.B_c.block<6, 2>(6, 0);
  return p;
}

}  // namespace railstab
