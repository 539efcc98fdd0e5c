#include "optimise/spectral_objectives.h"

#include <cmath>
#include <numbers>

#include "control/allocation.h"
#include "control/delay_line.h"
#include "control/pid_channel.h"
#include "control/sampled_controller.h"
#include "core/complex_product.h"
#include "optimise/spectral_kernel.h"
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
  namespace sk = spectral_kernel;
  padded_ = (grid_.size() + sk::kLanes - 1) / sk::kLanes * sk::kLanes;
  soa_.assign(sk::kFields * padded_, 0.0);  // padding: weight 0, responses 0
  for (std::size_t i = 0; i < grid_.size(); ++i) {
    const Point& p = grid_[i];
    auto put = [&](int field, double v) { soa_[field * padded_ + i] = v; };
    put(sk::kIntegralRe, p.pid.integral.real());
    put(sk::kIntegralIm, p.pid.integral.imag());
    put(sk::kDerivativeRe, p.pid.derivative.real());
    put(sk::kDerivativeIm, p.pid.derivative.imag());
    put(sk::kYt0Re, p.yt0.real());
    put(sk::kYt0Im, p.yt0.imag());
    put(sk::kYt1Re, p.yt1.real());
    put(sk::kYt1Im, p.yt1.imag());
    put(sk::kQ00Re, p.q00.real());
    put(sk::kQ00Im, p.q00.imag());
    put(sk::kQ01Re, p.q01.real());
    put(sk::kQ01Im, p.q01.imag());
    put(sk::kQ10Re, p.q10.real());
    put(sk::kQ10Im, p.q10.imag());
    put(sk::kQ11Re, p.q11.real());
    put(sk::kQ11Im, p.q11.imag());
    put(sk::kWeight, p.weight);
  }
}

std::array<double, 2> SpectralObjectives::Evaluate(const PidGains& lat,
                                                   const PidGains& yaw) const {
  return Evaluate(lat, yaw, BatchIsa::kAuto);
}

// Per grid point, with K = diag(D_lat(z), D_yaw(z)): (I + Q K) y = y_open
// (e = -scale * y, c = K e, the command acting z^-d later, in Q), solved by
// Cramer's rule; |a / det|^2 = |a|^2 / |det|^2, no complex division. The sum
// runs in four lanes of interleaved points (spectral_kernel.h).
std::array<double, 2> SpectralObjectives::Evaluate(const PidGains& lat, const PidGains& yaw,
                                                   BatchIsa isa) const {
  namespace sk = spectral_kernel;
  if (isa == BatchIsa::kAuto) isa = BatchIsaSelected();
  sk::Input in;
  for (int f = 0; f < sk::kFields; ++f) in.field[f] = soa_.data() + f * padded_;
  in.points = padded_;
  in.kp[0] = lat.kp;
  in.ki[0] = lat.ki;
  in.kd[0] = lat.kd;
  in.kp[1] = yaw.kp;
  in.ki[1] = yaw.ki;
  in.kd[1] = yaw.kd;
  double v[2];
  if (isa == BatchIsa::kAvx2 && BatchIsaAvailable(BatchIsa::kAvx2)) {
    sk::SumAvx2(in, v);
  } else {
    sk::SumPortable(in, v);
  }
  return {3 * std::sqrt(v[0]), 3 * std::sqrt(v[1])};
}

std::array<double, 2> SpectralObjectives::EvaluateSerial(const PidGains& lat,
                                                         const PidGains& yaw) const {
  double vy = 0, vp = 0;
  for (const Point& p : grid_) {
    const Complex k1 = p.pid.Response(lat);
    const Complex k2 = p.pid.Response(yaw);
    const Complex n00 = 1.0 + Mul(p.q00, k1), n01 = Mul(p.q01, k2);
    const Complex n10 = Mul(p.q10, k1), n11 = 1.0 + Mul(p.q11, k2);
    const Complex det = Mul(n00, n11) - Mul(n01, n10);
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
