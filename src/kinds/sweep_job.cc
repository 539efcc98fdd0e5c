// The sweep kind (spec.proto, Sweep; docs/api.md "Sweeps"): the base spec
// run once per point, each through its own kind with a context that
// prefixes its result files (pNNNN_<name>, pNNNN_summary.json), maps its
// progress into the sweep's and its log lines ("point N: ..."). Every point
// is built and validated before any runs. A point whose run fails is a row
// with its error (status column) and the sweep goes on; a cancel stops it
// after writing the rows done. sweep.csv: one row per point, the overrides
// and the child summary's scalars. The job's checkpoint (before the first
// point, after every point) says which points ended and how; a restarted
// server runs the others and reads the ended rows' scalars back from their
// pNNNN_summary.json.
//
// Without a fan-out the points run here one after the other. With --fanout
// (KindOptions::point_runner) up to --fanout-in-flight points run at once on
// the worker replicas (RunPoint), each attempt through round_robin; the job
// thread alone writes: a point's files are written through the same
// PointContext, and only once its attempt has ended on the worker, so an
// attempt that fails leaves nothing behind and the names and bytes are a
// local run's. An attempt that failed where another worker may not is sent
// again, up to --fanout-attempts, then the point runs here; a point whose
// run failed on the worker is its failed row, as here. A cancel cancels the
// attempts in flight. An optimisation point on a worker evaluates its
// candidates on that worker; run here, it fans its batches out like any
// optimisation job.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <ostream>

#include <fmt/format.h>
#include <google/protobuf/struct.pb.h>

#include "adapter/spec_json.h"
#include "adapter/struct_value.h"
#include "core/errors.h"
#include "core/read_file.h"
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

// A point's run inside the sweep's context; `on_fraction` gets the point's
// progress fraction (the sweep maps it into its own).
class PointContext final : public JobContext {
 public:
  PointContext(JobContext& parent, std::size_t index, std::function<void(double)> on_fraction)
      : parent_(parent), prefix_(fmt::format("p{:04d}_", index)), index_(index) {
    control_ = parent.control();  // cancel and emergency stop, and whatever else it carries
    control_.on_series = [](const TimeSeries&, std::size_t) {};  // only the CSV files
    control_.on_progress = std::move(on_fraction);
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
  bool ended = false;  // ran to its end (ok or failed), here or on a worker
  std::string status = "not run";
  std::vector<std::pair<std::string, std::string>> scalars;
};

constexpr std::string_view kFailedPrefix = "failed: ";

// "0-3,5,9-11" from the indices where `take` holds, and back.
std::string FormatRanges(std::size_t n, const std::function<bool(std::size_t)>& take) {
  std::string out;
  for (std::size_t i = 0; i < n;) {
    if (!take(i)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n && take(j + 1)) ++j;
    if (!out.empty()) out += ',';
    out += i == j ? fmt::format("{}", i) : fmt::format("{}-{}", i, j);
    i = j + 1;
  }
  return out;
}

std::vector<std::size_t> ParseRanges(std::string_view text, std::size_t n) {
  std::vector<std::size_t> out;
  auto number = [&](std::string_view digits) {
    std::size_t v = 0;
    if (digits.empty() || digits.size() > 9) throw InvalidArgument("sweep checkpoint: bad range list");
    for (const char c : digits) {
      if (c < '0' || c > '9') throw InvalidArgument("sweep checkpoint: bad range list");
      v = v * 10 + static_cast<std::size_t>(c - '0');
    }
    if (v >= n) throw InvalidArgument("sweep checkpoint: a point beyond the sweep");
    return v;
  };
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    const std::size_t dash = item.find('-');
    const std::size_t lo = number(item.substr(0, dash));
    const std::size_t hi = dash == std::string_view::npos ? lo : number(item.substr(dash + 1));
    if (hi < lo) throw InvalidArgument("sweep checkpoint: bad range list");
    for (std::size_t i = lo; i <= hi; ++i) out.push_back(i);
    text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
  }
  return out;
}

// A sweep's points as they run: the rows, and the writes every point makes
// when it ends. Called on the job's thread only.
class SweepRun {
 public:
  SweepRun(const std::vector<SweepPoint>& points, JobContext& context)
      : points_(points), context_(context), rows_(points.size()) {}

