#include "adapter/time_series_csv.h"

#include <iterator>

#include <fmt/format.h>

namespace railstab::jobs {

void TimeSeriesCsvWriter::Append(const TimeSeries& series) {
  fmt::memory_buffer buffer;
  if (!header_written_) {
    for (std::size_t c = 0; c < series.columns.size(); ++c) {
      fmt::format_to(std::back_inserter(buffer), "{}{}", c ? "," : "", series.columns[c]);
    }
    buffer.push_back('\n');
    header_written_ = true;
  }
  const std::size_t rows = series.rows();
  for (; next_row_ < rows; ++next_row_) {
    for (std::size_t c = 0; c < series.values.size(); ++c) {
      if (c) buffer.push_back(',');
      fmt::format_to(std::back_inserter(buffer), "{}", series.values[c][next_row_]);
    }
    buffer.push_back('\n');
    if (buffer.size() > (1 << 20)) {
      out_.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  }
  out_.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace railstab::jobs
