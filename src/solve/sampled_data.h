// Exact discretisation of the continuous plant at the control sample time T,
// and the sampled-data closed loop with the loop delay as shift states
// (docs/model.md, "Exact time stepping"), assembled from the state-space
// faces of the loop blocks (control/).
//
// Over one interval [t_k, t_k + T] the track input is the first-order hold
// between e_k and e_{k+1}, and the command is held. With the delay
// tau = d T + delta (d whole samples, 0 <= delta < T) the command computed at
// t_j acts from t_j + tau, so inside interval k the command u_{k-d-1} acts
// during [t_k, t_k + delta) and u_{k-d} during [t_k + delta, t_k + T):
//
//   q_{k+1} = Phi q_k + H0 e_k + H1 e_{k+1} + G_new u_{k-d} + G_old u_{k-d-1}
//
// with G_old = 0 when delta = 0. All blocks come from matrix exponentials of
// augmented systems, so there is no error from a step size.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "control/controller_config.h"
#include "control/delay_line.h"
#include "solve/continuous_plant.h"

namespace railstab {

struct DiscretePlant {
  double T = 0;
  DelaySplit delay;
  Eigen::MatrixXd Phi, H0, H1, G_new, G_old;
  bool split() const { return delay.split(); }
};

DiscretePlant Discretise(const ContinuousPlant& plant, double sample_time, double delay);

// The closed loop X_{k+1} = A_cl X_k (track input off), with
// X_k = [q_k, controller states, u_{k-1} .. u_{k-m}]: the discrete plant,
// the controller's state space, the allocation and the delay line's shift
// register (control/).
struct ClosedLoop {
  Eigen::MatrixXd A;
  // Modes at z = 1 that the frame never feels and that stability verdicts
  // exclude: the PID integrators when the actuators are inertial (they pass
  // no steady force) and the actuators' own integral inner loops.
  int structural = 0;
};
ClosedLoop MakeClosedLoop(const ContinuousPlant& plant, const DiscretePlant& discrete,
                          const ControllerConfig& controller, double lever_arm);

// Eigenvalues of a real square matrix by LAPACK's dgeevx with balancing
// (permutation and scaling). A non-finite entry or a QR iteration that does
// not converge throws NumericalError naming `what`.
Eigen::VectorXcd Eigenvalues(const Eigen::MatrixXd& A, const char* what);

// Eigenvalues z of a sampled-data loop, with up to `structural` of them,
// those within 1e-6 of z = 1, flagged as structural modes (an integrator
// driving an inertial actuator: the bogie never feels it, docs/model.md).
struct ClassifiedEigenvalues {
  Eigen::VectorXcd z;
  std::vector<bool> structural;
};
ClassifiedEigenvalues ClassifyEigenvalues(const Eigen::MatrixXd& A, int structural);

struct StabilityVerdict {
  bool stable = true;
  double spectral_radius = 0;  // over non-structural modes
  int structural_modes = 0;
};
// Eigenvalues of A inside the unit circle, except up to `structural`
// eigenvalues within 1e-6 of z = 1 that are excluded as structural modes.
StabilityVerdict JudgeStability(const Eigen::MatrixXd& A, int structural);

}  // namespace railstab