  std::size_t size() const { return points_.size(); }
  JobContext& context() { return context_; }

  bool Ended(std::size_t i) const { return rows_[i].ended; }
  std::size_t ended() const { return done_; }

  // The job's checkpoint: which points ended and how, so that a restarted
  // server goes on with the others (docs/api.md, "Sweeps"). Their scalars
  // are not in it: Restore reads them back from the pNNNN_summary.json the
  // points wrote. Saved once before the first point and after every point.
  void SaveCheckpoint() {
    google::protobuf::Struct c;
    auto& f = *c.mutable_fields();
    f["points"].set_number_value(static_cast<double>(size()));
    f["ok"].set_string_value(
        FormatRanges(size(), [&](std::size_t i) { return rows_[i].ended && rows_[i].status == "ok"; }));
    auto& failed = *f["failed"].mutable_struct_value()->mutable_fields();
    for (std::size_t i = 0; i < size(); ++i) {
      if (rows_[i].ended && rows_[i].status != "ok") {
        failed[fmt::format("{}", i)].set_string_value(rows_[i].status.substr(kFailedPrefix.size()));
      }
    }
    context_.SaveCheckpoint(done_ == 0 ? -1 : static_cast<std::int64_t>(done_), ToJson(c, false), {});
  }

  // The rows of a checkpoint; a point that ended ok without a summary file
  // left (a folder cleaned by hand) runs again.
  void Restore(const std::string& text) {
    google::protobuf::Struct c;
    ParseJson("sweep checkpoint", text, &c);
    const auto& f = c.fields();
    const auto points = f.find("points");
    if (points == f.end() || points->second.number_value() != static_cast<double>(size())) {
      throw InvalidArgument("sweep checkpoint: made for another number of points");
    }
    std::vector<std::pair<std::size_t, std::optional<std::string>>> ended;
    if (const auto ok = f.find("ok"); ok != f.end()) {
      for (const std::size_t i : ParseRanges(ok->second.string_value(), size())) ended.emplace_back(i, std::nullopt);
    }
    if (const auto failed = f.find("failed"); failed != f.end()) {
      for (const auto& [key, message] : failed->second.struct_value().fields()) {
        const auto index = ParseRanges(key, size());
        if (index.size() != 1) throw InvalidArgument("sweep checkpoint: bad failed point");
        ended.emplace_back(index.front(), message.string_value());
      }
    }
    for (const auto& [i, error] : ended) {
      Row& row = rows_[i];
      const std::string name = fmt::format("p{:04d}_summary.json", i);
      const std::filesystem::path path = context_.ResultPath(name);
      if (const auto json = path.empty() ? std::nullopt : ReadFileBytes(path)) {
        row.scalars = SummaryScalarsFromJson(name, *json);
      } else if (!error) {
        continue;  // runs again
      }
      row.ended = true;
      row.status = error ? fmt::format("{}{}", kFailedPrefix, *error) : "ok";
      ++done_;
      if (error) ++failed_;
    }
  }

  // Ends point `i`: its row (ok, or failed with `error`), its summary file,
  // the progress, the log line and the checkpoint.
  void End(std::size_t i, PointContext& child, const std::optional<std::string>& error,
           double progress) {
    if (error) {
      rows_[i].status = fmt::format("{}{}", kFailedPrefix, *error);
      ++failed_;
      context_.Log("warn", fmt::format("point {} ({}) failed: {}", i, DescribePoint(points_[i]),
                                       *error));
    } else {
      rows_[i].status = "ok";
    }
    if (child.summary()) {
      if (const auto* message = KindSummary(*child.summary())) {
        rows_[i].scalars = SummaryScalars(*message);
        context_.WriteResultFile(child.prefix() + "summary.json", [&](std::ostream& out) {
          out << ToJson(*message) << '\n';
        });
      }
    }
    rows_[i].ended = true;
    ++done_;
    context_.control().ReportProgress(progress);
    context_.Log("info", fmt::format("point {} of {} ({}): {}", i + 1, size(),
                                     DescribePoint(points_[i]), rows_[i].status));
    SaveCheckpoint();
  }

