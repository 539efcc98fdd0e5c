// The sweep kind (spec.proto, Sweep; docs/api.md "Sweeps"): the base spec
// run once per point, one after the other, each through its own kind with a
// context that prefixes its result files (pNNNN_<name>, pNNNN_summary.json),
// maps its progress into the sweep's and its log lines ("point N: ...").
// Every point is built and validated before any runs. A point whose run
// fails is a row with its error (status column) and the sweep goes on; a
// cancel stops it after writing the rows done. sweep.csv: one row per point,
// the overrides and the child summary's scalars. An optimisation point fans
// its batches out like any optimisation job (--fanout); the points
// themselves run on this server.
#include <algorithm>

#include <fmt/format.h>

#include "adapter/spec_json.h"
#include "adapter/struct_value.h"
#include "core/errors.h"
#include "kinds/job_kinds.h"
#include "kinds/sweep_points.h"

namespace railstab::jobs {
namespace {

constexpr std::string_view kSweep = "sweep";

std::string CsvCell(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

// A point's run inside the sweep's context.
class PointContext final : public JobContext {
 public:
  PointContext(JobContext& parent, std::size_t index, std::size_t count)
      : parent_(parent), prefix_(fmt::format("p{:04d}_", index)), index_(index) {
    control_ = parent.control();  // cancel and emergency stop, and whatever else it carries
    control_.on_series = [](const TimeSeries&, std::size_t) {};  // only the CSV files
    control_.on_progress = [this, count](double fraction) {
      parent_.control().ReportProgress((static_cast<double>(index_) + fraction) /
                                       static_cast<double>(count));
    };
  }

  const RunControl& control() const override { return control_; }
  void Log(std::string_view level, std::string_view text) override {
    parent_.Log(level, fmt::format("point {}: {}", index_, text));
  }
  void StreamTimeSeries(const TimeSeries&, std::size_t) override {}  // only the CSV files
  void StreamParetoFront(const v1::ParetoFront&) override {}
  void WriteResultFile(std::string_view name, const FileWriter& write) override {
    parent_.WriteResultFile(prefix_ + std::string(name), write);
  }
  void SetSummary(const v1::Summary& summary) override { summary_ = summary; }
  std::string job_id() const override { return parent_.job_id(); }
  std::filesystem::path ResultPath(std::string_view name) override {
    return parent_.ResultPath(prefix_ + std::string(name));
  }

  const std::optional<v1::Summary>& summary() const { return summary_; }
  const std::string& prefix() const { return prefix_; }

 private:
  JobContext& parent_;
  const std::string prefix_;
  const std::size_t index_;
  RunControl control_;
  std::optional<v1::Summary> summary_;
};

// The kind's own summary message inside a Summary (null when unset).
const google::protobuf::Message* KindSummary(const v1::Summary& summary) {
  const auto* oneof = v1::Summary::descriptor()->FindOneofByName("kind");
  const auto* field = summary.GetReflection()->GetOneofFieldDescriptor(summary, oneof);
  return field ? &summary.GetReflection()->GetMessage(summary, field) : nullptr;
}

struct Row {
  std::string status = "not run";
  std::vector<std::pair<std::string, std::string>> scalars;
};

class SweepJob final : public JobKind {
 public:
  explicit SweepJob(const KindOptions& options) {
    children_.Add(MakeLinearSimulationJob());
    children_.Add(MakeLinearAnalysisJob());
    children_.Add(MakeOptimisationJob(options));
    children_.Add(MakeVehicleSimulationJob());
    children_.Add(MakeVehicleAnalysisJob());
    children_.Add(MakeActuatorStudyJob());
    // Without the rigs: a delay identification on a rig is real time on
    // hardware, never a sweep's point (refused in Points).
    children_.Add(MakeDelayIdentificationJob(KindOptions{}));
  }

  std::string_view name() const override { return kSweep; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    Points(spec, limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits,
           JobContext& context) const override {
    const auto prepared = Points(spec, limits);
    const std::vector<SweepPoint>& points = prepared.first;
    const std::vector<v1::JobSpec>& specs = prepared.second;
    const std::size_t n = points.size();
    context.Log("info", fmt::format("sweep of {} points over {}", n, KindName(spec.sweep().base())));
    std::vector<Row> rows(n);
    std::size_t done = 0, failed = 0;
    auto finish = [&] {
      WriteCsv(points, rows, context);
      v1::Summary summary;
      auto& fields = *summary.mutable_sweep()->mutable_fields();
      fields["points"] = StructNumber(static_cast<double>(n));
      fields["succeeded"] = StructNumber(static_cast<double>(done - failed));
      fields["failed"] = StructNumber(static_cast<double>(failed));
      context.SetSummary(summary);
    };
    try {
      for (std::size_t i = 0; i < n; ++i) {
        context.control().ThrowIfCancelled();
        PointContext child(context, i, n);
        try {
          children_.Find(specs[i]).Run(specs[i], limits, child);
          rows[i].status = "ok";
        } catch (const Cancelled&) {
          throw;
        } catch (const std::exception& e) {
          rows[i].status = fmt::format("failed: {}", e.what());
          ++failed;
          context.Log("warn", fmt::format("point {} ({}) failed: {}", i,
                                          DescribePoint(points[i]), e.what()));
        }
        if (child.summary()) {
          if (const auto* message = KindSummary(*child.summary())) {
            rows[i].scalars = SummaryScalars(*message);
            context.WriteResultFile(child.prefix() + "summary.json", [&](std::ostream& out) {
              out << ToJson(*message) << '\n';
            });
          }
        }
        ++done;
        context.control().ReportProgress(static_cast<double>(i + 1) / static_cast<double>(n));
        context.Log("info", fmt::format("point {} of {} ({}): {}", i + 1, n,
                                        DescribePoint(points[i]), rows[i].status));
      }
    } catch (const Cancelled&) {
      finish();
      throw;
    }
    finish();
  }

 private:
  std::pair<std::vector<SweepPoint>, std::vector<v1::JobSpec>> Points(
      const v1::JobSpec& spec, const ServiceLimits& limits) const {
    const v1::Sweep& sweep = spec.sweep();
    if (!sweep.has_base()) throw InvalidArgument("sweep.base: required (a spec of another kind)");
    const std::string kind = KindName(sweep.base());
    if (kind.empty()) throw InvalidArgument("sweep.base: names no job kind");
    if (kind == kSweep) throw InvalidArgument("sweep.base: a sweep cannot sweep a sweep");
    if (kind == "hil_session") {
      throw InvalidArgument("sweep.base: a hil_session runs on a rig in real time, not in a sweep");
    }
    std::vector<SweepPoint> points = ExpandSweep(sweep);
    std::vector<v1::JobSpec> specs;
    specs.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string what = fmt::format("sweep point {}", i);
      v1::JobSpec child = ApplyOverrides(sweep.base(), points[i], what);
      child.set_name(fmt::format("{} [{}]", spec.name(), DescribePoint(points[i])));
      if (child.has_hil_delay_identification() && !child.hil_delay_identification().rig().empty()) {
        throw InvalidArgument(fmt::format("{} ({}): hil_delay_identification.rig: a delay identification on a rig "
                                          "runs in real time on its hardware, not in a sweep",
                                          what, DescribePoint(points[i])));
      }
      try {
        children_.Find(child).Validate(child, limits);
      } catch (const InvalidArgument& e) {
        throw InvalidArgument(fmt::format("{} ({}): {}", what, DescribePoint(points[i]), e.what()));
      } catch (const ResourceExhausted& e) {
        throw ResourceExhausted(fmt::format("{} ({}): {}", what, DescribePoint(points[i]), e.what()));
      }
      specs.push_back(std::move(child));
    }
    return {std::move(points), std::move(specs)};
  }

  static void WriteCsv(const std::vector<SweepPoint>& points, const std::vector<Row>& rows,
                       JobContext& context) {
    std::vector<std::string> fields, scalars;
    auto add = [](std::vector<std::string>& names, const std::string& name) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    };
    for (const SweepPoint& p : points) {
      for (const SweepOverride& o : p) add(fields, o.field);
    }
    for (const Row& r : rows) {
      for (const auto& [name, value] : r.scalars) add(scalars, name);
    }
    context.WriteResultFile("sweep.csv", [&](std::ostream& out) {
      out << "point";
      for (const auto& f : fields) out << ',' << CsvCell(f);
      out << ",status";
      for (const auto& s : scalars) out << ',' << CsvCell(s);
      out << '\n';
      for (std::size_t i = 0; i < points.size(); ++i) {
        out << i;
        for (const auto& f : fields) {
          std::string cell;
          for (const SweepOverride& o : points[i]) {
            if (o.field == f) cell = FormatValue(o.value);
          }
          out << ',' << CsvCell(cell);
        }
        out << ',' << CsvCell(rows[i].status);
        for (const auto& s : scalars) {
          std::string cell;
          for (const auto& [name, value] : rows[i].scalars) {
            if (name == s) cell = value;
          }
          out << ',' << CsvCell(cell);
        }
        out << '\n';
      }
    });
  }

  JobKindRegistry children_;
};

}  // namespace

std::unique_ptr<JobKind> MakeSweepJob(const KindOptions& options) {
  return std::make_unique<SweepJob>(options);
}

}  // namespace railstab::jobs
