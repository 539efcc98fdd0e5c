#include "optimise/stability_screen.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "control/allocation.h"
#include "control/pid_channel.h"
#include "control/sampled_controller.h"
#include "core/complex_product.h"
#include "optimise/screen_kernel.h"

namespace railstab {

namespace {

using Complex = std::complex<double>;

// Half-open quadrants [k 90deg, (k+1) 90deg); -1 at the origin.
int Quadrant(Complex g) {
  const double re = g.real(), im = g.imag();
  if (re > 0 && im >= 0) return 0;
  if (re <= 0 && im > 0) return 1;
  if (re < 0 && im <= 0) return 2;
  if (re >= 0 && im < 0) return 3;
  return -1;
}

// A step turns by less than 60 degrees, so it crosses at most one axis and
// the straight chord cannot pass on the wrong side of the origin.
bool SmallTurn(Complex a, Complex b) {
  const double dot = a.real() * b.real() + a.imag() * b.imag();
  return dot > 0 && dot * dot > 0.25 * std::norm(a) * std::norm(b);  // cos > 1/2, no sqrt
}


double RelativeChange(Complex a, Complex b) {
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale == 0 ? 0 : std::abs(a - b) / scale;
}

constexpr double kThetaMin = 1e-9;  // rad, first point after z = 1
constexpr int kMaxDepth = 24;

// Bisects the contour between (ta, ga) and (tb, gb) until every step turns
// by less than 60 degrees, appending each step's end to `path`; false past
// kMaxDepth halvings. `wound(t)` is the wound function at t. Check and
// BisectedSteps share it, so the batched screen bisects exactly as Check.
template <class WoundAt>
bool Refine(const WoundAt& wound, double ta, Complex ga, double tb, Complex gb, std::vector<Complex>& path,
            int depth = 0) {
  if (SmallTurn(ga, gb)) {
    path.push_back(gb);
    return true;
  }
  if (depth >= kMaxDepth) return false;
  const double tm = 0.5 * (ta + tb);
  const Complex gm = wound(tm);
  return Refine(wound, ta, ga, tm, gm, path, depth + 1) && Refine(wound, tm, gm, tb, gb, path, depth + 1);
}

double SpiralRate(double zeta) { return zeta / std::sqrt(1 - zeta * zeta); }

}  // namespace

double ScreenRegion::Radius(double theta) const {
  if (damping_ratio == 0) return radius;
  return std::min(radius, std::exp(-SpiralRate(damping_ratio) * std::abs(theta)));
}

std::complex<double> ScreenRegion::Boundary(double theta) const {
  return std::polar(Radius(theta), theta);
}

double ScreenRegion::RadialGap(std::complex<double> z) const {
  return std::abs(z) - Radius(std::arg(z));
}

bool ScreenRegion::Outside(std::complex<double> z) const { return RadialGap(z) > 0; }

ModeDamping SampledModeDamping(std::complex<double> z, double sample_time) {
  ModeDamping m;
  if (std::abs(z) == 0) return m;  // s = -infinity
  const std::complex<double> s = std::log(z) / sample_time;
  const double magnitude = std::abs(s);
  m.ratio = magnitude > 0 ? -s.real() / magnitude : 0;
  m.frequency_hz = std::abs(s.imag()) / (2 * std::numbers::pi);
  return m;
}

std::complex<double> StabilityScreen::ZInverse(double theta) const {
  // On the unit circle the conjugate, as before margins existed (bit for bit).
  return region_.Radius(theta) == 1 ? std::conj(Z(theta)) : 1.0 / Z(theta);
}

std::complex<double> StabilityScreen::Delay(double theta) const {
  const double r = region_.Radius(theta);
  if (r == 1) return WholeDelayResponse(split_, theta);
  return std::polar(std::pow(r, -split_.whole), -split_.whole * theta);
}

StabilityScreen::StabilityScreen(const ContinuousPlant& plant, const DiscretePlant& d,
                                 const ControllerConfig& c, double lever_arm,
                                 const ScreenRegion& region)
    : phi_(d.Phi.cast<Complex>()),
      g_new_(d.G_new.cast<Complex>()),
      g_old_(d.G_old.cast<Complex>()),
      alloc_(AllocationMatrix(lever_arm)),
      error_gain_(SampledController(c, d.T).error_gain()),
      split_(d.delay),
      T_(d.T),
      Tf_(c.derivative_filter_time),
      n_(plant.n),
      inertial_(plant.inertial),
      region_(region) {
  const Eigen::VectorXcd eig = Eigenvalues(d.Phi, "open-loop eigenvalues of the sampled plant");
  for (int i = 0; i < eig.size(); ++i) {
    if (region_.Outside(eig[i])) ++open_loop_unstable_;
    if (std::abs(region_.RadialGap(eig[i])) < 1e-12) degenerate_ = true;
    // Inside a radius < 1 an open-loop pole at z = 1 (a structural mode of
    // an actuator's integral inner loop) would count as a violation that the
    // exact check excludes: leave such plants to the exact check.
    if (region_.radius < 1 && std::abs(eig[i] - 1.0) < 1e-6) degenerate_ = true;
  }
  // The derivative filter's pole T_f / (T_f + T) is counted inside.
  if (Tf_ / (Tf_ + T_) >= region_.radius) degenerate_ = true;
  // Schur form of M (header): Phi = U T U^*, T upper triangular.
  {
    const Eigen::ComplexSchur<Eigen::MatrixXcd> schur(phi_);
    const Eigen::MatrixXcd& U = schur.matrixU();
    const Eigen::Matrix2cd alloc = alloc_.cast<Complex>();
    schur_t_ = schur.matrixT();
    left_.resize(2, n_);
    left_.row(0) = error_gain_(0) * U.row(ContinuousPlant::kFrameLateral);
    left_.row(1) = error_gain_(1) * U.row(ContinuousPlant::kFrameYaw);
    r_new_ = U.adjoint() * g_new_ * alloc;
    r_old_ = U.adjoint() * g_old_ * alloc;
  }
  // Modal form (header), kept only where it reproduces the Schur form to
  // 1e-9 of M's largest magnitude on ~300 angles.
  {
    const Eigen::EigenSolver<Eigen::MatrixXd> es(d.Phi, true);
    const Eigen::MatrixXcd V = es.eigenvectors();
    const Eigen::Matrix2cd alloc = alloc_.cast<Complex>();
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(V);
    lambda_ = es.eigenvalues();
    modal_left_.resize(2, n_);
    modal_left_.row(0) = error_gain_(0) * V.row(ContinuousPlant::kFrameLateral);
    modal_left_.row(1) = error_gain_(1) * V.row(ContinuousPlant::kFrameYaw);
    modal_new_ = lu.solve(g_new_) * alloc;
    modal_old_ = lu.solve(g_old_) * alloc;
    std::vector<double> probe;
    for (int i = 0; i <= 40; ++i) probe.push_back(kThetaMin * std::pow(1e-2 / kThetaMin, i / 40.0));
    for (int i = 1; i <= 256; ++i) probe.push_back(std::numbers::pi * i / 256);
    double scale = 0, error = 0;
    bool finite = true;
    for (const double theta : probe) {
      const Eigen::Matrix2cd a = ModalResponse(theta), b = SchurResponse(theta);
      finite = finite && a.allFinite() && b.allFinite();
      if (!finite) break;
      scale = std::max(scale, b.cwiseAbs().maxCoeff());
      error = std::max(error, (a - b).cwiseAbs().maxCoeff());
    }
    modal_ = es.info() == Eigen::Success && finite && error <= 1e-9 * scale;
  }

  // Base grid: logarithmic towards z = 1 (integrator, actuator zeros), uniform
  // elsewhere; then bisect until M, w and the derivative term change by less
  // than 10 % between neighbours (resonances of lightly damped modes, the
  // z^-d rotation of the delay).
  std::vector<double> base{0.0};
  for (int i = 0; i < 70; ++i) base.push_back(kThetaMin * std::pow(1e-2 / kThetaMin, i / 70.0));
  for (int i = 0; i <= 1024; ++i) base.push_back(1e-2 + (std::numbers::pi - 1e-2) * i / 1024.0);
  // The corner where the damping spiral meets the radius circle.
  if (region_.damping_ratio > 0 && region_.radius < 1) {
    const double corner = -std::log(region_.radius) / SpiralRate(region_.damping_ratio);
    if (corner > 0 && corner < std::numbers::pi) {
      base.insert(std::upper_bound(base.begin(), base.end(), corner), corner);
    }
  }
  auto coarse = [&](const Point& a, const Point& b) {
    const double da = std::abs(a.m11) + std::abs(a.m12) + std::abs(a.m21) + std::abs(a.m22);
    const double db = std::abs(b.m11) + std::abs(b.m12) + std::abs(b.m21) + std::abs(b.m22);
    const double dm = std::abs(a.m11 - b.m11) + std::abs(a.m12 - b.m12) +
                      std::abs(a.m21 - b.m21) + std::abs(a.m22 - b.m22);
    const double sm = std::max(da, db);
    return (sm > 0 && dm / sm > 0.1) || RelativeChange(a.w, b.w) > 0.1 ||
           RelativeChange(a.pid.derivative, b.pid.derivative) > 0.1;
  };
  theta_.push_back(base[0]);
  grid_.push_back(Evaluate(base[0]));
  for (std::size_t i = 1; i < base.size(); ++i) {
    // Depth-first bisection of [theta_.back(), base[i]].
    std::vector<std::pair<double, Point>> stack{{base[i], Evaluate(base[i])}};
    while (!stack.empty()) {
      const auto [tb, pb] = stack.back();
      const double ta = theta_.back();
      if (coarse(grid_.back(), pb) && tb - ta > 1e-10) {
        const double tm = 0.5 * (ta + tb);
        stack.emplace_back(tm, Evaluate(tm));
      } else {
        theta_.push_back(tb);
        grid_.push_back(pb);
        stack.pop_back();
      }
    }
  }
  namespace sk = screen_kernel;
  const std::size_t points = grid_.size();
  soa_.assign(sk::kFields * points, 0.0);
  for (std::size_t i = 0; i < points; ++i) {
    const Point& p = grid_[i];
    auto put = [&](int field, Complex v) {
      soa_[field * points + i] = v.real();
      soa_[(field + 1) * points + i] = v.imag();
    };
    put(sk::kTrRe, p.tr);
    put(sk::kDetRe, p.det);
    put(sk::kM11Re, p.m11);
    put(sk::kM22Re, p.m22);
    put(sk::kWRe, p.w);
    put(sk::kW2Re, p.w2);
    put(sk::kIntRe, p.pid.integral);
    put(sk::kDerRe, p.pid.derivative);
    put(sk::kWDerRe, p.pid.weighted_derivative);
  }
}

Eigen::Matrix2cd StabilityScreen::DirectResponse(double theta) const {
  const Complex z = Z(theta);
  const Complex zinv = ZInverse(theta);
  const Eigen::MatrixXcd lhs = z * Eigen::MatrixXcd::Identity(n_, n_) - phi_;
  const Eigen::MatrixXcd rhs =
      SplitHoldInput(g_new_, g_old_, zinv) * Delay(theta);
  const Eigen::MatrixXcd x = lhs.partialPivLu().solve(rhs);
  Eigen::Matrix2cd p;
  p.row(0) = error_gain_(0) * x.row(ContinuousPlant::kFrameLateral);
  p.row(1) = error_gain_(1) * x.row(ContinuousPlant::kFrameYaw);
  return p * alloc_.cast<Complex>();
}

Eigen::Matrix2cd StabilityScreen::Response(double theta) const {
  return modal_ ? ModalResponse(theta) : SchurResponse(theta);
}

Eigen::Matrix2cd StabilityScreen::ModalResponse(double theta) const {
  const Complex z = Z(theta);
  const Complex zinv = ZInverse(theta);
  Complex m00 = 0, m01 = 0, m10 = 0, m11 = 0;
  for (int i = 0; i < n_; ++i) {
    const Complex c = 1.0 / (z - lambda_[i]);
    const Complex r0 = Mul(c, modal_new_(i, 0) + Mul(zinv, modal_old_(i, 0)));
    const Complex r1 = Mul(c, modal_new_(i, 1) + Mul(zinv, modal_old_(i, 1)));
    m00 += Mul(modal_left_(0, i), r0);
    m01 += Mul(modal_left_(0, i), r1);
    m10 += Mul(modal_left_(1, i), r0);
    m11 += Mul(modal_left_(1, i), r1);
  }
  Eigen::Matrix2cd m;
  m << m00, m01, m10, m11;
  return m * Delay(theta);
}

Eigen::Matrix2cd StabilityScreen::SchurResponse(double theta) const {
  const Complex z = Z(theta);
  const Complex zinv = ZInverse(theta);
  // Back substitution in (zI - T) x = r_new + z^-1 r_old, two columns.
  constexpr int kMax = 32;  // states; the plant has 12 or 16
  if (n_ > kMax) return DirectResponse(theta);
  Eigen::Matrix<Complex, Eigen::Dynamic, 2, 0, kMax, 2> x(n_, 2);
  for (int i = n_ - 1; i >= 0; --i) {
    Complex x0 = r_new_(i, 0) + Mul(zinv, r_old_(i, 0));
    Complex x1 = r_new_(i, 1) + Mul(zinv, r_old_(i, 1));
    for (int j = i + 1; j < n_; ++j) {
      x0 += Mul(schur_t_(i, j), x(j, 0));
      x1 += Mul(schur_t_(i, j), x(j, 1));
    }
    const Complex pivot = 1.0 / (z - schur_t_(i, i));
    x(i, 0) = Mul(x0, pivot);
    x(i, 1) = Mul(x1, pivot);
  }
  const Eigen::Matrix2cd m = left_ * x;
  return m * Delay(theta);
}

StabilityScreen::Point StabilityScreen::Evaluate(double theta) const {
  return MakePoint(theta, Response(theta));
}

StabilityScreen::Point StabilityScreen::MakePoint(double theta, const Eigen::Matrix2cd& m) const {
  const Complex z = Z(theta);
  Point out;
  out.m11 = m(0, 0);
  out.m12 = m(0, 1);
  out.m21 = m(1, 0);
  out.m22 = m(1, 1);
  out.tr = m(0, 0) + m(1, 1);
  out.det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  out.pid = DiscretePidTerms(z, T_, Tf_);
  if (z == Complex(1.0)) out.pid.integral = 0;  // unused at z = 1
  out.w = out.pid.weight;
  out.w2 = out.w * out.w;
  return out;
}

Complex StabilityScreen::Pid(const Point& p, const PidGains& g, bool weighted) const {
  return weighted ? p.pid.WeightedResponse(g) : p.pid.Response(g);
}

// Row j of (I - diag(D) M) is w_j e_j - D_j M_j, with w_j = (z-1)/z when
// channel j integrates into an ideal actuator (see the header), else 1 and
// D_j the PID times w_j. Expanded:
//   det = w1 w2 - w2 D1 m11 - w1 D2 m22 + D1 D2 det(M),
// which with shared gains (D1 = D2 = D, w1 = w2 = w) is
//   det = w^2 - w D tr(M) + D^2 det(M).
Complex StabilityScreen::Wound(const Point& p, const PidGains& lat, const PidGains& yaw,
                               bool shared) const {
  const bool w1 = lat.ki != 0 && !inertial_;
  const Complex d1 = Pid(p, lat, w1);
  if (shared) {
    const Complex dtr = Mul(d1, p.tr);
    return (w1 ? p.w2 - Mul(p.w, dtr) : 1.0 - dtr) + Mul(Mul(d1, d1), p.det);
  }
  const bool w2 = yaw.ki != 0 && !inertial_;
  const Complex d2 = Pid(p, yaw, w2);
  const Complex ww = w1 && w2 ? p.w2 : w1 || w2 ? p.w : Complex(1.0);
  const Complex a = w2 ? Mul(p.w, Mul(d1, p.m11)) : Mul(d1, p.m11);
  const Complex b = w1 ? Mul(p.w, Mul(d2, p.m22)) : Mul(d2, p.m22);
  return ww - a - b + Mul(Mul(d1, d2), p.det);
}

ScreenVerdict StabilityScreen::Check(const PidGains& lat, const PidGains& yaw) const {
  ScreenVerdict v;
  const bool shared = lat.kp == yaw.kp && lat.ki == yaw.ki && lat.kd == yaw.kd;
  if (degenerate_) {
    v.decided = false;
    return v;
  }
  thread_local std::vector<Complex> path;
  path.clear();
  bool ok = true;
  const auto wound = [&](double t) { return Wound(Evaluate(t), lat, yaw, shared); };
  // At theta = 0 the contour is on the real axis and the wound function is
  // real. At z = 1 (radius 1): with IDEAL actuators it is evaluated there
  // directly (w = 0); with INERTIAL ones M has a double zero at z = 1, so
  // diag(D) M -> 0 even with an integrator, and G(1) = 1.
  const bool at_one = Z(0) == Complex(1.0);
  Complex prev = at_one && inertial_ ? Complex(1.0)
                                     : Complex(Wound(grid_[0], lat, yaw, shared).real());
  path.push_back(prev);
  for (std::size_t i = 1; i < grid_.size() && ok; ++i) {
    const Complex g = Wound(grid_[i], lat, yaw, shared);
    ok = Refine(wound, theta_[i - 1], prev, theta_[i], g, path);
    prev = g;
  }
  if (!ok) {
    v.decided = false;
    return v;
  }
  // Upper half forwards, across z = -1, lower half (the mirror image)
  // backwards to z = 1, where the path started on the real axis.
  int steps = 0;
  auto step = [&](Complex a, Complex b) {
    const int qa = Quadrant(a), qb = Quadrant(b);
    if (qa < 0 || qb < 0) {
      ok = false;
      return;
    }
    const int dq = (qb - qa + 4) % 4;
    steps += dq == 1 ? 1 : dq == 3 ? -1 : 0;
  };
  for (std::size_t i = 1; i < path.size(); ++i) step(path[i - 1], path[i]);
  if (!SmallTurn(path.back(), std::conj(path.back()))) ok = false;
  step(path.back(), std::conj(path.back()));
  for (std::size_t i = path.size() - 1; i > 0; --i) {
    step(std::conj(path[i]), std::conj(path[i - 1]));
  }
  if (!ok) {
    v.decided = false;
    return v;
  }
  return FromSteps(steps);
}

// Grid step i (from point i - 1 to i) of Check's path, bisected as Check's
// `refine` does; its quadrant steps and those of its mirror image are added
// to `steps`. False where Check gives up (depth limit, a point at the origin).
bool StabilityScreen::BisectedSteps(std::size_t i, const PidGains& lat, const PidGains& yaw,
                                    bool shared, int& steps) const {
  thread_local std::vector<Complex> path;
  path.clear();
  const bool at_one = Z(0) == Complex(1.0);
  const Complex ga = i > 1                   ? Wound(grid_[i - 1], lat, yaw, shared)
                     : at_one && inertial_ ? Complex(1.0)
                                           : Complex(Wound(grid_[0], lat, yaw, shared).real());
  const Complex gb = Wound(grid_[i], lat, yaw, shared);
  path.push_back(ga);
  const auto wound = [&](double t) { return Wound(Evaluate(t), lat, yaw, shared); };
  if (!Refine(wound, theta_[i - 1], ga, theta_[i], gb, path)) return false;
  for (std::size_t j = 1; j < path.size(); ++j) {
    const int a = Quadrant(path[j - 1]), b = Quadrant(path[j]);
    const int ma = Quadrant(std::conj(path[j])), mb = Quadrant(std::conj(path[j - 1]));
    if (a < 0 || b < 0 || ma < 0 || mb < 0) return false;
    const int dq = (b - a + 4) % 4, dm = (mb - ma + 4) % 4;
    steps += (dq == 1 ? 1 : dq == 3 ? -1 : 0) + (dm == 1 ? 1 : dm == 3 ? -1 : 0);
  }
  return true;
}

ScreenVerdict StabilityScreen::FromSteps(int steps) const {
  ScreenVerdict v;
  if (steps % 4 != 0) {
    v.decided = false;
    return v;
  }
  const int winding = steps / 4;
  v.unstable_poles = open_loop_unstable_ - winding;
  if (v.unstable_poles < 0) {
    v.decided = false;
    return v;
  }
  v.stable = v.unstable_poles == 0;
  return v;
}

void StabilityScreen::CheckBatch(std::span<const PidGains> lat, std::span<const PidGains> yaw,
                                 std::span<ScreenVerdict> out, BatchIsa isa,
                                 ScreenBatchStats* stats) const {
  namespace sk = screen_kernel;
  if (lat.size() != yaw.size() || out.size() != lat.size()) {
    throw std::invalid_argument("StabilityScreen::CheckBatch: one lateral, yaw and verdict each");
  }
  if (stats) *stats = ScreenBatchStats{};
  if (isa == BatchIsa::kAuto) isa = BatchIsaSelected();
  if (!BatchIsaAvailable(isa)) {
    throw std::invalid_argument("StabilityScreen::CheckBatch: AVX2 not on this CPU");
  }
  if (degenerate_) {
    for (ScreenVerdict& v : out) v = ScreenVerdict{false, false, 0};
    return;
  }
  // Lanes share the form of the determinant (Wound): shared gains, and which
  // rows are weighted by w. Candidates are grouped by it, in order.
  auto form = [&](std::size_t i) {
    const bool shared = lat[i].kp == yaw[i].kp && lat[i].ki == yaw[i].ki && lat[i].kd == yaw[i].kd;
    const bool w1 = lat[i].ki != 0 && !inertial_;
    const bool w2 = yaw[i].ki != 0 && !inertial_;
    return shared ? (w1 ? 1 : 0) : 2 + (w1 ? 1 : 0) + (w2 ? 2 : 0);
  };
  constexpr int kForms = 6;
  std::array<std::size_t, sk::kLanes> pending[kForms];
  int filled[kForms] = {};
  sk::Input in;
  for (int f = 0; f < sk::kFields; ++f) in.field[f] = soa_.data() + f * grid_.size();
  in.points = grid_.size();
  in.sample_time = T_;
  in.start_at_one = Z(0) == Complex(1.0) && inertial_;
  auto run = [&](int k) {
    const int count = filled[k];
    if (count == 0) return;
    const std::array<std::size_t, sk::kLanes>& idx = pending[k];
    in.shared = k < 2;
    in.weighted_lat = k < 2 ? k == 1 : ((k - 2) & 1) != 0;
    in.weighted_yaw = k < 2 ? k == 1 : ((k - 2) & 2) != 0;
    for (int lane = 0; lane < sk::kLanes; ++lane) {
      // Padding lanes repeat the last candidate.
      const std::size_t i = idx[std::min(lane, count - 1)];
      in.kp[0][lane] = lat[i].kp;
      in.ki[0][lane] = lat[i].ki;
      in.kd[0][lane] = lat[i].kd;
      in.kp[1][lane] = yaw[i].kp;
      in.ki[1][lane] = yaw[i].ki;
      in.kd[1][lane] = yaw[i].kd;
    }
    sk::Output o;
    if (isa == BatchIsa::kAvx2) {
      sk::CountAvx2(in, o);
    } else {
      sk::CountPortable(in, o);
    }
    for (int lane = 0; lane < count; ++lane) {
      const std::size_t i = idx[lane];
      if (!o.usable[lane]) {
        out[i] = Check(lat[i], yaw[i]);
        if (stats) ++stats->scalar_checks;
        continue;
      }
      int steps = static_cast<int>(o.steps[lane]);
      bool ok = true;
      for (int d = 0; d < o.dirty_count[lane] && ok; ++d) {
        ok = BisectedSteps(o.dirty[lane][d], lat[i], yaw[i], in.shared, steps);
        if (stats) ++stats->bisected_steps;
      }
      out[i] = ok ? FromSteps(steps) : ScreenVerdict{false, false, 0};
    }
    filled[k] = 0;
  };
  for (std::size_t i = 0; i < lat.size(); ++i) {
    const int k = form(i);
    pending[k][filled[k]++] = i;
    if (filled[k] == sk::kLanes) run(k);
  }
  for (int k = 0; k < kForms; ++k) run(k);
}

}  // namespace railstab