  // Runs point `i` here through `kind`, then ends it.
  // `progress_after`: the sweep's progress once it is done.
  void RunHere(std::size_t i, const JobKind& kind, const v1::JobSpec& spec,
               const ServiceLimits& limits, const std::function<void(double)>& on_fraction,
               const std::function<double()>& progress_after) {
    PointContext child(context_, i, on_fraction);
    std::optional<std::string> error;
    try {
      kind.Run(spec, limits, child);
    } catch (const Cancelled&) {
      throw;
    } catch (const std::exception& e) {
      error = e.what();
    }
    End(i, child, error, progress_after());
  }

  // sweep.csv and the sweep's summary, with the rows done so far.
  void Finish() {
    WriteCsv();
    v1::Summary summary;
    auto& fields = *summary.mutable_sweep()->mutable_fields();
    fields["points"] = StructNumber(static_cast<double>(size()));
    fields["succeeded"] = StructNumber(static_cast<double>(done_ - failed_));
    fields["failed"] = StructNumber(static_cast<double>(failed_));
    context_.SetSummary(summary);
  }

 private:
  void WriteCsv() {
    std::vector<std::string> fields, scalars;
    auto add = [](std::vector<std::string>& names, const std::string& name) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    };
    for (const SweepPoint& p : points_) {
      for (const SweepOverride& o : p) add(fields, o.field);
    }
    for (const Row& r : rows_) {
      for (const auto& [name, value] : r.scalars) add(scalars, name);
    }
    context_.WriteResultFile("sweep.csv", [&](std::ostream& out) {
      out << "point";
      for (const auto& f : fields) out << ',' << CsvCell(f);
      out << ",status";
      for (const auto& s : scalars) out << ',' << CsvCell(s);
      out << '\n';
      for (std::size_t i = 0; i < points_.size(); ++i) {
        out << i;
        for (const auto& f : fields) {
          std::string cell;
          for (const SweepOverride& o : points_[i]) {
            if (o.field == f) cell = FormatValue(o.value);
          }
          out << ',' << CsvCell(cell);
        }
        out << ',' << CsvCell(rows_[i].status);
        for (const auto& s : scalars) {
          std::string cell;
          for (const auto& [name, value] : rows_[i].scalars) {
            if (name == s) cell = value;
          }
          out << ',' << CsvCell(cell);
        }
        out << '\n';
      }
    });
  }

  const std::vector<SweepPoint>& points_;
  JobContext& context_;
  std::vector<Row> rows_;
  std::size_t done_ = 0, failed_ = 0;
};

// The points on the workers of `remote`, up to its in_flight at once; the
// job's thread starts the attempts, takes what they report from a queue and
// runs here the points the workers could not.
class FannedOutSweep {
 public:
  FannedOutSweep(SweepRun& run, RemotePoints& remote, const std::vector<v1::JobSpec>& specs,
                 const JobKindRegistry& kinds, const ServiceLimits& limits)
      : run_(run), remote_(remote), specs_(specs), kinds_(kinds), limits_(limits),
        fraction_(specs.size(), 0.0) {}

  void Run() {
    const RunControl& control = run_.context().control();
    for (std::size_t i = 0; i < specs_.size(); ++i) {
      if (run_.Ended(i)) {
        fraction_[i] = 1;  // before a restart
      } else {
        pending_.emplace_back(i, 0);
      }
    }
    remaining_ = pending_.size();
    reported_ = Total();
    try {
      while (remaining_ > 0) {
        control.ThrowIfCancelled();
        while (live_.size() < static_cast<std::size_t>(remote_.in_flight()) && !pending_.empty()) {
          const auto [index, attempt] = pending_.front();
          pending_.pop_front();
          Start(index, attempt);
        }
        if (!here_.empty()) {
          const std::size_t i = here_.front();
          here_.pop_front();
          fraction_[i] = 0;
          run_.RunHere(
              i, kinds_.Find(specs_[i]), specs_[i], limits_, [this, i](double f) { Advance(i, f); },
              [this, i] { return Completed(i); });
          ++local_;
          --remaining_;
          continue;
        }
        {
          std::unique_lock lock(mutex_);
          wake_.wait_for(lock, std::chrono::milliseconds(20), [&] { return !inbox_.empty(); });
          taken_.insert(taken_.end(), std::make_move_iterator(inbox_.begin()),
                        std::make_move_iterator(inbox_.end()));
          inbox_.clear();
        }
        while (!taken_.empty()) {
          Event e = std::move(taken_.front());
          taken_.pop_front();
          Handle(e);
        }
      }
    } catch (...) {
      Drain();
      Report();
      throw;
    }
    Report();
  }

