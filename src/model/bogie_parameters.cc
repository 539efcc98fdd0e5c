#include "model/bogie_parameters.h"

#include <string>

#include <fmt/format.h>

#include "core/errors.h"
#include "core/validate.h"
#include "model/bogie_preset.h"

namespace railstab {
namespace embedded {
// data/presets/bogie/<name>.csv, generated into the build (src/CMakeLists.txt).
extern const char bogie_preset_paper[];
extern const char bogie_preset_kalker_70kN[];
}  // namespace embedded

// Parsed once, on first use; the sources of every value are in the files.
BogieParameters BogieParameters::Paper() {
  static const BogieParameters preset = ParseBogiePreset("paper", embedded::bogie_preset_paper);
  return preset;
}

// Hertz contact with Kalker's coefficients at a 70 kN wheel load (r0 = 0.46 m,
// rail crown R300), per contact. With these the passive bogie's linear critical
// speed is about 262 km/h (docs/deviations.md).
BogieParameters BogieParameters::Kalker70kN() {
  static const BogieParameters preset =
      ParseBogiePreset("kalker_70kN", embedded::bogie_preset_kalker_70kN);
  return preset;
}

std::vector<std::string_view> BogieParameters::PresetNames() { return {"paper", "kalker_70kN"}; }

BogieParameters BogieParameters::FromPreset(std::string_view field, std::string_view name) {
  if (name.empty() || name == "paper") return Paper();
  if (name == "kalker_70kN") return Kalker70kN();
  throw InvalidArgument(
      fmt::format("{} must be one of \"paper\", \"kalker_70kN\", got \"{}\"", field, name));
}

void BogieParameters::Validate(std::string_view prefix) const {
  auto f = [&](std::string_view name) { return JoinField(prefix, name); };
  RequirePositive(f("frame_mass"), frame_mass);
  RequirePositive(f("wheelset_mass"), wheelset_mass);
  RequirePositive(f("frame_yaw_inertia"), frame_yaw_inertia);
  RequirePositive(f("wheelset_yaw_inertia"), wheelset_yaw_inertia);
  RequireNonNegative(f("primary_longitudinal_stiffness"), primary_longitudinal_stiffness);
  RequireNonNegative(f("primary_lateral_stiffness"), primary_lateral_stiffness);
  RequireNonNegative(f("secondary_longitudinal_stiffness"), secondary_longitudinal_stiffness);
  RequireNonNegative(f("secondary_lateral_stiffness"), secondary_lateral_stiffness);
  RequireNonNegative(f("secondary_longitudinal_damping"), secondary_longitudinal_damping);
  RequireNonNegative(f("secondary_lateral_damping"), secondary_lateral_damping);
  RequirePositive(f("primary_half_spacing"), primary_half_spacing);
  RequirePositive(f("secondary_half_spacing"), secondary_half_spacing);
  RequirePositive(f("half_wheelbase"), half_wheelbase);
  RequirePositive(f("wheel_radius"), wheel_radius);
  RequirePositive(f("conicity"), conicity);
  RequirePositive(f("contact_half_distance"), contact_half_distance);
  RequirePositive(f("longitudinal_creep_coefficient"), longitudinal_creep_coefficient);
  RequirePositive(f("lateral_creep_coefficient"), lateral_creep_coefficient);
  RequireFinite(f("gravitational_lateral_stiffness"), gravitational_lateral_stiffness);
  RequireFinite(f("gravitational_yaw_stiffness"), gravitational_yaw_stiffness);
  RequirePositive(f("actuator_lever_arm"), actuator_lever_arm);
}

}  // namespace railstab
