#include "solve/sampled_data.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>
#include <lapacke.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "control/allocation.h"
#include "control/sampled_controller.h"
#include "core/errors.h"

namespace railstab {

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
  if (!e.allFinite()) {
    throw NumericalError(fmt::format(
        "the plant's discretisation at sample_time {} s is not finite (parameters too large "
        "for double precision)",
        T));
  }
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

ClosedLoop MakeClosedLoop(const ContinuousPlant& p, const DiscretePlant& d,
                          const ControllerConfig& c, double lever_arm) {
  const int n = p.n;
  const ControllerStateSpace ctrl = SampledController(c, d.T).StateSpace();
  const DelayLineStateSpace line(d.delay);
  const int nc = ctrl.states(), nw = line.states();
  const int N = n + nc + nw;

  // y_k = Cm q_k, the measured [y_f, psi_f].
  Eigen::MatrixXd Cm = Eigen::MatrixXd::Zero(2, n);
  Cm(0, ContinuousPlant::kFrameLateral) = 1;
  Cm(1, ContinuousPlant::kFrameYaw) = 1;

  // u_k = U X_k: the allocated controller output.
  const Eigen::Matrix2d alloc = AllocationMatrix(lever_arm);
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(2, N);
  U.block(0, 0, 2, n) = alloc * ctrl.D * Cm;
  U.block(0, n, 2, nc) = alloc * ctrl.C;

  // u_{k-j} as a row block of X_k: j = 0 is U, j >= 1 a delay-line slot.
  auto command = [&](int j) -> Eigen::MatrixXd {
    if (j == 0) return U;
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(2, N);
    s.rightCols(nw) = line.Lag(j);
    return s;
  };

  ClosedLoop cl;
  cl.structural = (p.inertial ? ctrl.integrators : 0) + p.actuator_integrators;
  cl.A = Eigen::MatrixXd::Zero(N, N);
  cl.A.block(0, 0, n, n) = d.Phi;
  cl.A.topRows(n) += d.G_new * command(d.delay.whole);
  if (d.split()) cl.A.topRows(n) += d.G_old * command(d.delay.whole + 1);
  cl.A.block(n, 0, nc, n) = ctrl.B * Cm;
  cl.A.block(n, n, nc, nc) = ctrl.A;
  if (nw > 0) {
    cl.A.bottomRows(nw) = line.B * U;
    cl.A.bottomRightCorner(nw, nw) += line.A;
  }
  return cl;
}

Eigen::VectorXcd Eigenvalues(const Eigen::MatrixXd& A, const char* what) {
  const lapack_int n = static_cast<lapack_int>(A.rows());
  if (!A.allFinite()) {
    throw NumericalError(fmt::format(
        "{}: the {} x {} matrix has non-finite entries (gains or parameters too large for "
        "double precision)",
        what, n, n));
  }
  if (n == 0) return Eigen::VectorXcd();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor> a = A;
  std::vector<double> wr(n), wi(n), scale(n), rconde(n), rcondv(n);
  lapack_int ilo = 0, ihi = 0;
  double abnrm = 0;
  const lapack_int info = LAPACKE_dgeevx(LAPACK_COL_MAJOR, 'B', 'N', 'N', 'N', n, a.data(), n,
                                         wr.data(), wi.data(), nullptr, 1, nullptr, 1, &ilo,
                                         &ihi, scale.data(), &abnrm, rconde.data(),
                                         rcondv.data());
  if (info != 0) {
    throw NumericalError(fmt::format(
        "{}: LAPACK dgeevx failed (info {}: {}) on the {} x {} matrix", what, info,
        info > 0 ? "the QR iteration did not converge" : "an argument was illegal", n, n));
  }
  Eigen::VectorXcd z(n);
  for (lapack_int i = 0; i < n; ++i) z[i] = {wr[i], wi[i]};
  return z;
}

ClassifiedEigenvalues ClassifyEigenvalues(const Eigen::MatrixXd& A, int structural) {
  // The closed loop mixes states in m and rad with delay-line states in N:
  // its entries span about 1e-10 to 5e7. Unbalanced, about 15 % of random
  // PID candidates on the paper case got the wrong verdict (checked against
  // balanced long-double eigenvalues); dgeevx balances first.
  ClassifiedEigenvalues c;
  c.z = Eigenvalues(A, "closed-loop eigenvalues");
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
      const double r = std::abs(c.z[i]);
      v.spectral_radius = std::isnan(r) ? std::numeric_limits<double>::infinity()
                                        : std::max(v.spectral_radius, r);
    }
  }
  // A NaN radius is never "stable" (the comparison is false).
  v.stable = v.spectral_radius < 1.0;
  return v;
}

}  // namespace railstab
