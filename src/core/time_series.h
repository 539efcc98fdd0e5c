// A column-major table of samples: one column per named channel (SI units),
// one row per sample time.
#pragma once

#include <string>
#include <vector>

namespace railstab {

struct TimeSeries {
  std::vector<std::string> columns;         // "t", "y_w1", ...
  std::vector<std::vector<double>> values;  // values[column][row]
  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
};

}  // namespace railstab
