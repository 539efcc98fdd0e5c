#include "control/pid_channel.h"

#include <vector>

namespace railstab {

DiscretePid::DiscretePid(const PidGains& g, double T, double Tf) {
  // Full state [I, e_prev, D]; drop states whose gain is zero so that an
  // unused integrator does not appear as a spurious mode at z = 1.
  Eigen::Matrix3d A;
  A << 1, 0, 0,
       0, 0, 0,
       0, -1 / (Tf + T), Tf / (Tf + T);
  const Eigen::Vector3d B(T, 1, 1 / (Tf + T));
  const Eigen::RowVector3d C(g.ki, -g.kd / (Tf + T), g.kd * Tf / (Tf + T));
  const double D = g.kp + g.ki * T + g.kd / (Tf + T);

  std::vector<int> keep;
  if (g.ki != 0) keep.push_back(0);
  if (g.kd != 0) keep.push_back(1);
  if (g.kd != 0 && Tf > 0) keep.push_back(2);
  integrators = g.ki != 0 ? 1 : 0;

  const int m = static_cast<int>(keep.size());
  Ac.resize(m, m);
  Bc.resize(m, 1);
  Cc.resize(1, m);
  for (int i = 0; i < m; ++i) {
    Bc(i, 0) = B(keep[i]);
    Cc(0, i) = C(keep[i]);
    for (int j = 0; j < m; ++j) Ac(i, j) = A(keep[i], keep[j]);
  }
  Dc.resize(1, 1);
  Dc(0, 0) = D;
}

DiscretePidTerms::DiscretePidTerms(std::complex<double> z, double T, double Tf)
    : integral(T * z / (z - 1.0)),
      derivative((z - 1.0) / ((Tf + T) * z - Tf)),
      weight((z - 1.0) / z),
      weighted_derivative(weight * derivative),
      sample_time(T) {}

std::complex<double> ContinuousPid(const PidGains& g, double filter_time,
                                   std::complex<double> s) {
  return g.kp + g.ki / s + g.kd * s / (filter_time * s + 1.0);
}

}  // namespace railstab
