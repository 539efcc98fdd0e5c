#include "control/delay_line.h"

#include <algorithm>
#include <cmath>

namespace railstab {

DelaySplit SplitDelay(double delay, double T) {
  const double samples = delay / T;
  const double nearest = std::round(samples);
  DelaySplit s;
  if (std::abs(samples - nearest) <= 1e-9 * std::max(1.0, samples)) {
    s.whole = static_cast<int>(nearest);
    s.remainder = 0;
  } else {
    s.whole = static_cast<int>(std::floor(samples));
    s.remainder = delay - s.whole * T;
  }
  return s;
}

DelayLineStateSpace::DelayLineStateSpace(const DelaySplit& split) : slots(split.slots()) {
  const int n = 2 * slots;
  A = Eigen::MatrixXd::Zero(n, n);
  B = Eigen::MatrixXd::Zero(n, 2);
  if (slots == 0) return;
  B.topRows(2).setIdentity();
  for (int j = 1; j < slots; ++j) A.block(2 * j, 2 * (j - 1), 2, 2).setIdentity();
}

Eigen::MatrixXd DelayLineStateSpace::Lag(int j) const {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(2, 2 * slots);
  s.block(0, 2 * (j - 1), 2, 2).setIdentity();
  return s;
}

std::complex<double> WholeDelayResponse(const DelaySplit& split, double theta) {
  return std::polar(1.0, -split.whole * theta);
}

Eigen::MatrixXcd SplitHoldInput(const Eigen::MatrixXcd& g_new, const Eigen::MatrixXcd& g_old,
                                std::complex<double> z_inverse) {
  return g_new + z_inverse * g_old;
}

std::complex<double> ContinuousDelayResponse(double delay, std::complex<double> s) {
  return std::exp(-s * delay);
}

}  // namespace railstab
