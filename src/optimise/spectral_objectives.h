// SPECTRAL objectives: the expectation of eq. (11) for the stationary
// response of the controlled bogie to the track's alignment spectrum.
//
// For a stationary zero-mean input the response has mean 0, so
//   y_s = 3 sigma_y,  phi_s = 3 sigma_psi,
//   sigma^2 = amplitude_scale^2 * int_{W_lo}^{W_hi} |H(e^{i v W T})|^2 S_a(W) dW,
// W spatial angular frequency (rad/m) over the case's band
// [2 pi / max_wavelength, 2 pi / min_wavelength], S_a the one-sided German
// alignment PSD (m^2/(rad/m)), and H the response of the *sampled-data* loop
// that TIME_DOMAIN simulates: the exact discretisation (track samples with a
// first-order hold, command held, the delay as z^-d with the split hold of a
// fractional remainder), the discrete PID of docs/model.md, y_f (m) or psi_f (rad)
// sampled at t_k per unit alignment at the leading wheelset, the trailing one
// 2b/v later, in the case's input model. A harmonic of the track is a
// sampled sinusoid, to which the discrete loop's steady response is exactly
// H, so this is the expectation of the TIME_DOMAIN statistic up to the start
// transient and the finite window (docs/optimisation.md: why not the
// continuous PID of the frequency-response convention).
//
// Per case the open-loop responses are precomputed on a logarithmic grid of W
// (Simpson's rule in ln W); per candidate each grid point costs one 2 x 2
// complex solve, four points at a time across SIMD lanes
// (optimise/spectral_kernel.h; portable and AVX2 builds, the same bits).
#pragma once

#include <array>
#include <complex>
#include <vector>

#include "control/controller_config.h"
#include "control/pid_channel.h"
#include "solve/continuous_plant.h"
#include "solve/objective_batch.h"
#include "solve/sampled_data.h"
#include "track/track_irregularity.h"

namespace railstab {

struct SpectralBand {
  IrregularitySpectrum spectrum = IrregularitySpectrum::kGermanLow;
  double min_wavelength = 1;    // m
  double max_wavelength = 120;  // m
  double amplitude_scale = 1;
};

class SpectralObjectives {
 public:
  // `controller` supplies scales and filter; its gains are ignored. `discrete`
  // is the plant discretised at the controller's delay. `points` is the (odd)
  // number of grid points in W.
  SpectralObjectives(const DiscretePlant& discrete, const ControllerConfig& controller,
                     double lever_arm, double speed, double half_wheelbase,
                     const SpectralBand& band, int points = 2001);

  // {3 sigma_y (m), 3 sigma_psi (rad)}.
  std::array<double, 2> Evaluate(const PidGains& lateral, const PidGains& yaw) const;
  // The same with a chosen build of the kernel (kAvx2 only where available).
  std::array<double, 2> Evaluate(const PidGains& lateral, const PidGains& yaw,
                                 BatchIsa isa) const;
  // The same sum one point after another (the reference the tests hold the
  // kernel to; equal to rounding, the order of the sum differs).
  std::array<double, 2> EvaluateSerial(const PidGains& lateral, const PidGains& yaw) const;
  // {sigma_y^2, sigma_psi^2} of the bogie without control (F_c = 0).
  std::array<double, 2> OpenLoopVariance() const;

 private:
  using Complex = std::complex<double>;
  struct Point {
    DiscretePidTerms pid;  // the PID's terms at z
    Complex yt0, yt1;    // open-loop y_f, psi_f per unit alignment
    Complex q00, q01, q10, q11;  // z^-d (response of y to [F_y, M]) diag(scales)
    double weight;       // Simpson weight * W * S_a(W) * amplitude_scale^2
  };
  std::vector<Point> grid_;
  // The grid as the kernel reads it: spectral_kernel::kFields arrays of
  // padded_ points each (a multiple of its lanes).
  std::vector<double> soa_;
  std::size_t padded_ = 0;
};

}  // namespace railstab
