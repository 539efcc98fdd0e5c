// Spectral synthesis of one track channel: a sum of harmonics over a
// wavelength band, one per equal-width frequency bin (docs/track-irregularity.md).
#include "track/track_irregularity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <random>
#include <string>

#include <fmt/format.h>
#include <unsupported/Eigen/FFT>

#include "core/errors.h"
#include "core/validate.h"

// Same signal on every machine (docs/track-irregularity.md): the build turns off fused
// multiply-add contraction (-ffp-contract=off, CMakeLists.txt); an fma here
// is written as std::fma.

namespace railstab {
namespace {

// 2 pi as the nearest double plus the remainder, for argument reduction.
constexpr double kTwoPiHi = 0x1.921fb54442d18p+2;
constexpr double kTwoPiLo = 2.4492935982947064e-16;
constexpr double kInvTwoPi = 1.0 / kTwoPiHi;

// Harmonics advanced together in Sample() (independent recurrences, so the
// CPU overlaps them) and steps between re-seeds from exact cos/sin.
constexpr std::size_t kGroup = 8;
constexpr std::size_t kReseedInterval = 64;
static_assert(kGroup == 8, "Sample() sums a group pairwise as written for 8");

// omega * s + phi reduced to about [-pi, 3 pi). Why not just omega * s + phi:
// at s = 10 km and omega = 6 rad/m the rounding of the product alone is ~1e-11
// rad, which would make the value depend on how s was reached (Value(s)
// vs. the recurrence in Sample()). The fma recovers the product's rounding
// error exactly and the two-part 2 pi removes whole turns with ~1e-16 rad
// error, so the phase is accurate to a few ulp of 2 pi for any track length.
// fma, round and the products are exactly specified by IEEE 754, hence the
// same on every machine.
double ReducedPhase(double omega, double s, double phi) {
  const double product = omega * s;
  const double product_error = std::fma(omega, s, -product);
  const double turns = std::round(product * kInvTwoPi);
  double reduced = std::fma(-turns, kTwoPiHi, product);
  reduced = std::fma(-turns, kTwoPiLo, reduced);
  return (reduced + product_error) + phi;
}

struct SinCos {
  double sin;
  double cos;
};

// sin and cos of theta, |theta| up to a few turns (ReducedPhase() output),
// from IEEE-exact operations only: libm's sin/cos are not correctly rounded,
// and glibc picks a different code path (FMA or not) per CPU, so their last bit
// may change between machines. Quarter-turn reduction with a two-part pi/2,
// then Taylor series on |r| <= pi/4 up to r^17 / r^16 (truncation < 1e-18).
// Accuracy is about one ulp.
SinCos PortableSinCos(double theta) {
  constexpr double kHalfPiHi = 0x1.921fb54442d18p+0;
  constexpr double kHalfPiLo = 6.123233995736766e-17;
  constexpr double kTwoOverPi = 0.63661977236758134;
  if (!std::isfinite(theta)) return {std::nan(""), std::nan("")};
  const double quarter_turns = std::round(theta * kTwoOverPi);
  double r = std::fma(-quarter_turns, kHalfPiHi, theta);
  r = std::fma(-quarter_turns, kHalfPiLo, r);
  // Taylor coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)!, k = 8 down to 1.
  constexpr double kSin[] = {
      1.0 / 355687428096000, -1.0 / 1307674368000, 1.0 / 6227020800, -1.0 / 39916800,
      1.0 / 362880,          -1.0 / 5040,          1.0 / 120,        -1.0 / 6};
  constexpr double kCos[] = {
      1.0 / 20922789888000, -1.0 / 87178291200, 1.0 / 479001600, -1.0 / 3628800,
      1.0 / 40320,          -1.0 / 720,         1.0 / 24,        -1.0 / 2};
  const double r2 = r * r;
  double sin_series = 0.0;
  double cos_series = 0.0;
  for (int k = 0; k < 8; ++k) {
    sin_series = kSin[k] + r2 * sin_series;
    cos_series = kCos[k] + r2 * cos_series;
  }
  const double sin_r = r + r * (r2 * sin_series);
  const double cos_r = 1.0 + r2 * cos_series;
  switch (static_cast<long long>(quarter_turns) & 3) {
    case 0:
      return {sin_r, cos_r};
    case 1:
      return {cos_r, -sin_r};
    case 2:
      return {-sin_r, -cos_r};
    default:
      return {-cos_r, sin_r};
  }
}

}  // namespace

std::vector<double> TrackIrregularity::Sample(double s0, double ds, std::size_t n) const {
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = Value(s0 + static_cast<double>(i) * ds);
  return out;
}

void SpectralIrregularityConfig::Validate(std::string_view prefix) const {
  if (spectrum != IrregularitySpectrum::kGermanLow &&
      spectrum != IrregularitySpectrum::kGermanHigh) {
    throw InvalidArgument(fmt::format("{} must be GERMAN_LOW or GERMAN_HIGH, got enum value {}",
                                      JoinField(prefix, "spectrum"), static_cast<int>(spectrum)));
  }
  if (channel != TrackChannel::kAlignment && channel != TrackChannel::kVertical &&
      channel != TrackChannel::kCrossLevel) {
    throw InvalidArgument(fmt::format(
        "{} must be ALIGNMENT, VERTICAL or CROSS_LEVEL, got enum value {}",
        JoinField(prefix, "channels"), static_cast<int>(channel)));
  }
  const std::string min_field = JoinField(prefix, "min_wavelength");
  const std::string max_field = JoinField(prefix, "max_wavelength");
  RequirePositive(min_field, min_wavelength);
  RequireFinite(max_field, max_wavelength);
  if (!(max_wavelength > min_wavelength)) {
    throw InvalidArgument(fmt::format("{} must be > {} ({}), got {}", max_field, min_field,
                                      min_wavelength, max_wavelength));
  }
  RequireNonNegative(JoinField(prefix, "amplitude_scale"), amplitude_scale);
  RequireInRange(JoinField(prefix, "harmonics"), harmonics, 1, 100000);
}

SpectralIrregularity::SpectralIrregularity(const SpectralIrregularityConfig& config)
    : config_(config) {
  config_.Validate("track");
  const std::size_t n = static_cast<std::size_t>(config_.harmonics);
  const double omega_lo = kTwoPiHi / config_.max_wavelength;
  const double omega_hi = kTwoPiHi / config_.min_wavelength;
  const double bin_width = (omega_hi - omega_lo) / static_cast<double>(n);
  // Every bin edge is computed by the same expression for both bins that share
  // it and the last edge is the band edge itself, so the bins tile the band and
  // the bin variances add up to the band integral.
  auto edge = [&](std::size_t i) {
    return i == n ? omega_hi : omega_lo + static_cast<double>(i) * bin_width;
  };
  // Unsigned wrap-around keeps seed + offset defined for every seed.
  std::mt19937_64 rng(config_.seed + ChannelSeedOffset(config_.channel));
  omega_.resize(n);
  amplitude_.resize(n);
  phase_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double lo = edge(i);
    const double hi = edge(i + 1);
    omega_[i] = 0.5 * (lo + hi);
    amplitude_[i] = std::sqrt(2.0 * GermanVariance(config_.spectrum, config_.channel, lo, hi));
    // 53 random bits to [0, 1) by hand: std::uniform_real_distribution's
    // algorithm is implementation-defined, mt19937_64's output is not.
    phase_[i] = (static_cast<double>(rng() >> 11) * 0x1.0p-53) * kTwoPiHi;
  }
}

