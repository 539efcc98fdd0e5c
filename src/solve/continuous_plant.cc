#include "solve/continuous_plant.h"

#include "control/actuator_path.h"

namespace railstab {

ContinuousPlant MakePlant(const LinearBogie& bogie, const ActuatorConfig& actuator) {
  const Matrix6 Minv = bogie.M().diagonal().cwiseInverse().asDiagonal();
  const ActuatorPath path = MakeActuatorPath(actuator, 2);
  ContinuousPlant p;
  p.inertial = !path.ideal;
  const int na = path.states();
  p.n = 12 + na;
  p.actuator_integrators = path.integrators;
  const int n = p.n;
  p.A = Eigen::MatrixXd::Zero(n, n);
  p.B_e = Eigen::MatrixXd::Zero(n, 2);
  p.B_v = Eigen::MatrixXd::Zero(n, 2);
  p.B_c = Eigen::MatrixXd::Zero(n, 2);
  p.C_f = Eigen::MatrixXd::Zero(2, n);
  p.D_f = path.D_f;
  p.C_a = Eigen::MatrixXd::Zero(2, n);
  p.D_a = path.D_a;
  p.C_z = Eigen::MatrixXd::Zero(2, n);

  // Rows of x'' = Minv (-K x - C x' + E_d e + E_v e' + B F_t).
  p.A.block<6, 6>(0, 6).setIdentity();
  p.A.block<6, 6>(6, 0) = -Minv * bogie.K();
  p.A.block<6, 6>(6, 6) = -Minv * bogie.C();
  p.B_e.block<6, 2>(6, 0) = Minv * bogie.E_d();
  p.B_v.block<6, 2>(6, 0) = Minv * bogie.E_v();
  const Eigen::Matrix<double, 6, 2> MinvB = Minv * bogie.B();
  if (path.ideal) {
    p.B_c.block<6, 2>(6, 0) = MinvB;
    return p;
  }

  p.C_f.rightCols(na) = path.C_f;
  p.C_a.rightCols(na) = path.C_a;
  p.C_z.rightCols(na) = path.C_z;
  // Frame accelerations gain Minv B F_t.
  p.A.block(6, 0, 6, n) += MinvB * p.C_f;
  p.B_c.block<6, 2>(6, 0) = MinvB * p.D_f;
  // The actuators, driven by F_c and by their mounts' acceleration B^T x''.
  const Eigen::Matrix<double, 2, 6> Bt = bogie.B().transpose();
  const Eigen::MatrixXd Bm = path.B_mount();
  p.A.block(12, 12, na, na) = path.A;
  p.A.block(12, 0, na, n) += Bm * (Bt * p.A.block(6, 0, 6, n));
  p.B_e.bottomRows(na) = Bm * (Bt * p.B_e.block<6, 2>(6, 0));
  p.B_v.bottomRows(na) = Bm * (Bt * p.B_v.block<6, 2>(6, 0));
  p.B_c.bottomRows(na) = path.B_command() + Bm * (Bt * p.B_c.block<6, 2>(6, 0));
  return p;
}

}  // namespace railstab
