#include "model/linear_bogie.h"

#include <fmt/format.h>

#include "core/errors.h"
#include "core/validate.h"

namespace railstab {

InputModel ParseInputModel(std::string_view field, std::string_view name) {
  if (name == "CONTACT") return InputModel::kContact;
  if (name == "PAPER") return InputModel::kPaper;
  throw InvalidArgument(
      fmt::format("{} must be one of \"CONTACT\", \"PAPER\", got \"{}\"", field, name));
}

LinearBogie::LinearBogie(const BogieParameters& parameters, double speed,
                         InputModel input_model, std::string_view prefix)
    : p_(parameters), speed_(speed), input_model_(input_model) {
  p_.Validate(prefix);
  RequirePositive("speed", speed);
  const auto& p = p_;
  const double v = speed;
  const double f11 = p.longitudinal_creep_coefficient;
  const double f22 = p.lateral_creep_coefficient;
  const double l0 = p.contact_half_distance;
  const double l1s = p.primary_half_spacing * p.primary_half_spacing;
  const double l2s = p.secondary_half_spacing * p.secondary_half_spacing;
  const double b = p.half_wheelbase;
  const double kpx = p.primary_longitudinal_stiffness;
  const double kpy = p.primary_lateral_stiffness;
  const double kgy = p.gravitational_lateral_stiffness;
  const double kgpsi = p.gravitational_yaw_stiffness;
  const double a = 2 * p.conicity * l0 * f11 / p.wheel_radius;
  const double lm = p.actuator_lever_arm;

  M_.setZero();
  M_.diagonal() << p.wheelset_mass, p.wheelset_yaw_inertia, p.wheelset_mass,
      p.wheelset_yaw_inertia, p.frame_mass, p.frame_yaw_inertia;

  // The Appendix prints l2^2 c_sx at the frame-lateral place: the frame's
  // lateral damping is c_sy (docs/deviations.md, item 1).
  C_.setZero();
  C_.diagonal() << 2 * f22 / v, 2 * l0 * l0 * f11 / v, 2 * f22 / v, 2 * l0 * l0 * f11 / v,
      p.secondary_lateral_damping, l2s * p.secondary_longitudinal_damping;

  K_ << kpy + kgy, -2 * f22, 0, 0, -kpy, -b * kpy,
        a, l1s * kpx + kgpsi, 0, 0, 0, -l1s * kpx,
        0, 0, kpy + kgy, -2 * f22, -kpy, b * kpy,
        0, 0, a, l1s * kpx + kgpsi, 0, -l1s * kpx,
        -kpy, 0, -kpy, 0, 2 * kpy + p.secondary_lateral_stiffness, 0,
        -b * kpy, -l1s * kpx, b * kpy, -l1s * kpx, 0,
        l2s * p.secondary_longitudinal_stiffness + 2 * l1s * kpx + 2 * b * b * kpy;

  E_d_.setZero();
  E_v_.setZero();
  for (int i = 0; i < 2; ++i) {
    const int lat = 2 * i;
    const int yaw = 2 * i + 1;
    if (input_model == InputModel::kContact) {
      E_v_(lat, i) = 2 * f22 / v;
      E_d_(lat, i) = kgy;
      E_d_(yaw, i) = a;
    } else {
      E_d_(lat, i) = kpy;
    }
  }

  // The Appendix prints +l_m twice; "force in the same direction and torque
  // in different directions" needs opposite lever arms (docs/deviations.md, 2).
  B_.setZero();
  B_(4, 0) = 1;
  B_(5, 0) = lm;
  B_(4, 1) = 1;
  B_(5, 1) = -lm;
}

Eigen::Matrix<double, 12, 12> LinearBogie::StateMatrix() const {
  const Matrix6 Minv = M_.diagonal().cwiseInverse().asDiagonal();
  Eigen::Matrix<double, 12, 12> A;
  A.setZero();
  A.topRightCorner<6, 6>().setIdentity();
  A.bottomLeftCorner<6, 6>() = -Minv * K_;
  A.bottomRightCorner<6, 6>() = -Minv * C_;
  return A;
}

}  // namespace railstab