 private:
  struct Event {
    std::uint64_t key = 0;
    enum class Type { kStart, kProgress, kLog, kEnd } type = Type::kProgress;
    double fraction = 0;
    std::string level, text;  // kStart: text is the worker
    PointAttemptResult result;
  };
  struct Live {
    std::size_t index = 0;
    int attempt = 0;  // 0-based
    std::unique_ptr<PointAttempt> handle;
  };

  void Push(Event e) {
    std::lock_guard lock(mutex_);
    inbox_.push_back(std::move(e));
    wake_.notify_one();
  }

  void Start(std::size_t index, int attempt) {
    const std::uint64_t key = next_key_++;
    PointAttemptEvents events;
    // Every report of this attempt is an Event with its key, queued for the
    // job's thread.
    auto event = [key](Event::Type type) {
      Event e;
      e.key = key;
      e.type = type;
      return e;
    };
    events.on_start = [this, event](const std::string& worker) {
      Event e = event(Event::Type::kStart);
      e.text = worker;
      Push(std::move(e));
    };
    events.on_progress = [this, event](double fraction) {
      Event e = event(Event::Type::kProgress);
      e.fraction = fraction;
      Push(std::move(e));
    };
    events.on_log = [this, event](const std::string& level, const std::string& text) {
      Event e = event(Event::Type::kLog);
      e.level = level;
      e.text = text;
      Push(std::move(e));
    };
    events.on_end = [this, event](PointAttemptResult result) {
      Event e = event(Event::Type::kEnd);
      e.result = std::move(result);
      Push(std::move(e));
    };
    Live& live = live_[key];
    live.index = index;
    live.attempt = attempt;
    try {
      live.handle = remote_.Start(specs_[index], std::move(events));
    } catch (...) {
      live_.erase(key);
      throw;
    }
  }

  void Handle(Event& e) {
    const auto it = live_.find(e.key);
    if (it == live_.end()) return;
    const std::size_t i = it->second.index;
    const int attempt = it->second.attempt;
    switch (e.type) {
      case Event::Type::kStart:
        run_.context().Log("info", fmt::format("point {}: running on {} (attempt {})", i, e.text,
                                               attempt + 1));
        return;
      case Event::Type::kProgress:
        Advance(i, e.fraction);
        return;
      case Event::Type::kLog: {
        PointContext child(run_.context(), i, [](double) {});
        child.Log(e.level, e.text);
        return;
      }
      case Event::Type::kEnd:
        break;
    }
    live_.erase(it);  // on_end has returned
    PointAttemptResult& r = e.result;
    if (r.outcome == PointAttemptResult::Outcome::kRan) {
      PointContext child(run_.context(), i, [](double) {});
      for (const auto& [name, bytes] : r.files) {
        child.WriteResultFile(name, [&bytes](std::ostream& out) {
          out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        });
      }
      if (r.summary) child.SetSummary(*r.summary);
      std::optional<std::string> error;
      if (!r.error.empty()) error = r.error;
      run_.End(i, child, error, Completed(i));
      ++remote_points_;
      --remaining_;
      return;
    }
    if (first_error_.empty()) first_error_ = r.error;
    Advance(i, 0);
    if (r.outcome == PointAttemptResult::Outcome::kRetry && attempt + 1 < remote_.attempts()) {
      run_.context().Log("info", fmt::format("point {}: attempt {} failed ({}), sent again", i,
                                             attempt + 1, r.error));
      pending_.emplace_front(i, attempt + 1);
      ++resent_;
    } else {
      run_.context().Log("info", fmt::format("point {}: attempt {} failed ({}), runs here", i,
                                             attempt + 1, r.error));
      here_.push_back(i);
    }
  }

