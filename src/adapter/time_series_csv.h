// timeseries.csv written while the run goes (docs/model.md, "Outputs"): the
// header from the series' columns, then each row once, as it is computed.
// Numbers are printed in the shortest form that reads back to the same
// double. Writing along with the run means a cancelled job's file is already
// there when it stops, and no long write follows the last sample.
#pragma once

#include <ostream>

#include "core/time_series.h"

namespace railstab::jobs {

class TimeSeriesCsvWriter {
 public:
  explicit TimeSeriesCsvWriter(std::ostream& out) : out_(out) {}
  // Writes the rows of `series` not written yet (the header first).
  void Append(const TimeSeries& series);
  std::size_t rows_written() const { return next_row_; }

 private:
  std::ostream& out_;
  std::size_t next_row_ = 0;
  bool header_written_ = false;
};

}  // namespace railstab::jobs