double SpectralIrregularity::Value(double s) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < omega_.size(); ++i) {
    sum += amplitude_[i] * PortableSinCos(ReducedPhase(omega_[i], s, phase_[i])).cos;
  }
  return config_.amplitude_scale * sum;
}

// Each harmonic is a_i exp(j theta) advanced by the rotation exp(j omega_i ds)
// per step: four multiplications instead of a cos. The recurrence's rounding
// grows about linearly with the number of steps, so it is restarted from
// exact cos/sin every kReseedInterval steps; the error stays at a few times
// 1e-15 of each amplitude (well under 1e-12 of the signal's std).
std::vector<double> SpectralIrregularity::Sample(double s0, double ds, std::size_t n) const {
  std::vector<double> out(n, 0.0);
  const std::size_t m = omega_.size();
  for (std::size_t first = 0; first < m; first += kGroup) {
    const std::size_t count = std::min(kGroup, m - first);
    // Unused slots of the last group keep amplitude 0 and add exactly nothing.
    std::array<double, kGroup> rot_re{}, rot_im{}, amp{}, omega{}, phase{};
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = first + k;
      const SinCos step = PortableSinCos(ReducedPhase(omega_[i], ds, 0.0));
      rot_re[k] = step.cos;
      rot_im[k] = step.sin;
      amp[k] = amplitude_[i];
      omega[k] = omega_[i];
      phase[k] = phase_[i];
    }
    for (std::size_t start = 0; start < n; start += kReseedInterval) {
      const std::size_t steps = std::min(kReseedInterval, n - start);
      // Same expression as the caller of Value() would use for this point.
      const double s = s0 + static_cast<double>(start) * ds;
      std::array<double, kGroup> z_re{}, z_im{};
      for (std::size_t k = 0; k < count; ++k) {
        const SinCos phasor = PortableSinCos(ReducedPhase(omega[k], s, phase[k]));
        z_re[k] = amp[k] * phasor.cos;
        z_im[k] = amp[k] * phasor.sin;
      }
      for (std::size_t j = 0; j < steps; ++j) {
        // Pairwise in a fixed order: short dependency chain, same bits always.
        out[start + j] += ((z_re[0] + z_re[1]) + (z_re[2] + z_re[3])) +
                          ((z_re[4] + z_re[5]) + (z_re[6] + z_re[7]));
        for (std::size_t k = 0; k < kGroup; ++k) {
          const double re = z_re[k] * rot_re[k] - z_im[k] * rot_im[k];
          const double im = z_re[k] * rot_im[k] + z_im[k] * rot_re[k];
          z_re[k] = re;
          z_im[k] = im;
        }
      }
    }
  }
  // One multiplication at the end, as in Value(), so that the scale acts
  // on the signal exactly.
  for (double& y : out) y *= config_.amplitude_scale;
  return out;
}