  // Point i is at `f` of its run: the sweep's progress is the mean over the
  // points, never going back (a point sent again starts over).
  void Advance(std::size_t i, double f) {
    fraction_[i] = std::clamp(f, 0.0, 1.0);
    const double now = Total();
    if (now > reported_) {
      reported_ = now;
      run_.context().control().ReportProgress(now);
    }
  }
  // The sweep's progress once point i is done.
  double Completed(std::size_t i) {
    fraction_[i] = 1;
    reported_ = std::max(reported_, Total());
    return reported_;
  }
  double Total() const {
    double sum = 0;
    for (const double f : fraction_) sum += f;
    return sum / static_cast<double>(fraction_.size());
  }

  // Cancels the attempts in flight and waits until each has ended.
  void Drain() {
    for (const Event& e : taken_) {
      if (e.type == Event::Type::kEnd) live_.erase(e.key);
    }
    taken_.clear();
    for (auto& [key, live] : live_) {
      if (live.handle) live.handle->Cancel();
    }
    std::unique_lock lock(mutex_);
    while (!live_.empty()) {
      wake_.wait(lock, [&] { return !inbox_.empty(); });
      while (!inbox_.empty()) {
        const Event e = std::move(inbox_.front());
        inbox_.pop_front();
        if (e.type == Event::Type::kEnd) live_.erase(e.key);
      }
    }
  }

  void Report() {
    run_.context().Log(
        "info", fmt::format("fan-out to {}: {} points run by workers, {} re-sent, {} run here{}",
                            remote_.target(), remote_points_, resent_, local_,
                            first_error_.empty() ? "" : "; first failure: " + first_error_));
  }

  SweepRun& run_;
  RemotePoints& remote_;
  const std::vector<v1::JobSpec>& specs_;
  const JobKindRegistry& kinds_;
  const ServiceLimits& limits_;
  std::vector<double> fraction_;  // of each point
  double reported_ = 0;
  std::deque<std::pair<std::size_t, int>> pending_;  // point, attempts made
  std::deque<std::size_t> here_;                     // points to run here
  std::map<std::uint64_t, Live> live_;               // attempts started, not ended
  std::uint64_t next_key_ = 0;
  std::size_t remaining_ = 0;
  std::size_t remote_points_ = 0, resent_ = 0, local_ = 0;
  std::string first_error_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Event> inbox_;  // guarded by mutex_
  std::deque<Event> taken_;  // from the inbox, not handled yet
};

class SweepJob final : public JobKind {
 public:
  explicit SweepJob(const KindOptions& options) : point_runner_(options.point_runner) {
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
    SweepRun run(points, context);
    if (const auto checkpoint = context.LoadCheckpoint()) {
      run.Restore(*checkpoint);
      context.Log("info", fmt::format("resumed from the checkpoint: {} of {} points had ended", run.ended(), n));
    } else {
      run.SaveCheckpoint();  // resumable from the start
    }
    const std::shared_ptr<RemotePoints> remote = point_runner_ ? point_runner_() : nullptr;
    try {
      if (remote) {
        FannedOutSweep(run, *remote, specs, children_, limits).Run();
      } else {
        for (std::size_t i = 0; i < n; ++i) {
          if (run.Ended(i)) continue;  // before a restart
          context.control().ThrowIfCancelled();
          const double count = static_cast<double>(n);
          run.RunHere(
              i, children_.Find(specs[i]), specs[i], limits,
              [&context, i, count](double fraction) {
                context.control().ReportProgress((static_cast<double>(i) + fraction) / count);
              },
              [i, count] { return static_cast<double>(i + 1) / count; });
        }
      }
    } catch (const Cancelled&) {
      run.Finish();
      throw;
    }
    run.Finish();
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

  std::function<std::shared_ptr<RemotePoints>()> point_runner_;
  JobKindRegistry children_;
};

}  // namespace

std::unique_ptr<JobKind> MakeSweepJob(const KindOptions& options) {
  return std::make_unique<SweepJob>(options);
}

}  // namespace railstab::jobs
