#include "solve/sampled_data.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

#include "control/pid_channel.h"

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

namespace {

// Phi(tau) and Gamma(tau) = int_0^tau e^{A s} ds B_c from one exponential.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> HoldBlocks(const ContinuousPlant& p, double tau) {
  const int n = p.n;
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 2, n + 2);
  aug.topLeftCorner(n, n) = p.A * tau;
  aug.topRightCorner(n, 2) = p.B_c * tau;
  const Eigen::MatrixXd e = aug.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, 2)};
}

}  // namespace

DiscretePlant Discretise(const ContinuousPlant& p, double T, double delay) {
  const int n = p.n;
  DiscretePlant d;
  d.T = T;
  d.delay = SplitDelay(delay, T);

  // Augmented state [q, e, e', u]: e' constant over the interval (first-order
  // hold of e), u held.
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 6, n + 6);
  aug.block(0, 0, n, n) = p.A;
  aug.block(0, n, n, 2) = p.B_e;
  aug.block(0, n + 2, n, 2) = p.B_v;
  aug.block(0, n + 4, n, 2) = p.B_c;
  aug.block(n, n + 2, 2, 2).setIdentity();
  const Eigen::MatrixXd e = (aug * T).exp();
  d.Phi = e.block(0, 0, n, n);
  const Eigen::MatrixXd Pe = e.block(0, n, n, 2);
  const Eigen::MatrixXd Pv = e.block(0, n + 2, n, 2);
  // e'_k = (e_{k+1} - e_k) / T
  d.H0 = Pe - Pv / T;
  d.H1 = Pv / T;
  if (!d.split()) {
    d.G_new = e.block(0, n + 4, n, 2);
    d.G_old = Eigen::MatrixXd::Zero(n, 2);
  } else {
    const double delta = d.delay.remainder;
    const auto [phi_rest, gamma_rest] = HoldBlocks(p, T - delta);
    const Eigen::MatrixXd gamma_first = HoldBlocks(p, delta).second;
    d.G_new = gamma_rest;
    d.G_old = phi_rest * gamma_first;
  }
  return d;
}

Eigen::Matrix2d AllocationMatrix(double lm) {
  Eigen::Matrix2d a;
  a << 0.5, 0.5 / lm,
       0.5, -0.5 / lm;
  return a;
}

ClosedLoop MakeClosedLoop(const ContinuousPlant& p, const DiscretePlant& d,
                          const ControllerConfig& c, double lever_arm) {
  const int n = p.n;
  const DiscretePid lat(c.lateral, d.T, c.derivative_filter_time);
  const DiscretePid yaw(c.yaw_gains(), d.T, c.derivative_filter_time);
  const int nl = lat.states(), ny = yaw.states(), nc = nl + ny;
  const int m = d.delay.whole + (d.split() ? 1 : 0);  // commands kept in the line
  const int N = n + nc + 2 * m;

  // e_k = E q_k
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(2, n);
  E(0, ContinuousPlant::kFrameLateral) = -c.measurement_scale_y;
  E(1, ContinuousPlant::kFrameYaw) = -c.measurement_scale_psi;

  // out_k = Cc c_{k-1} + Dc e_k (block diagonal over the two channels)
  Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(nc, nc), Bc = Eigen::MatrixXd::Zero(nc, 2);
  Eigen::MatrixXd Cc = Eigen::MatrixXd::Zero(2, nc), Dc = Eigen::MatrixXd::Zero(2, 2);
  Ac.block(0, 0, nl, nl) = lat.Ac;
  Ac.block(nl, nl, ny, ny) = yaw.Ac;
  Bc.block(0, 0, nl, 1) = lat.Bc;
  Bc.block(nl, 1, ny, 1) = yaw.Bc;
  Cc.block(0, 0, 1, nl) = lat.Cc;
  Cc.block(1, nl, 1, ny) = yaw.Cc;
  Dc(0, 0) = lat.Dc(0, 0);
  Dc(1, 1) = yaw.Dc(0, 0);

  // u_k = U X_k
  const Eigen::Matrix2d alloc = AllocationMatrix(lever_arm);
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(2, N);
  U.block(0, 0, 2, n) = alloc * Dc * E;
  U.block(0, n, 2, nc) = alloc * Cc;

  // u_{k-j} as a row block of X_k: j = 0 is U, j >= 1 is delay-line slot j.
  auto command = [&](int j) -> Eigen::MatrixXd {
    if (j == 0) return U;
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(2, N);
    s.block(0, n + nc + 2 * (j - 1), 2, 2).setIdentity();
    return s;
  };

  ClosedLoop cl;
  cl.integrating_channels = lat.integrators + yaw.integrators;
  cl.A = Eigen::MatrixXd::Zero(N, N);
  cl.A.block(0, 0, n, n) = d.Phi;
  cl.A.topRows(n) += d.G_new * command(d.delay.whole);
  if (d.split()) cl.A.topRows(n) += d.G_old * command(d.delay.whole + 1);
  cl.A.block(n, 0, nc, n) = Bc * E;
  cl.A.block(n, n, nc, nc) = Ac;
  if (m > 0) {
    cl.A.block(n + nc, 0, 2, N) = U;
    for (int j = 1; j < m; ++j) {
      cl.A.block(n + nc + 2 * j, n + nc + 2 * (j - 1), 2, 2).setIdentity();
    }
  }
  return cl;
}

Eigen::MatrixXd BalanceMatrix(Eigen::MatrixXd A) {
  const Eigen::Index n = A.rows();
  for (bool converged = false; !converged;) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = A.col(i).cwiseAbs().sum() - std::abs(A(i, i));
      const double r = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
      if (c == 0 || r == 0) continue;
      double f = 1, cs = c, rs = r;
      while (cs < rs / 2) {
        cs *= 2;
        rs /= 2;
        f *= 2;
      }
      while (cs >= rs * 2) {
        cs /= 2;
        rs *= 2;
        f /= 2;
      }
      if (cs + rs < 0.95 * (c + r)) {
        converged = false;
        A.col(i) *= f;
        A.row(i) /= f;
      }
    }
  }
  return A;
}

ClassifiedEigenvalues ClassifyEigenvalues(const Eigen::MatrixXd& A, int structural) {
  // The closed loop mixes states in m and rad with delay-line states in N:
  // its entries span about 1e-10 to 5e7, and Eigen's solver does not balance.
  // Unbalanced, about 15 % of random PID candidates on the paper case got the
  // wrong verdict (checked against balanced long-double eigenvalues).
  Eigen::EigenSolver<Eigen::MatrixXd> solver(BalanceMatrix(A), /*computeEigenvectors=*/false);
  ClassifiedEigenvalues c;
  c.z = solver.eigenvalues();
  const int n = static_cast<int>(c.z.size());
  c.structural.assign(n, false);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::abs(c.z[a] - 1.0) < std::abs(c.z[b] - 1.0);
  });
  for (int i = 0; i < structural && i < n; ++i) {
    if (std::abs(c.z[order[i]] - 1.0) < 1e-6) c.structural[order[i]] = true;
  }
  return c;
}

StabilityVerdict JudgeStability(const Eigen::MatrixXd& A, int structural) {
  const ClassifiedEigenvalues c = ClassifyEigenvalues(A, structural);
  StabilityVerdict v;
  for (int i = 0; i < c.z.size(); ++i) {
    if (c.structural[i]) {
      ++v.structural_modes;
    } else {
      v.spectral_radius = std::max(v.spectral_radius, std::abs(c.z[i]));
    }
  }
  v.stable = v.spectral_radius < 1.0;
  return v;
}

}  // namespace railstab
