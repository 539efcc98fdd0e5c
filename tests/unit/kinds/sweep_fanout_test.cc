// A sweep with a fan-out (KindOptions::point_runner), against scripted
// workers: the files and sweep.csv of points run "on a worker" are those of
// the sweep run here, byte for byte; an attempt worth retrying is sent
// again up to the attempts, then the point runs here; one refused runs
// here at once; a run that failed on the worker is its failed row, not sent
// again; a cancel ends the attempts in flight and writes the rows done.
#include <atomic>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "core/errors.h"
#include "kinds/job_kinds.h"

namespace railstab::jobs {
namespace {

// The context of a job, keeping everything in memory.
class MemoryContext final : public JobContext {
 public:
  MemoryContext() {
    control_.cancel = &cancel;
    control_.on_series = [](const TimeSeries&, std::size_t) {};
    control_.on_progress = [this](double f) {
      std::lock_guard lock(mutex_);
      progress.push_back(f);
    };
  }
  const RunControl& control() const override { return control_; }
  void Log(std::string_view, std::string_view text) override {
    {
      std::lock_guard lock(mutex_);
      logs.emplace_back(text);
    }
    if (on_log) on_log(std::string(text));
  }
  void StreamTimeSeries(const TimeSeries&, std::size_t) override {}
  void StreamParetoFront(const v1::ParetoFront&) override {}
  void WriteResultFile(std::string_view name, const FileWriter& write) override {
    std::ostringstream out;
    write(out);
    std::lock_guard lock(mutex_);
    files[std::string(name)] = out.str();
    order.emplace_back(name);
  }
  void SetSummary(const v1::Summary& s) override { summary = s; }

  std::atomic<bool> cancel{false};
  std::map<std::string, std::string> files;
  std::vector<std::string> order;
  std::vector<std::string> logs;
  std::vector<double> progress;
  std::optional<v1::Summary> summary;
  std::function<void(const std::string&)> on_log;

  bool Logged(const std::string& part) const {
    std::lock_guard lock(mutex_);
    for (const auto& l : logs) {
      if (l.find(part) != std::string::npos) return true;
    }
    return false;
  }

 private:
  RunControl control_;
  mutable std::mutex mutex_;
};

const v1::JobSpec kSweep = ParseJobSpecJson(R"({"name": "unit sweep", "sweep": {
    "base": {"linear_simulation": {"duration": 0.2, "track": {"harmonics": 50}}},
    "grid": [{"field": "linear_simulation.speed", "values": [40, 60, 80]}]}})");

// What a worker does with one attempt of a point.
using Script = std::function<PointAttemptResult(std::size_t attempt_no, const v1::JobSpec& spec)>;

// The point's run, as a worker would do it: the linear simulation kind with
// a context that keeps the files and the summary.
PointAttemptResult RunLikeAWorker(const v1::JobSpec& spec) {
  MemoryContext worker;
  MakeLinearSimulationJob()->Run(spec, ServiceLimits{}, worker);
  PointAttemptResult r;
  for (const auto& name : worker.order) r.files.emplace_back(name, worker.files.at(name));
  r.summary = worker.summary;
  return r;
}

class ScriptedPoints final : public RemotePoints {
 public:
  ScriptedPoints(int attempts, Script script) : attempts_(attempts), script_(std::move(script)) {}
  std::string target() const override { return "scripted"; }
  int in_flight() const override { return 2; }
  int attempts() const override { return attempts_; }
  std::unique_ptr<PointAttempt> Start(const v1::JobSpec& spec, PointAttemptEvents events) override {
    const std::size_t n = started++;
    events.on_start("worker-" + std::to_string(n % 3));
    events.on_progress(0.5);
    events.on_log("info", "scripted");
    events.on_end(script_(n, spec));
    return std::make_unique<Handle>();
  }
  std::atomic<std::size_t> started{0};

 private:
  struct Handle final : PointAttempt {
    void Cancel() override {}
  };
  const int attempts_;
  const Script script_;
};

