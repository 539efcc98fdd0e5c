// Alignment irregularity from a table of (distance, alignment) rows, linearly
// interpolated, and its CSV reader (docs/track-irregularity.md).
//
// `field` is the full path of the table in the caller's spec (e.g.
// "linear_simulation.track.file") and is used verbatim; rows count data rows
// from 1, not counting the header.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "core/errors.h"
#include "track/track_irregularity.h"

namespace railstab {
namespace {

std::string_view Trim(std::string_view text) {
  constexpr std::string_view kSpace = " \t\r\n\f\v";
  const std::size_t begin = text.find_first_not_of(kSpace);
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(kSpace);
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(separator, begin);
    if (end == std::string_view::npos) {
      parts.push_back(text.substr(begin));
      return parts;
    }
    parts.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
}

// std::from_chars rather than strtod/streams: it ignores the C locale, so a
// file reads the same whatever locale the server runs in.
double ParseCell(std::string_view field, std::size_t row, std::string_view column,
                 std::string_view raw) {
  const std::string_view cell = Trim(raw);
  std::string_view digits = cell;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (cell.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    const char* why = ec == std::errc::result_out_of_range ? " (out of range)" : "";
    throw InvalidArgument(fmt::format("{} row {}, column {}: cannot parse '{}' as a number{}",
                                      field, row, column, cell, why));
  }
  return value;
}

}  // namespace

TabulatedIrregularity::TabulatedIrregularity(std::vector<double> distance,
                                             std::vector<double> alignment, std::string_view field)
    : distance_(std::move(distance)), alignment_(std::move(alignment)) {
  if (distance_.size() != alignment_.size()) {
    throw InvalidArgument(fmt::format("{}: {} distance values but {} alignment values", field,
                                      distance_.size(), alignment_.size()));
  }
  if (distance_.size() < 2) {
    throw InvalidArgument(
        fmt::format("{} must have at least 2 rows, got {}", field, distance_.size()));
  }
  for (std::size_t i = 0; i < distance_.size(); ++i) {
    const std::size_t row = i + 1;
    if (!std::isfinite(distance_[i])) {
      throw InvalidArgument(fmt::format("{} row {}: distance must be a finite number, got {}",
                                        field, row, distance_[i]));
    }
    if (!std::isfinite(alignment_[i])) {
      throw InvalidArgument(fmt::format("{} row {}: alignment must be a finite number, got {}",
                                        field, row, alignment_[i]));
    }
    if (i > 0 && !(distance_[i] > distance_[i - 1])) {
      throw InvalidArgument(
          fmt::format("{} row {}: distance must be strictly increasing (got {} after {})", field,
                      row, distance_[i], distance_[i - 1]));
    }
  }
}

TabulatedIrregularity TabulatedIrregularity::FromCsv(std::string_view csv_text,
                                                     std::string_view field) {
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  if (csv_text.substr(0, kBom.size()) == kBom) csv_text.remove_prefix(kBom.size());

  std::vector<std::string_view> lines = Split(csv_text, '\n');
  while (!lines.empty() && Trim(lines.back()).empty()) lines.pop_back();
  if (lines.empty()) {
    throw InvalidArgument(
        fmt::format("{} is empty; expected the header 'distance,alignment'", field));
  }
  const std::vector<std::string_view> header = Split(lines.front(), ',');
  if (header.size() != 2 || Trim(header[0]) != "distance" || Trim(header[1]) != "alignment") {
    throw InvalidArgument(fmt::format("{} header must be 'distance,alignment', got '{}'", field,
                                      Trim(lines.front())));
  }

  std::vector<double> distance;
  std::vector<double> alignment;
  distance.reserve(lines.size() - 1);
  alignment.reserve(lines.size() - 1);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::size_t row = i;
    if (Trim(lines[i]).empty()) {
      throw InvalidArgument(fmt::format("{} row {} is blank", field, row));
    }
    const std::vector<std::string_view> cells = Split(lines[i], ',');
    if (cells.size() != 2) {
      throw InvalidArgument(fmt::format(
          "{} row {}: expected 2 columns (distance,alignment), got {}", field, row, cells.size()));
    }
    distance.push_back(ParseCell(field, row, "distance", cells[0]));
    alignment.push_back(ParseCell(field, row, "alignment", cells[1]));
  }
  return TabulatedIrregularity(std::move(distance), std::move(alignment), field);
}

// Outside the table the end values are held; runs are expected to have passed
// RequireCovers() first, so this only matters for callers that did not.
double TabulatedIrregularity::Alignment(double s) const {
  if (std::isnan(s)) return s;
  if (s <= distance_.front()) return alignment_.front();
  if (s >= distance_.back()) return alignment_.back();
  const auto upper = std::upper_bound(distance_.begin(), distance_.end(), s);
  const std::size_t k = static_cast<std::size_t>(upper - distance_.begin()) - 1;
  // Written as y_k + t (y_k+1 - y_k) so that the value at a node is exact.
  const double t = (s - distance_[k]) / (distance_[k + 1] - distance_[k]);
  return alignment_[k] + t * (alignment_[k + 1] - alignment_[k]);
}

void TabulatedIrregularity::RequireCovers(double s_min, double s_max,
                                          std::string_view field) const {
  if (!(s_min >= distance_.front() && s_max <= distance_.back())) {
    throw InvalidArgument(fmt::format("{} covers distance [{}, {}] m, but the run needs [{}, {}] m",
                                      field, distance_.front(), distance_.back(), s_min, s_max));
  }
}

}  // namespace railstab
