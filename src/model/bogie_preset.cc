#include "model/bogie_preset.h"

#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/errors.h"

namespace railstab {
namespace {

using P = BogieParameters;

constexpr std::array<BogiePresetField, 21> kFields{{
    {"frame_mass", "kg", &P::frame_mass},
    {"wheelset_mass", "kg", &P::wheelset_mass},
    {"frame_yaw_inertia", "kg m^2", &P::frame_yaw_inertia},
    {"wheelset_yaw_inertia", "kg m^2", &P::wheelset_yaw_inertia},
    {"primary_longitudinal_stiffness", "N/m", &P::primary_longitudinal_stiffness},
    {"primary_lateral_stiffness", "N/m", &P::primary_lateral_stiffness},
    {"secondary_longitudinal_stiffness", "N/m", &P::secondary_longitudinal_stiffness},
    {"secondary_lateral_stiffness", "N/m", &P::secondary_lateral_stiffness},
    {"secondary_longitudinal_damping", "N s/m", &P::secondary_longitudinal_damping},
    {"secondary_lateral_damping", "N s/m", &P::secondary_lateral_damping},
    {"primary_half_spacing", "m", &P::primary_half_spacing},
    {"secondary_half_spacing", "m", &P::secondary_half_spacing},
    {"half_wheelbase", "m", &P::half_wheelbase},
    {"wheel_radius", "m", &P::wheel_radius},
    {"conicity", "-", &P::conicity},
    {"contact_half_distance", "m", &P::contact_half_distance},
    {"longitudinal_creep_coefficient", "N", &P::longitudinal_creep_coefficient},
    {"lateral_creep_coefficient", "N", &P::lateral_creep_coefficient},
    {"gravitational_lateral_stiffness", "N/m", &P::gravitational_lateral_stiffness},
    {"gravitational_yaw_stiffness", "N m/rad", &P::gravitational_yaw_stiffness},
    {"actuator_lever_arm", "m", &P::actuator_lever_arm},
}};

constexpr std::string_view kVersionLine = "# railstab bogie preset v1";
constexpr std::string_view kHeader = "field,value,unit,source";

// The lines of `text`; a final newline ends the last line, it does not start
// an empty one.
std::vector<std::string_view> Lines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const auto end = text.find('\n');
    lines.push_back(text.substr(0, end));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return lines;
}

}  // namespace

std::span<const BogiePresetField> BogiePresetFields() { return kFields; }

BogieParameters ParseBogiePreset(std::string_view preset, std::string_view text) {
  auto fail = [&](std::size_t line, const std::string& what) {
    throw InvalidArgument(fmt::format("bogie preset \"{}\" line {}: {}", preset, line, what));
  };
  const std::vector<std::string_view> lines = Lines(text);
  if (lines.empty() || lines[0] != kVersionLine) {
    fail(1, fmt::format("expected \"{}\"", kVersionLine));
  }
  if (lines.size() < 2 || lines[1] != kHeader) {
    fail(2, fmt::format("expected the header \"{}\"", kHeader));
  }

  BogieParameters out;
  std::map<std::string_view, std::size_t> seen;  // field -> line
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const std::size_t line = i + 1;
    // field,value,unit,source: the source is the rest of the line and may
    // hold commas.
    std::array<std::string_view, 4> cells;
    std::string_view rest = lines[i];
    for (std::size_t c = 0; c < 3; ++c) {
      const auto comma = rest.find(',');
      if (comma == std::string_view::npos) fail(line, "expected field,value,unit,source");
      cells[c] = rest.substr(0, comma);
      rest.remove_prefix(comma + 1);
    }
    cells[3] = rest;
    const auto [name, value, unit, source] = cells;

    const BogiePresetField* field = nullptr;
    for (const BogiePresetField& f : kFields) {
      if (f.name == name) field = &f;
    }
    if (!field) fail(line, fmt::format("unknown field \"{}\"", name));
    const std::string where = fmt::format("field \"{}\"", name);
    if (const auto it = seen.find(name); it != seen.end()) {
      fail(line, fmt::format("{} appears twice (first on line {})", where, it->second));
    }
    seen.emplace(field->name, line);
    if (unit != field->unit) {
      fail(line, fmt::format("{}: unit must be \"{}\", got \"{}\"", where, field->unit, unit));
    }
    double number = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), number);
    if (value.empty() || ec != std::errc() || end != value.data() + value.size() ||
        !std::isfinite(number)) {
      fail(line, fmt::format("{}: value \"{}\" is not a number", where, value));
    }
    if (source.empty()) fail(line, fmt::format("{}: the source is empty", where));
    out.*field->member = number;
  }
  for (const BogiePresetField& f : kFields) {
    if (!seen.contains(f.name)) {
      throw InvalidArgument(fmt::format(
          "bogie preset \"{}\": field \"{}\" is missing (the file ends at line {})", preset,
          f.name, lines.size()));
    }
  }
  return out;
}

}  // namespace railstab