void RunSweep(MemoryContext& context, std::shared_ptr<RemotePoints> remote) {
  KindOptions options;
  if (remote) options.point_runner = [remote] { return remote; };
  MakeSweepJob(options)->Run(kSweep, ServiceLimits{}, context);
}

const MemoryContext& Reference() {
  static MemoryContext* reference = [] {
    auto* c = new MemoryContext;
    RunSweep(*c, nullptr);
    return c;
  }();
  return *reference;
}

void ExpectSameFiles(const MemoryContext& a, const MemoryContext& b) {
  ASSERT_EQ(a.files.size(), b.files.size());
  for (const auto& [name, bytes] : a.files) {
    ASSERT_TRUE(b.files.count(name)) << name;
    EXPECT_EQ(bytes, b.files.at(name)) << name;
  }
}

TEST(SweepFanout, PointsRunOnWorkersGiveTheFilesOfARunHere) {
  const MemoryContext& reference = Reference();
  ASSERT_TRUE(reference.files.count("sweep.csv"));
  ASSERT_TRUE(reference.files.count("p0002_timeseries.csv"));
  ASSERT_TRUE(reference.files.count("p0002_summary.json"));
  auto remote = std::make_shared<ScriptedPoints>(
      3, [](std::size_t, const v1::JobSpec& spec) { return RunLikeAWorker(spec); });
  MemoryContext fanned;
  RunSweep(fanned, remote);
  ExpectSameFiles(reference, fanned);
  EXPECT_EQ(remote->started, 3u);
  EXPECT_TRUE(fanned.Logged("fan-out to scripted: 3 points run by workers, 0 re-sent, 0 run here"));
  EXPECT_TRUE(fanned.Logged("point 1: running on worker-1 (attempt 1)"));
  EXPECT_TRUE(fanned.Logged("point 2: scripted"));
  for (std::size_t i = 1; i < fanned.progress.size(); ++i) {
    EXPECT_GE(fanned.progress[i], fanned.progress[i - 1]);  // never back
  }
  ASSERT_FALSE(fanned.progress.empty());
  EXPECT_EQ(fanned.progress.back(), 1.0);
}

TEST(SweepFanout, AttemptsWorthRetryingAreSentAgainThenRunHere) {
  const MemoryContext& reference = Reference();
  // Point attempts fail as a dead worker's would; with 2 attempts each point
  // is sent twice, then runs here.
  auto remote = std::make_shared<ScriptedPoints>(2, [](std::size_t, const v1::JobSpec&) {
    PointAttemptResult r;
    r.outcome = PointAttemptResult::Outcome::kRetry;
    r.error = "connection reset (14)";
    // Files of a failed attempt are never written.
    r.files.emplace_back("timeseries.csv", "half a file");
    return r;
  });
  MemoryContext fanned;
  RunSweep(fanned, remote);
  ExpectSameFiles(reference, fanned);
  EXPECT_EQ(remote->started, 6u);
  EXPECT_TRUE(fanned.Logged("fan-out to scripted: 0 points run by workers, 3 re-sent, 3 run here; "
                            "first failure: connection reset (14)"));
}

TEST(SweepFanout, OneFailedAttemptIsSentAgainAndCounted) {
  const MemoryContext& reference = Reference();
  auto remote = std::make_shared<ScriptedPoints>(3, [](std::size_t n, const v1::JobSpec& spec) {
    if (n == 1) {
      PointAttemptResult r;
      r.outcome = PointAttemptResult::Outcome::kRetry;
      r.error = "worker gone";
      return r;
    }
    return RunLikeAWorker(spec);
  });
  MemoryContext fanned;
  RunSweep(fanned, remote);
  ExpectSameFiles(reference, fanned);
  EXPECT_EQ(remote->started, 4u);
  EXPECT_TRUE(fanned.Logged("fan-out to scripted: 3 points run by workers, 1 re-sent, 0 run here"));
}

