#include "spec_file.h"


#include <fmt/format.h>

#include "adapter/spec_json.h"
#include "core/errors.h"
#include "core/read_file.h"
#include "core/service_limits.h"
#include "track/track_csv.h"

namespace railstab::client {
namespace {

std::string ReadText(const std::filesystem::path& path, std::string_view what) {
  auto bytes = ReadFileBytes(path);
  if (!bytes) throw InvalidArgument(fmt::format("cannot read {} {}", what, path.string()));
  return std::move(*bytes);
}

// The spec has no gauge rows: no model applies a gauge irregularity (the
// vehicle refuses the GAUGE channel), so a file's gauge column must be zero
// rather than silently dropped.
void RequireZeroGauge(const TrackRows& rows, const std::string& file) {
  for (std::size_t i = 0; i < rows.gauge.size(); ++i) {
    if (rows.gauge[i] != 0.0) {
      throw InvalidArgument(fmt::format(
          "track file {}: gauge at distance {} m is {} m; no model applies a gauge "
          "irregularity, so the gauge column must be absent or all 0",
          file, rows.distance[i], rows.gauge[i]));
    }
  }
}

}  // namespace

void ResolveTrackFile(v1::Track* track, const std::filesystem::path& base_dir) {
  if (track->file().empty()) return;
  if (track->distance_size() > 0 || track->alignment_size() > 0 || track->vertical_size() > 0 ||
      track->cross_level_size() > 0) {
    throw InvalidArgument(fmt::format(
        "track file {}: a track is either a file or distance/alignment/vertical/cross_level "
        "rows, not both",
        track->file()));
  }
  // The server checks the rows again against its own limits.
  const TrackRows rows =
      ReadTrackCsvFile(base_dir / track->file(), ServiceLimits{}.max_track_rows);
  RequireZeroGauge(rows, track->file());
  track->mutable_distance()->Assign(rows.distance.begin(), rows.distance.end());
  // A channel absent from the file is sent as no rows (zero), not as zeros.
  track->mutable_alignment()->Assign(rows.alignment.begin(), rows.alignment.end());
  track->mutable_vertical()->Assign(rows.vertical.begin(), rows.vertical.end());
  track->mutable_cross_level()->Assign(rows.cross_level.begin(), rows.cross_level.end());
  track->clear_file();
}

v1::JobSpec LoadSpecFile(const std::filesystem::path& path) {
  v1::JobSpec spec;
  jobs::ParseJson(path.string(), ReadText(path, "spec file"), &spec);
  const std::filesystem::path base = path.parent_path();
  if (spec.has_linear_simulation()) {
    ResolveTrackFile(spec.mutable_linear_simulation()->mutable_track(), base);
  }
  if (spec.has_vehicle_simulation()) {
    ResolveTrackFile(spec.mutable_vehicle_simulation()->mutable_track(), base);
  }
  if (spec.has_optimisation() && spec.optimisation().has_case_()) {
    ResolveTrackFile(spec.mutable_optimisation()->mutable_case_()->mutable_track(), base);
  }
  return spec;
}

}  // namespace railstab::client
