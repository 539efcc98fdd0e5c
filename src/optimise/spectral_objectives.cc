#include "optimise/spectral_objectives.h"

#include <cmath>
#include <numbers>

#include "control/allocation.h"
#include "control/delay_line.h"
#include "control/pid_channel.h"
#include "control/sampled_controller.h"
#include "core/complex_product.h"
#include "solve/sampled_data.h"

namespace railstab {

SpectralObjectives::SpectralObjectives(const DiscretePlant& d, const ControllerConfig& c,
                                       double lever_arm, double speed, double half_wheelbase,
                                       const SpectralBand& band, int points) {
  if (points % 2 == 0) ++points;
  const double w_lo = 2 * std::numbers::pi / band.max_wavelength;
  const double w_hi = 2 * std::numbers::pi / band.min_wavelength;
  const double h = std::log(w_hi / w_lo) / (points - 1);
  const double lag = 2 * half_wheelbase / speed;
  const double T = d.T, Tf = c.derivative_filter_time;
  const Eigen::Vector2d scale = -SampledController(c, T).error_gain();
  const Eigen::MatrixXcd phi = d.Phi.cast<Complex>();
  const Eigen::MatrixXcd h0 = d.H0.cast<Complex>(), h1 = d.H1.cast<Complex>();
  const Eigen::MatrixXcd g_new = d.G_new.cast<Complex>(), g_old = d.G_old.cast<Complex>();
  const Eigen::MatrixXcd alloc = AllocationMatrix(lever_arm).cast<Complex>();
  const Eigen::Index n = d.Phi.rows();
  const int iy = ContinuousPlant::kFrameLateral, ip = ContinuousPlant::kFrameYaw;
  grid_.reserve(points);
  for (int k = 0; k < points; ++k) {
    const double W = w_lo * std::exp(h * k);
    const double omega = speed * W;
    const Complex z = std::polar(1.0, omega * T), zinv = std::conj(z);
    // Leading wheelset's samples e_k = e^{i omega k T}, trailing one's 2b/v
    // later; first-order hold between samples (H0 e_k + H1 e_{k+1}).
    const Eigen::Vector2cd e(1.0, std::polar(1.0, -omega * lag));
    Eigen::MatrixXcd rhs(n, 3);
    rhs.col(0) = (h0 + z * h1) * e;
    rhs.rightCols(2) = SplitHoldInput(g_new, g_old, zinv) * alloc;
    const Eigen::MatrixXcd x =
        (z * Eigen::MatrixXcd::Identity(n, n) - phi).partialPivLu().solve(rhs);
    const Complex delay = WholeDelayResponse(d.delay, omega * T);
    Point pt;
    pt.pid = DiscretePidTerms(z, T, Tf);
    pt.yt0 = x(iy, 0);
    pt.yt1 = x(ip, 0);
    pt.q00 = delay * x(iy, 1) * scale(0);
    pt.q01 = delay * x(iy, 2) * scale(1);
    pt.q10 = delay * x(ip, 1) * scale(0);
    pt.q11 = delay * x(ip, 2) * scale(1);
    const double simpson = (k == 0 || k == points - 1) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    pt.weight = simpson * h / 3 * W * GermanAlignmentPsd(band.spectrum, W) *
                band.amplitude_scale * band.amplitude_scale;
    grid_.push_back(pt);
  }
}

std::array<double, 2> SpectralObjectives::Evaluate(const PidGains& lat,
                                                   const PidGains& yaw) const {
  double vy = 0, vp = 0;
  for (const Point& p : grid_) {
    const Complex k1 = p.pid.Response(lat);
    const Complex k2 = p.pid.Response(yaw);
    // (I + Q diag(K)) y = y_open, with e = -scale * y, c = K e, the command
    // acting z^-d later (in Q).
    const Complex n00 = 1.0 + Mul(p.q00, k1), n01 = Mul(p.q01, k2);
    const Complex n10 = Mul(p.q10, k1), n11 = 1.0 + Mul(p.q11, k2);
    const Complex det = Mul(n00, n11) - Mul(n01, n10);
    // |a / det|^2 = |a|^2 / |det|^2: no complex division in the hot loop.
    const double inv = p.weight / std::norm(det);
    vy += inv * std::norm(Mul(n11, p.yt0) - Mul(n01, p.yt1));
    vp += inv * std::norm(Mul(n00, p.yt1) - Mul(n10, p.yt0));
  }
  return {3 * std::sqrt(vy), 3 * std::sqrt(vp)};
}

std::array<double, 2> SpectralObjectives::OpenLoopVariance() const {
  double vy = 0, vp = 0;
  for (const Point& p : grid_) {
    vy += p.weight * std::norm(p.yt0);
    vp += p.weight * std::norm(p.yt1);
  }
  return {vy, vp};
}

}  // namespace railstab