// Bluestein's form of the chirp-z transform. With omega_i = omega_0 + i dw,
// s_j = s0 + j ds and theta = dw ds, the signal is
//   y_j = Re[exp(i omega_0 j ds) X_j],  X_j = sum_i A_i exp(i theta i j),
//   A_i = a_i exp(i (omega_i s0 + phi_i)),
// and i j = (i^2 + j^2 - (j - i)^2) / 2 turns X into a convolution with the
// chirp c_k = exp(i theta k^2 / 2): X_j = c_j sum_i (A_i c_i) conj(c_(j-i)),
// done by FFTs of a power-of-two length N >= block + m - 1 (no wrap-around).
// A long grid goes in blocks of `block` points, each from its own start
// s0 + j0 ds: N stays about 4 m whatever n, and the chirp's transform and
// the output factors are shared by every block.
// Errors: the FFTs' rounding (~1e-16 log2(N) of sum a_i), the phases
// (reduced exactly from k^2, itself exact below 2^53) and the bin centres'
// own rounding against omega_0 + i dw (~1e-16 omega j ds).
std::vector<double> SpectralIrregularity::FastSample(double s0, double ds, std::size_t n) const {
  const std::size_t m = omega_.size();
  // Below this many terms the direct recurrence is as fast.
  constexpr std::size_t kMinTerms = 1u << 18;
  if (m < 2 || n < 2 || n / m < 4 || n * m < kMinTerms || !std::isfinite(ds)) return Sample(s0, ds, n);
  const double dw = (omega_[m - 1] - omega_[0]) / static_cast<double>(m - 1);
  const double half_theta = 0.5 * dw * ds;
  std::size_t size = 1;
  while (size < 4 * m) size <<= 1;
  const std::size_t block = std::min(size - (m - 1), n);
  auto chirp = [&](std::size_t k) {
    const double kk = static_cast<double>(k) * static_cast<double>(k);
    const SinCos c = PortableSinCos(ReducedPhase(half_theta, kk, 0.0));
    return std::complex<double>(c.cos, c.sin);
  };
  // Per output point of a block: c_j and exp(i omega_0 j ds) combined.
  std::vector<std::complex<double>> v(size), factor(block);
  for (std::size_t k = 0; k < block; ++k) {
    const std::complex<double> c = chirp(k);
    v[k] = std::conj(c);
    const SinCos o = PortableSinCos(ReducedPhase(omega_[0], static_cast<double>(k) * ds, 0.0));
    factor[k] = c * std::complex<double>(o.cos, o.sin);
  }
  std::vector<std::complex<double>> c_in(m);
  for (std::size_t i = 0; i < m; ++i) c_in[i] = chirp(i);
  for (std::size_t k = 1; k < m; ++k) v[size - k] = std::conj(c_in[k]);
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> vf, u(size), uf, x;
  fft.fwd(vf, v);
  std::vector<double> out(n);
  for (std::size_t j0 = 0; j0 < n; j0 += block) {
    const double start = s0 + static_cast<double>(j0) * ds;
    for (std::size_t i = 0; i < m; ++i) {
      const SinCos a = PortableSinCos(ReducedPhase(omega_[i], start, phase_[i]));
      u[i] = amplitude_[i] * std::complex<double>(a.cos, a.sin) * c_in[i];
    }
    fft.fwd(uf, u);
    for (std::size_t k = 0; k < size; ++k) uf[k] *= vf[k];
    fft.inv(x, uf);  // scaled by 1/size
    const std::size_t count = std::min(block, n - j0);
    for (std::size_t j = 0; j < count; ++j) out[j0 + j] = config_.amplitude_scale * (factor[j] * x[j]).real();
  }
  return out;
}

double SpectralIrregularity::TheoreticalVariance() const {
  double sum = 0.0;
  for (double a : amplitude_) sum += 0.5 * a * a;
  return config_.amplitude_scale * config_.amplitude_scale * sum;
}

}  // namespace railstab
