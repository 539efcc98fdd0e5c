// Fast closed-loop stability screen for PID candidates on one case: the
// discrete Nyquist criterion (argument principle) on the unit circle, or on
// the boundary of a stability-margin region (ScreenRegion below).
//
// The loop is broken at the controller outputs c = [F_y, M]. With the sampled
// plant q_{k+1} = Phi q_k + G_new u_{k-d} + G_old u_{k-d-1}, u = A c (A the
// allocation), e = E q (E = -diag(scale_y, scale_psi) on y_f, psi_f):
//
//   M(z) = E (zI - Phi)^{-1} (G_new + z^{-1} G_old) z^{-d} A        (2 x 2)
//   D_j(z) = kp + ki T z/(z-1) + kd (z-1)/((T_f+T) z - T_f)          (PID j)
//   det(zI - A_cl) = det(zI - A_ol) det(I - diag(D) M)
//
// M is gain-independent and precomputed on an adaptive theta grid once per
// case, so a candidate costs a few complex products per grid point. Off the
// grid (refinement) M comes from the modal form Phi = V diag(lambda) V^-1,
//   M(z) = z^-d sum_i L_i (R_new,i + z^-1 R_old,i) / (z - lambda_i),
// a few products per mode, when it reproduces the complex Schur form
// Phi = U T U^* to 1e-9; otherwise (the nearly repeated actuator modes of
// INERTIAL make V poor) from the Schur form itself,
//   M(z) = z^-d (E U) (zI - T)^-1 U^* (G_new + z^-1 G_old) A,
// one triangular back substitution with a unitary U. Both replace an n x n
// complex LU factorisation per point.
// The integrator pole at z = 1 lies on the contour; for IDEAL actuators each
// integrating channel's row is multiplied by w = (z-1)/z, which removes the
// pole and adds one at z = 0 (inside), so the function wound is smooth and
// nonzero at z = 1. For INERTIAL actuators M has a double zero at z = 1 (no
// steady force), the integrator cancels, and that closed-loop root at z = 1 is
// the structural mode that LinearSimulationCase::Stability excludes.
// In both cases:  stable  <=>  winding number = #eigenvalues of Phi outside
// the unit circle.
//
// The winding is counted by quadrant steps along the contour, which requires
// every step to turn by less than 60 degrees; larger steps are bisected with
// M evaluated directly (LU solve). If that does not settle within a depth
// limit, the verdict is `decided = false` and the caller must use the exact
// eigenvalue check. The screen is not a proof; callers re-verify what they
// publish (docs/optimisation.md).
//
// CheckBatch runs the grid pass of four candidates at once, one per SIMD lane
// (optimise/screen_kernel.h, a portable and an AVX2 build chosen at run time
// like the objective kernels); the grid steps that need bisecting are then
// bisected one candidate at a time as Check does, and a candidate whose pass
// meets a point at the origin (or too many such steps) is handed to Check.
// Each lane computes the wound function with Check's operations in Check's
// order, so the batched verdicts and counts are Check's, whatever the batch.
#pragma once

#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Dense>

#include "control/controller_config.h"
#include "control/delay_line.h"
#include "control/pid_channel.h"
#include "solve/continuous_plant.h"
#include "solve/objective_batch.h"
#include "solve/sampled_data.h"

namespace railstab {

// Where every closed-loop root z must lie: damping ratio >= damping_ratio for
// each mode (z = e^{sT}, zeta = -Re s / |s|, s on the principal branch) and
// |z| <= radius. zeta >= zeta_min <=> |z| <= exp(-c |arg z|) with
// c = zeta_min / sqrt(1 - zeta_min^2), so the region is star-shaped about
// z = 0 with the boundary z(theta) = r(theta) e^{i theta},
// r(theta) = min(radius, exp(-c |theta|)), theta in [-pi, pi]: the unit
// circle for the defaults. With radius 1 the boundary passes through z = 1
// (a corner when zeta_min > 0), as the unit circle does.
struct ScreenRegion {
  double damping_ratio = 0;  // [0, 1)
  double radius = 1;         // (0, 1]
  double Radius(double theta) const;
  std::complex<double> Boundary(double theta) const;
  bool Outside(std::complex<double> z) const;
  // Signed distance |z| - r(arg z) of z from the boundary along its ray.
  double RadialGap(std::complex<double> z) const;
  bool unit_circle() const { return damping_ratio == 0 && radius == 1; }
};

// Damping ratio and damped frequency (Hz) of a sampled root z at sample time
// T: s = ln z / T. z = 0 (a pure delay) has damping 1; a root with s = 0 has 0.
struct ModeDamping {
  double ratio = 1;
  double frequency_hz = 0;
};
ModeDamping SampledModeDamping(std::complex<double> z, double sample_time);

// What CheckBatch did beyond the lanes (for tests and the bench).
struct ScreenBatchStats {
  std::size_t bisected_steps = 0;  // grid steps bisected as Check does
  std::size_t scalar_checks = 0;   // candidates handed to Check whole
};

struct ScreenVerdict {
  bool decided = true;   // false: fall back to the exact eigenvalue check
  bool stable = false;
  int unstable_poles = 0;  // closed-loop roots outside the region (when decided)
};

class StabilityScreen {
 public:
  // `controller` supplies shared_gains, derivative filter and scales; its
  // gains are ignored. `discrete` must be at the controller's delay.
  // `region`: the contour; the unit circle (stability) by default.
  StabilityScreen(const ContinuousPlant& plant, const DiscretePlant& discrete,
                  const ControllerConfig& controller, double lever_arm,
                  const ScreenRegion& region = {});

