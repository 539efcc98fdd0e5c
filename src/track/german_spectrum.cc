// German high-speed alignment spectrum: PSD, its closed-form integral, and the
// spectrum names accepted in job specs (docs/track-irregularity.md).
#include <cmath>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "core/errors.h"
#include "track/track_irregularity.h"

// Same signal on every machine (docs/track-irregularity.md): the build turns off fused
// multiply-add contraction (-ffp-contract=off, CMakeLists.txt); an fma here
// is written as std::fma.

namespace railstab {
namespace {

constexpr double kOmegaC = 0.8246;  // rad/m
constexpr double kOmegaR = 0.0206;  // rad/m

double RoughnessCoefficient(IrregularitySpectrum spectrum) {
  switch (spectrum) {
    case IrregularitySpectrum::kGermanLow:
      return 2.119e-7;  // m rad
    case IrregularitySpectrum::kGermanHigh:
      return 6.125e-7;  // m rad
  }
  throw InvalidArgument(
      fmt::format("unknown irregularity spectrum value {}", static_cast<int>(spectrum)));
}

// arctan from IEEE-exact operations only (+ - * / sqrt), so that it gives the
// same bits everywhere; libm's atan is accurate but not correctly rounded, and
// its result can differ between libm versions and CPU-specific code paths.
// Two half-angle steps, atan x = 2 atan(x / (1 + sqrt(1 + x^2))), bring
// |x| <= 1 below tan(pi/16) ~ 0.2, where 12 terms of the Taylor series leave a
// truncation error < 1e-18. Accuracy is a few ulp.
double PortableAtan(double x) {
  constexpr double kHalfPiHi = 0x1.921fb54442d18p+0;
  constexpr double kHalfPiLo = 6.123233995736766e-17;
  if (std::isnan(x)) return x;
  if (x < 0.0) return -PortableAtan(-x);
  if (x > 1.0) {
    if (std::isinf(x)) return kHalfPiHi;
    return (kHalfPiHi - PortableAtan(1.0 / x)) + kHalfPiLo;
  }
  for (int i = 0; i < 2; ++i) x = x / (1.0 + std::sqrt(1.0 + x * x));
  const double x2 = x * x;
  // atan x = x sum_k (-1)^k x^2k / (2k + 1), k = 0..12, by Horner in x^2.
  double series = 1.0 / 25.0;
  for (int k = 11; k >= 0; --k) {
    series = (k % 2 == 0 ? 1.0 : -1.0) / (2 * k + 1) + x2 * series;
  }
  return 4.0 * (x * series);
}

// atan(x2) - atan(x1). The synthesis integrates over bins a few thousandths of
// a rad/m wide at |W| up to ~6 rad/m; the plain difference of two nearly equal
// arctangents would lose several digits there, the one-argument form does not.
// The identity holds without a branch correction whenever x1 x2 >= 0.
double AtanDifference(double x2, double x1) {
  if (std::isfinite(x1) && std::isfinite(x2) && x1 * x2 >= 0.0) {
    return PortableAtan((x2 - x1) / (1.0 + x1 * x2));
  }
  return PortableAtan(x2) - PortableAtan(x1);
}

}  // namespace

double GermanAlignmentPsd(IrregularitySpectrum spectrum, double omega) {
  const double a = RoughnessCoefficient(spectrum);
  const double w2 = omega * omega;
  return a * kOmegaC * kOmegaC / ((w2 + kOmegaR * kOmegaR) * (w2 + kOmegaC * kOmegaC));
}

// Partial fractions with r = W_r, c = W_c:
//   1 / ((W^2 + r^2)(W^2 + c^2)) = (1/(W^2 + r^2) - 1/(W^2 + c^2)) / (c^2 - r^2)
// and the integral of 1/(W^2 + k^2) is atan(W/k) / k.
double GermanAlignmentVariance(IrregularitySpectrum spectrum, double omega_lo, double omega_hi) {
  const double a = RoughnessCoefficient(spectrum);
  const double r = kOmegaR;
  const double c = kOmegaC;
  const double low_term = AtanDifference(omega_hi / r, omega_lo / r) / r;
  const double high_term = AtanDifference(omega_hi / c, omega_lo / c) / c;
  return a * c * c / (c * c - r * r) * (low_term - high_term);
}

IrregularitySpectrum ParseIrregularitySpectrum(std::string_view field, std::string_view name) {
  if (name == "GERMAN_LOW") return IrregularitySpectrum::kGermanLow;
  if (name == "GERMAN_HIGH") return IrregularitySpectrum::kGermanHigh;
  throw InvalidArgument(
      fmt::format("{} must be one of GERMAN_LOW, GERMAN_HIGH, got '{}'", field, name));
}

}  // namespace railstab
