// Checks used by every Validate() in the library: each throws InvalidArgument
// with the full field path and the allowed range.
#pragma once

#include <string>
#include <string_view>

namespace railstab {

// Joins a prefix and a field name with a dot ("bogie" + "frame_mass").
std::string JoinField(std::string_view prefix, std::string_view field);

void RequireFinite(std::string_view field, double value);
void RequirePositive(std::string_view field, double value);     // > 0
void RequireNonNegative(std::string_view field, double value);  // >= 0
void RequireInRange(std::string_view field, double value, double lo, double hi);  // [lo, hi]

}  // namespace railstab
