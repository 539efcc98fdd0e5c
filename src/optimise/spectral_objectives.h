// SPECTRAL objectives: the expectation of eq. (11) for the stationary
// response of the controlled bogie to the track's alignment spectrum.
//
// For a stationary zero-mean input the response has mean 0, so
//   y_s = 3 sigma_y,  phi_s = 3 sigma_psi,
//   sigma^2 = amplitude_scale^2 * int_{W_lo}^{W_hi} |H(i v W)|^2 S_a(W) dW,
// W spatial angular frequency (rad/m) over the case's band
// [2 pi / max_wavelength, 2 pi / min_wavelength], S_a the one-sided German
// alignment PSD (m^2/(rad/m)), H the closed-loop response of y_f (m) or psi_f
// (rad) per unit alignment at the leading wheelset, with the trailing wheelset
// 2b/v later, in the case's input model, the exact loop delay e^{-s tau} and
// the continuous PID kp + ki/s + kd s/(1 + T_f s) (spec §6: frequency
// responses use the continuous PID; the time domain samples it, which adds
// about T/2 of effective delay — docs/optimisation.md quantifies it).
//
// Per case the open-loop responses are precomputed on a logarithmic grid of W
// (Simpson's rule in ln W); per candidate each grid point costs one 2 x 2
// complex solve.
#pragma once

#include <array>
#include <complex>
#include <vector>

#include "control/controller_config.h"
#include "solve/continuous_plant.h"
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
  // `controller` supplies scales, filter and delay; its gains are ignored.
  // `points` is the (odd) number of grid points in W.
  SpectralObjectives(const ContinuousPlant& plant, const ControllerConfig& controller,
                     double lever_arm, double speed, double half_wheelbase,
                     const SpectralBand& band, int points = 2001);

  // {3 sigma_y (m), 3 sigma_psi (rad)}.
  std::array<double, 2> Evaluate(const PidGains& lateral, const PidGains& yaw) const;
  // {sigma_y^2, sigma_psi^2} of the bogie without control (F_c = 0).
  std::array<double, 2> OpenLoopVariance() const;

 private:
  using Complex = std::complex<double>;
  struct Point {
    Complex inv_s;       // 1 / (i omega): integral term
    Complex der;         // i omega / (1 + T_f i omega): derivative term
    Complex yt0, yt1;    // open-loop y_f, psi_f per unit alignment
    Complex q00, q01, q10, q11;  // e^{-s tau} (response of y to [F_y, M]) diag(scales)
    double weight;       // Simpson weight * W * S_a(W) * amplitude_scale^2
  };
  std::vector<Point> grid_;
};

}  // namespace railstab
