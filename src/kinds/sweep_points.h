// The points of a sweep (spec.proto, Sweep): the explicit override sets
// combined with the grid's cartesian product, and one point's spec, the base
// with its overrides applied through the spec's JSON form (so a field path
// names exactly what the JSON spec would, and protobuf's parser names a
// wrong one). Pure functions: the sweep kind (sweep_job.cc) and its tests.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <google/protobuf/struct.pb.h>

#include "railstab/v1/spec.pb.h"

namespace railstab::jobs {

constexpr std::size_t kMaxSweepPoints = 10000;

struct SweepOverride {
  std::string field;  // "linear_simulation.speed"
  google::protobuf::Value value;
};
using SweepPoint = std::vector<SweepOverride>;

// Every point in order: for each explicit set (or one empty set when there
// are none), every grid combination, the first axis varying slowest.
// InvalidArgument naming the field (sweep.grid[1].values, ...) for an empty
// path or axis, a field set twice in one point; ResourceExhausted beyond
// `max_points`.
std::vector<SweepPoint> ExpandSweep(const v1::Sweep& sweep,
                                    std::size_t max_points = kMaxSweepPoints);

// `base` with `point` applied. A path must start with the base's kind
// ("linear_simulation.") and may only pass through messages; InvalidArgument
// names the point (`what`, e.g. "sweep point 3") and the field.
v1::JobSpec ApplyOverrides(const v1::JobSpec& base, const SweepPoint& point,
                           const std::string& what);

// A value as a CSV cell or in a message: numbers shortest round-trip,
// strings as they are, true/false, null, anything else as compact JSON.
std::string FormatValue(const google::protobuf::Value& value);
// "linear_simulation.speed=50, linear_simulation.track.seed=2"
std::string DescribePoint(const SweepPoint& point);

// The numeric and boolean leaves of a message's JSON form, nested names
// joined by '.', sorted by name (lists and strings are left out): the
// summary columns of sweep.csv.
std::vector<std::pair<std::string, std::string>> SummaryScalars(
    const google::protobuf::Message& summary);
// The same from a summary's JSON form (a point's pNNNN_summary.json);
// throws InvalidArgument naming `what` when it is not a JSON object.
std::vector<std::pair<std::string, std::string>> SummaryScalarsFromJson(
    std::string_view what, std::string_view json);

}  // namespace railstab::jobs