  ScreenVerdict Check(const PidGains& lateral, const PidGains& yaw) const;
  // Check of (lateral[i], yaw[i]) into out[i] (same sizes), four candidates
  // side by side (header); kAvx2 only where available. `stats`, if given,
  // is set to what was done beyond the lanes.
  void CheckBatch(std::span<const PidGains> lateral, std::span<const PidGains> yaw,
                  std::span<ScreenVerdict> out, BatchIsa isa = BatchIsa::kAuto,
                  ScreenBatchStats* stats = nullptr) const;

  int open_loop_unstable() const { return open_loop_unstable_; }  // outside the region
  const ScreenRegion& region() const { return region_; }
  // True when an open-loop pole lies on the contour: no verdict possible.
  bool degenerate() const { return degenerate_; }
  std::size_t grid_points() const { return theta_.size(); }
  // M(z(theta)) on the contour as the screen computes it, and by a direct LU
  // solve of the full system (for tests).
  Eigen::Matrix2cd Response(double theta) const;
  Eigen::Matrix2cd DirectResponse(double theta) const;
  bool modal() const { return modal_; }  // the modal form is in use

 private:
  using Complex = std::complex<double>;
  struct Point {
    Complex m11, m12, m21, m22;        // M(z)
    Complex tr, det;                   // its trace and determinant
    Complex w, w2;                     // w = (z-1)/z, w^2
    DiscretePidTerms pid;              // the PID's terms at z
  };
  Point Evaluate(double theta) const;
  std::complex<double> Z(double theta) const { return region_.Boundary(theta); }
  std::complex<double> ZInverse(double theta) const;
  std::complex<double> Delay(double theta) const;  // z^-d on the contour
  Point MakePoint(double theta, const Eigen::Matrix2cd& m) const;
  Complex Pid(const Point& p, const PidGains& g, bool weighted) const;
  // shared: lat and yaw are equal (the cheaper form of the determinant).
  Complex Wound(const Point& p, const PidGains& lat, const PidGains& yaw, bool shared) const;
  // The verdict from the quadrant steps of the closed contour.
  ScreenVerdict FromSteps(int steps) const;
  // CheckBatch's bisection of grid step i as Check would (the .cc).
  bool BisectedSteps(std::size_t i, const PidGains& lat, const PidGains& yaw, bool shared,
                     int& steps) const;

  Eigen::MatrixXcd phi_, g_new_, g_old_;
  Eigen::Matrix2d alloc_;
  Eigen::Vector2d error_gain_;  // the controller's -scales
  DelaySplit split_;
  double T_, Tf_;
  int n_;
  bool inertial_;
  ScreenRegion region_;
  int open_loop_unstable_ = 0;
  bool degenerate_ = false;
  Eigen::Matrix2cd ModalResponse(double theta) const;
  Eigen::Matrix2cd SchurResponse(double theta) const;
  bool modal_ = false;
  Eigen::VectorXcd lambda_;            // eigenvalues of Phi
  Eigen::MatrixXcd modal_left_;        // 2 x n: -diag(scales) E V
  Eigen::MatrixXcd modal_new_, modal_old_;  // n x 2: V^-1 G A
  Eigen::MatrixXcd schur_t_;          // T of Phi = U T U^*
  Eigen::MatrixXcd left_;             // 2 x n: -diag(scales) E U
  Eigen::MatrixXcd r_new_, r_old_;    // n x 2: U^* G A
  std::vector<double> theta_;
  std::vector<Point> grid_;
  // The grid as screen_kernel reads it: screen_kernel::kFields arrays of
  // grid_.size() points each.
  std::vector<double> soa_;
};

}  // namespace railstab
