// A named column of a run's time series, for tests.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/time_series.h"

namespace railstab::testing {

inline const std::vector<double>& Column(const TimeSeries& s, const std::string& name) {
  const auto it = std::find(s.columns.begin(), s.columns.end(), name);
  EXPECT_NE(it, s.columns.end()) << name;
  static const std::vector<double> kEmpty;
  return it == s.columns.end() ? kEmpty : s.values[it - s.columns.begin()];
}

}  // namespace railstab::testing