TEST(SweepFanout, AnAttemptRefusedEverywhereRunsHereAtOnce) {
  const MemoryContext& reference = Reference();
  auto remote = std::make_shared<ScriptedPoints>(5, [](std::size_t, const v1::JobSpec&) {
    PointAttemptResult r;
    r.outcome = PointAttemptResult::Outcome::kRunHere;
    r.error = "unauthenticated (16)";
    return r;
  });
  MemoryContext fanned;
  RunSweep(fanned, remote);
  ExpectSameFiles(reference, fanned);
  EXPECT_EQ(remote->started, 3u);
  EXPECT_TRUE(fanned.Logged("0 points run by workers, 0 re-sent, 3 run here"));
}

TEST(SweepFanout, ARunThatFailedOnTheWorkerIsAFailedRowNotARetry) {
  auto remote = std::make_shared<ScriptedPoints>(3, [](std::size_t, const v1::JobSpec& spec) {
    PointAttemptResult r = RunLikeAWorker(spec);
    if (spec.linear_simulation().speed() == 60) {
      r.files.clear();
      r.summary.reset();
      r.error = "simulation diverged";
    }
    return r;
  });
  MemoryContext fanned;
  RunSweep(fanned, remote);
  EXPECT_EQ(remote->started, 3u);
  const std::string& csv = fanned.files.at("sweep.csv");
  EXPECT_NE(csv.find("\n1,60,failed: simulation diverged"), std::string::npos) << csv;
  EXPECT_FALSE(fanned.files.count("p0001_timeseries.csv"));
  EXPECT_TRUE(fanned.files.count("p0002_timeseries.csv"));
  ASSERT_TRUE(fanned.summary);
  EXPECT_EQ(fanned.summary->sweep().fields().at("failed").number_value(), 1);
  EXPECT_EQ(fanned.summary->sweep().fields().at("succeeded").number_value(), 2);
}

// Attempts that end only when cancelled, as calls in flight would.
class HangingPoints final : public RemotePoints {
 public:
  std::string target() const override { return "hanging"; }
  int in_flight() const override { return 8; }
  int attempts() const override { return 3; }
  std::unique_ptr<PointAttempt> Start(const v1::JobSpec& spec, PointAttemptEvents events) override {
    if (spec.linear_simulation().speed() == 40) {  // point 0 ends
      events.on_end(RunLikeAWorker(spec));
      return std::make_unique<Handle>(nullptr);
    }
    auto shared = std::make_shared<PointAttemptEvents>(std::move(events));
    shared->on_start("worker");
    return std::make_unique<Handle>(shared);
  }

 private:
  struct Handle final : PointAttempt {
    explicit Handle(std::shared_ptr<PointAttemptEvents> e) : events(std::move(e)) {}
    void Cancel() override {
      if (!events) return;
      PointAttemptResult r;
      r.outcome = PointAttemptResult::Outcome::kRetry;
      r.error = "cancelled (1)";
      auto e = std::move(events);
      std::thread([e, r] { e->on_end(r); }).detach();
    }
    std::shared_ptr<PointAttemptEvents> events;
  };
};

TEST(SweepFanout, CancelEndsTheAttemptsInFlightAndWritesTheRowsDone) {
  MemoryContext fanned;
  KindOptions options;
  auto remote = std::make_shared<HangingPoints>();
  options.point_runner = [remote] { return remote; };
  // Cancel once point 0's row is in: its log line.
  fanned.on_log = [&fanned](const std::string& text) {
    if (text.starts_with("point 1 of 3")) fanned.cancel = true;
  };
  EXPECT_THROW(MakeSweepJob(options)->Run(kSweep, ServiceLimits{}, fanned), Cancelled);
  const std::string& csv = fanned.files.at("sweep.csv");
  EXPECT_NE(csv.find("\n0,40,ok"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n1,60,not run"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n2,80,not run"), std::string::npos) << csv;
  EXPECT_TRUE(fanned.files.count("p0000_timeseries.csv"));
  EXPECT_TRUE(fanned.Logged("fan-out to hanging: 1 points run by workers"));
}

}  // namespace
}  // namespace railstab::jobs
