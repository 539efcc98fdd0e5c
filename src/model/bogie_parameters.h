// Parameters of the linear 6-DOF bogie (docs/deviations.md), SI units.
//
// Stiffness and damping are per wheelset (k_px, k_py) or per bogie
// (k_sx, k_sy, c_sx, c_sy) totals, exactly as the paper's matrices use them.
// Presets: "paper" (the paper's Appendix, with creep coefficients of ours,
// see docs/deviations.md) and "kalker_70kN" (Hertz-Kalker creep at 70 kN).
#pragma once

#include <string_view>
#include <vector>

namespace railstab {

struct BogieParameters {
  double frame_mass = 2328;                        // m_f, kg
  double wheelset_mass = 1639;                     // m_w, kg
  double frame_yaw_inertia = 4080;                 // I_f, kg m^2
  double wheelset_yaw_inertia = 822;               // I_w, kg m^2
  double primary_longitudinal_stiffness = 1.2e8;   // k_px, N/m per wheelset
  double primary_lateral_stiffness = 1.25e7;       // k_py, N/m per wheelset
  double secondary_longitudinal_stiffness = 6.65e4;  // k_sx, N/m per bogie
  double secondary_lateral_stiffness = 6.65e4;     // k_sy, N/m per bogie
  double secondary_longitudinal_damping = 3.3e5;   // c_sx, N s/m per bogie
  double secondary_lateral_damping = 1.5e4;        // c_sy, N s/m per bogie
  double primary_half_spacing = 1.0;               // l_1, m
  double secondary_half_spacing = 0.95;            // l_2, m
  double half_wheelbase = 1.25;                    // b, m
  double wheel_radius = 0.46;                      // r_0, m
  double conicity = 0.18;                          // lambda, -
  double contact_half_distance = 0.7465;           // l_0, m
  double longitudinal_creep_coefficient = 2.0e7;   // f11, N
  double lateral_creep_coefficient = 2.0e7;        // f22, N
  double gravitational_lateral_stiffness = 0;      // k_gy, N/m
  double gravitational_yaw_stiffness = 0;          // k_gpsi, N m/rad
  double actuator_lever_arm = 1.8;                 // l_m, m

  static BogieParameters Paper();
  static BogieParameters Kalker70kN();
  // "paper" or "kalker_70kN"; throws InvalidArgument naming `field`.
  static BogieParameters FromPreset(std::string_view field, std::string_view name);
  static std::vector<std::string_view> PresetNames();

  // Throws InvalidArgument naming the field under `prefix` ("bogie").
  void Validate(std::string_view prefix) const;
};

}  // namespace railstab
