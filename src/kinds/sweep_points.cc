#include "kinds/sweep_points.h"

#include <algorithm>
#include <set>

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include "adapter/spec_json.h"
#include "core/errors.h"
#include "runner/job_kind.h"

namespace railstab::jobs {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

std::vector<std::string> SplitPath(const std::string& field) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = field.find('.', start);
    parts.push_back(field.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

void CheckPath(const std::string& where, const std::string& field) {
  if (field.empty()) throw InvalidArgument(where + ": required (a field path such as linear_simulation.speed)");
  for (const std::string& part : SplitPath(field)) {
    if (part.empty()) {
      throw InvalidArgument(fmt::format("{}: '{}' has an empty part", where, field));
    }
  }
}

std::string ToJsonText(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) throw std::runtime_error("JSON printing failed: " + std::string(status.message()));
  return json;
}

void Flatten(const std::string& prefix, const Struct& s,
             std::vector<std::pair<std::string, std::string>>& out) {
  std::vector<std::string> keys;
  for (const auto& entry : s.fields()) keys.push_back(entry.first);
  std::sort(keys.begin(), keys.end());  // a Struct's map has no order of its own
  for (const std::string& key : keys) {
    const Value& value = s.fields().at(key);
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    switch (value.kind_case()) {
      case Value::kNumberValue:
      case Value::kBoolValue:
        out.emplace_back(name, FormatValue(value));
        break;
      case Value::kStructValue:
        Flatten(name, value.struct_value(), out);
        break;
      default:
        break;
    }
  }
}

}  // namespace

std::vector<SweepPoint> ExpandSweep(const v1::Sweep& sweep, std::size_t max_points) {
  if (sweep.points_size() == 0 && sweep.grid_size() == 0) {
    throw InvalidArgument("sweep: give points (override sets) or grid (axes), or both");
  }
  std::size_t total = std::max(1, sweep.points_size());
  for (int a = 0; a < sweep.grid_size(); ++a) {
    const auto& axis = sweep.grid(a);
    CheckPath(fmt::format("sweep.grid[{}].field", a), axis.field());
    if (axis.values_size() == 0) {
      throw InvalidArgument(fmt::format("sweep.grid[{}].values: at least one value for {}", a,
                                        axis.field()));
    }
    const std::size_t n = static_cast<std::size_t>(axis.values_size());
    if (total > max_points / n) {
      throw ResourceExhausted(
          fmt::format("sweep: more than {} points (the grid's product), at most {}", max_points,
                      max_points));
    }
    total *= n;
  }
  if (total > max_points) {
    throw ResourceExhausted(fmt::format("sweep: {} points, at most {}", total, max_points));
  }
  for (int p = 0; p < sweep.points_size(); ++p) {
    for (int o = 0; o < sweep.points(p).overrides_size(); ++o) {
      CheckPath(fmt::format("sweep.points[{}].overrides[{}].field", p, o),
                sweep.points(p).overrides(o).field());
    }
  }
  std::vector<SweepPoint> sets;
  if (sweep.points_size() == 0) {
    sets.emplace_back();
  } else {
    for (const auto& point : sweep.points()) {
      SweepPoint set;
      for (const auto& o : point.overrides()) set.push_back({o.field(), o.value()});
      sets.push_back(std::move(set));
    }
  }
  std::vector<SweepPoint> out;
  out.reserve(total);
  std::vector<int> index(static_cast<std::size_t>(sweep.grid_size()), 0);
  for (const SweepPoint& set : sets) {
    std::fill(index.begin(), index.end(), 0);
    for (;;) {
      SweepPoint point = set;
      for (int a = 0; a < sweep.grid_size(); ++a) {
        point.push_back({sweep.grid(a).field(), sweep.grid(a).values(index[static_cast<std::size_t>(a)])});
      }
      std::set<std::string> seen;
      for (const SweepOverride& o : point) {
        if (!seen.insert(o.field).second) {
          throw InvalidArgument(fmt::format("sweep point {}: {} is set twice", out.size(), o.field));
        }
      }
      out.push_back(std::move(point));
      // Next grid combination: the last axis varies fastest.
      int a = sweep.grid_size() - 1;
      for (; a >= 0; --a) {
        auto& i = index[static_cast<std::size_t>(a)];
        if (++i < sweep.grid(a).values_size()) break;
        i = 0;
      }
      if (a < 0) break;
    }
  }
  return out;
}

v1::JobSpec ApplyOverrides(const v1::JobSpec& base, const SweepPoint& point,
                           const std::string& what) {
  const std::string kind = KindName(base);
  Struct root;
  if (const auto status =
          google::protobuf::util::JsonStringToMessage(ToJsonText(base), &root);
      !status.ok()) {
    throw std::runtime_error("JSON round trip failed: " + std::string(status.message()));
  }
  for (const SweepOverride& o : point) {
    const std::vector<std::string> parts = SplitPath(o.field);
    if (parts.size() < 2 || parts[0] != kind) {
      throw InvalidArgument(fmt::format("{}: field {}: must start with the base's kind, '{}.'",
                                        what, o.field, kind));
    }
    Struct* s = &root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      Value& next = (*s->mutable_fields())[parts[i]];
      if (next.kind_case() == Value::KIND_NOT_SET) next.mutable_struct_value();
      if (next.kind_case() != Value::kStructValue) {
        throw InvalidArgument(fmt::format("{}: field {}: {} is not a message", what, o.field,
                                          fmt::join(parts.begin(), parts.begin() + i + 1, ".")));
      }
      s = next.mutable_struct_value();
    }
    (*s->mutable_fields())[parts.back()] = o.value;
  }
  v1::JobSpec spec;
  google::protobuf::util::JsonParseOptions options;
  const auto status =
      google::protobuf::util::JsonStringToMessage(ToJsonText(root), &spec, options);
  if (!status.ok()) {
    throw InvalidArgument(fmt::format("{} ({}): {}", what, DescribePoint(point),
                                      std::string(status.message())));
  }
  return spec;
}

std::string FormatValue(const Value& value) {
  switch (value.kind_case()) {
    case Value::kNumberValue:
      return fmt::format("{}", value.number_value());
    case Value::kStringValue:
      return value.string_value();
    case Value::kBoolValue:
      return value.bool_value() ? "true" : "false";
    case Value::kNullValue:
    case Value::KIND_NOT_SET:
      return "null";
    default:
      return ToJsonText(value);
  }
}

std::string DescribePoint(const SweepPoint& point) {
  std::string text;
  for (const SweepOverride& o : point) {
    if (!text.empty()) text += ", ";
    text += o.field + "=" + FormatValue(o.value);
  }
  return text.empty() ? "the base spec" : text;
}

std::vector<std::pair<std::string, std::string>> SummaryScalars(
    const google::protobuf::Message& summary) {
  return SummaryScalarsFromJson("summary", ToJson(summary, false));
}

std::vector<std::pair<std::string, std::string>> SummaryScalarsFromJson(
    std::string_view what, std::string_view json) {
  Struct s;
  ParseJson(what, json, &s);
  std::vector<std::pair<std::string, std::string>> out;
  Flatten("", s, out);
  return out;
}

}  // namespace railstab::jobs
