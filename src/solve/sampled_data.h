// Exact discretisation of the continuous plant at the control sample time T,
// and the sampled-data closed loop with the loop delay as shift states
// (spec/linear-bogie.md §4, §6).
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
#include "solve/continuous_plant.h"

namespace railstab {

struct DelaySplit {
  int whole = 0;       // d, samples
  double remainder = 0;  // delta, s, in [0, T)
};
// Splits tau into whole samples and a remainder; a remainder within 1e-9 T
// of 0 or T counts as a whole number of samples.
DelaySplit SplitDelay(double delay, double sample_time);

struct DiscretePlant {
  double T = 0;
  DelaySplit delay;
  Eigen::MatrixXd Phi, H0, H1, G_new, G_old;
  bool split() const { return delay.remainder > 0; }
};

DiscretePlant Discretise(const ContinuousPlant& plant, double sample_time, double delay);

// The closed loop X_{k+1} = A_cl X_k (track input off), with
// X_k = [q_k, controller states, u_{k-1} .. u_{k-m}].
struct ClosedLoop {
  Eigen::MatrixXd A;
  int integrating_channels = 0;  // PID channels with ki != 0
};
ClosedLoop MakeClosedLoop(const ContinuousPlant& plant, const DiscretePlant& discrete,
                          const ControllerConfig& controller, double lever_arm);

// Allocation of the lateral force F_y and yaw moment M to the two actuators:
//   F_front = F_y / 2 + M / (2 l_m),  F_rear = F_y / 2 - M / (2 l_m).
Eigen::Matrix2d AllocationMatrix(double lever_arm);

// D^-1 A D with D a power-of-two diagonal that equalises row and column norms
// (Parlett-Reinsch balancing; exact, since the scaling is by powers of two).
Eigen::MatrixXd BalanceMatrix(Eigen::MatrixXd A);

// Eigenvalues z of a sampled-data loop, computed on the balanced matrix, with
// up to `structural` of them, those
// within 1e-6 of z = 1, flagged as structural modes (an integrator driving an
// inertial actuator: the bogie never feels it, spec §6).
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
