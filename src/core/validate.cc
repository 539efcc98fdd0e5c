#include "core/validate.h"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "core/errors.h"

namespace railstab {

std::string JoinField(std::string_view prefix, std::string_view field) {
  if (prefix.empty()) return std::string(field);
  return fmt::format("{}.{}", prefix, field);
}

void RequireFinite(std::string_view field, double value) {
  if (!std::isfinite(value)) {
    throw InvalidArgument(fmt::format("{} must be a finite number, got {}", field, value));
  }
}

void RequirePositive(std::string_view field, double value) {
  RequireFinite(field, value);
  if (!(value > 0)) throw InvalidArgument(fmt::format("{} must be > 0, got {}", field, value));
}

void RequireNonNegative(std::string_view field, double value) {
  RequireFinite(field, value);
  if (!(value >= 0)) throw InvalidArgument(fmt::format("{} must be >= 0, got {}", field, value));
}

void RequireInRange(std::string_view field, double value, double lo, double hi) {
  RequireFinite(field, value);
  if (!(value >= lo && value <= hi)) {
    throw InvalidArgument(fmt::format("{} must be in [{}, {}], got {}", field, lo, hi, value));
  }
}

}  // namespace railstab
