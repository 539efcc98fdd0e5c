// Which track irregularity a run uses: a synthesised spectrum or tabulated
// rows (the CLI reads a file and sends its rows).
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "track/track_irregularity.h"

namespace railstab {

struct TrackConfig {
  enum class Source { kSpectrum, kTable, kNone };
  Source source = Source::kSpectrum;
  SpectralIrregularityConfig spectrum;  // used when source == kSpectrum
  std::vector<double> distance;         // m, used when source == kTable
  std::vector<double> alignment;        // m, used when source == kTable

  // Builds the irregularity, validating all fields under `prefix` ("track").
  // kNone gives a perfectly straight track (y_t = 0).
  std::shared_ptr<const TrackIrregularity> Build(std::string_view prefix) const;
};

}  // namespace railstab
