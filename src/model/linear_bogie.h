// The paper's linear 6-DOF bogie (docs/model.md, paper §2.1 and
// Appendix, with its misprints corrected: docs/deviations.md).
//
// Coordinates x = [y_w1, psi_w1, y_w2, psi_w2, y_f, psi_f]: lateral
// displacement (m) and yaw (rad) of the leading wheelset (1, at +b), the
// trailing wheelset (2, at -b) and the frame. The car body is fixed.
//
//   M x'' + C x' + K x = E_d e + E_v e' + B F_t
//
// e = [e_1, e_2] is the track alignment at the two wheelsets
// (e_1(t) = y_t(v t + b), e_2(t) = y_t(v t - b)); F_t = [F_front, F_rear] are
// the actuator forces on the frame at +l_m and -l_m. Immutable once built.
#pragma once

#include <string_view>

#include <Eigen/Dense>

#include "model/bogie_parameters.h"

namespace railstab {

// How the track enters the wheelsets' equations (docs/track-irregularity.md).
//  kContact: creepages relative to the track (physical, default):
//            lateral + (2 f22/v) e_i' + k_gy e_i, yaw + a e_i.
//  kPaper:   the paper's w e(t), w = [k_py, 0, k_py, 0, 0, 0].
enum class InputModel { kContact, kPaper };
InputModel ParseInputModel(std::string_view field, std::string_view name);

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix62 = Eigen::Matrix<double, 6, 2>;

class LinearBogie {
 public:
  // Validates parameters (prefix "bogie") and speed (> 0).
  LinearBogie(const BogieParameters& parameters, double speed, InputModel input_model,
              std::string_view prefix = "bogie");

  const BogieParameters& parameters() const { return p_; }
  double speed() const { return speed_; }
  InputModel input_model() const { return input_model_; }

  const Matrix6& M() const { return M_; }
  const Matrix6& C() const { return C_; }
  const Matrix6& K() const { return K_; }
  const Matrix62& E_d() const { return E_d_; }  // track displacement input
  const Matrix62& E_v() const { return E_v_; }  // track velocity input
  const Matrix62& B() const { return B_; }      // actuator force input

  // Time the trailing wheelset lags the leading one on the same track, 2b/v.
  double TrailingLag() const { return 2 * p_.half_wheelbase / speed_; }

  // First-order form q = [x; x'], q' = A q + ...; inputs premultiplied by M^-1.
  Eigen::Matrix<double, 12, 12> StateMatrix() const;

 private:
  BogieParameters p_;
  double speed_;
  InputModel input_model_;
  Matrix6 M_, C_, K_;
  Matrix62 E_d_, E_v_, B_;
};

}  // namespace railstab
