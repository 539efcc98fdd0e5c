// The loop delay between the controller and the actuators (docs/model.md,
// "Delay"): a command computed from the sample at t_j acts from t_j + tau.
// With tau = d T + delta (d whole samples, 0 <= delta < T), inside sample
// interval k the command u_{k-d-1} acts during [t_k, t_k + delta) and
// u_{k-d} during [t_k + delta, t_k + T) (the split hold; delta = 0 leaves
// u_{k-d} alone). Before any command has arrived the command is zero: every
// run starts at rest.
//
// One block, three faces:
//  - time step: DelayLine keeps the last d + 2 commands and returns the two
//    that act in the coming interval;
//  - state space: DelayLineStateSpace, the shift register of the m = d (+1
//    when split) previous commands as states of a discrete loop;
//  - frequency response: z^-d, the split as G_new + z^-1 G_old of the plant's
//    hold blocks (solve/sampled_data.h), and e^{-s tau} for the continuous
//    loop.
// Commands are pairs (front, rear), N.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

#include <Eigen/Dense>

namespace railstab {

struct DelaySplit {
  int whole = 0;         // d, samples
  double remainder = 0;  // delta, s, in [0, T)
  bool split() const { return remainder > 0; }
  // Commands the loop must remember: d, plus one while the split lasts.
  int slots() const { return whole + (split() ? 1 : 0); }
};
// Splits tau into whole samples and a remainder; a remainder within 1e-9 T
// of 0 or T counts as a whole number of samples.
DelaySplit SplitDelay(double delay, double sample_time);

// The commands that act in sample interval k.
struct ActingCommands {
  Eigen::Vector2d newer = Eigen::Vector2d::Zero();  // u_{k-d}: from t_k + delta
  Eigen::Vector2d older = Eigen::Vector2d::Zero();  // u_{k-d-1}: before t_k + delta
  // The one acting just after t_k (what an actuator sees at the sample).
  const Eigen::Vector2d& at_sample(const DelaySplit& s) const { return s.split() ? older : newer; }
};

class DelayLine {
 public:
  explicit DelayLine(DelaySplit split)
      : split_(split), ring_(static_cast<std::size_t>(split.whole) + 2, Eigen::Vector2d::Zero()) {}

  // Stores u_k, the command computed at t_k (k counts up from 0 by one),
  // and gives the commands acting in interval k.
  void Push(std::size_t k, const Eigen::Vector2d& command, ActingCommands& acting) {
    const std::size_t size = ring_.size();
    ring_[k % size] = command;
    const std::size_t d = static_cast<std::size_t>(split_.whole);
    acting.newer = k >= d ? ring_[(k - d) % size] : Eigen::Vector2d::Zero();
    acting.older = k >= d + 1 ? ring_[(k - d - 1) % size] : Eigen::Vector2d::Zero();
  }
  ActingCommands Push(std::size_t k, const Eigen::Vector2d& command) {
    ActingCommands acting;
    Push(k, command, acting);
    return acting;
  }
  const DelaySplit& split() const { return split_; }

 private:
  DelaySplit split_;
  std::vector<Eigen::Vector2d> ring_;
};

// The shift register as discrete states w_k = [u_{k-1}; ...; u_{k-m}]:
//   w_{k+1} = A w_k + B u_k,   u_{k-j} = Lag(j) [u_k; w_k]-selector.
struct DelayLineStateSpace {
  explicit DelayLineStateSpace(const DelaySplit& split);
  int states() const { return 2 * slots; }
  int slots = 0;
  Eigen::MatrixXd A;  // 2m x 2m: each slot takes the one before it
  Eigen::MatrixXd B;  // 2m x 2: u_k enters slot 1
  // Rows (2 x 2m) of w_k that hold u_{k-j}, 1 <= j <= m.
  Eigen::MatrixXd Lag(int j) const;
};

// z^-d on the unit circle at z = e^{i theta}.
std::complex<double> WholeDelayResponse(const DelaySplit& split, double theta);
// The command input of one interval at z: G_new + z^-1 G_old (z_inverse is
// z^-1, the conjugate of z on the unit circle).
Eigen::MatrixXcd SplitHoldInput(const Eigen::MatrixXcd& g_new, const Eigen::MatrixXcd& g_old,
                                std::complex<double> z_inverse);
// e^{-s tau} of the continuous loop.
std::complex<double> ContinuousDelayResponse(double delay, std::complex<double> s);

}  // namespace railstab
