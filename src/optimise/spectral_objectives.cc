#include "optimise/spectral_objectives.h"

#include <cmath>
#include <numbers>

#include "solve/sampled_data.h"

namespace railstab {

SpectralObjectives::SpectralObjectives(const ContinuousPlant& p, const ControllerConfig& c,
                                       double lever_arm, double speed, double half_wheelbase,
                                       const SpectralBand& band, int points) {
  if (points % 2 == 0) ++points;
  const double w_lo = 2 * std::numbers::pi / band.max_wavelength;
  const double w_hi = 2 * std::numbers::pi / band.min_wavelength;
  const double h = std::log(w_hi / w_lo) / (points - 1);
  const double lag = 2 * half_wheelbase / speed;
  const Eigen::MatrixXcd A = p.A.cast<Complex>();
  const Eigen::MatrixXcd Bu = (p.B_c * AllocationMatrix(lever_arm)).cast<Complex>();
  const Eigen::Index n = p.n;
  grid_.reserve(points);
  for (int k = 0; k < points; ++k) {
    const double W = w_lo * std::exp(h * k);
    const double omega = speed * W;
    const Complex s(0, omega);
    // Leading wheelset at unit alignment, trailing one 2b/v later.
    Eigen::Vector2cd e(1.0, std::exp(-s * lag));
    Eigen::MatrixXcd rhs(n, 3);
    rhs.col(0) = (p.B_e.cast<Complex>() + s * p.B_v.cast<Complex>()) * e;
    rhs.rightCols(2) = Bu;
    const Eigen::MatrixXcd x =
        (s * Eigen::MatrixXcd::Identity(n, n) - A).partialPivLu().solve(rhs);
    const int iy = ContinuousPlant::kFrameLateral, ip = ContinuousPlant::kFrameYaw;
    const Complex delay = std::exp(-s * c.delay);
    Point pt;
    pt.inv_s = 1.0 / s;
    pt.der = s / (1.0 + c.derivative_filter_time * s);
    pt.yt0 = x(iy, 0);
    pt.yt1 = x(ip, 0);
    pt.q00 = delay * x(iy, 1) * c.measurement_scale_y;
    pt.q01 = delay * x(iy, 2) * c.measurement_scale_psi;
    pt.q10 = delay * x(ip, 1) * c.measurement_scale_y;
    pt.q11 = delay * x(ip, 2) * c.measurement_scale_psi;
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
    const Complex k1 = lat.kp + lat.ki * p.inv_s + lat.kd * p.der;
    const Complex k2 = yaw.kp + yaw.ki * p.inv_s + yaw.kd * p.der;
    // (I + Q diag(K)) y = y_open, e = -scale * y and c = e^{-s tau} K e.
    const Complex n00 = 1.0 + p.q00 * k1, n01 = p.q01 * k2;
    const Complex n10 = p.q10 * k1, n11 = 1.0 + p.q11 * k2;
    const Complex det = n00 * n11 - n01 * n10;
    // |a / det|^2 = |a|^2 / |det|^2: no complex division in the hot loop.
    const double inv = p.weight / std::norm(det);
    vy += inv * std::norm(n11 * p.yt0 - n01 * p.yt1);
    vp += inv * std::norm(n00 * p.yt1 - n10 * p.yt0);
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
