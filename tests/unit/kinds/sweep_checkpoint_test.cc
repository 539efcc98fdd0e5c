// A sweep's checkpoint (docs/api.md, "Sweeps"): a sweep stopped after some
// points and run again from its last checkpoint runs only the points that
// had not ended and ends with the files of an uninterrupted run, byte for
// byte; a failed point stays its failed row; a point whose summary file is
// gone runs again; with a fan-out only the points not ended are sent; a
// checkpoint that does not fit the sweep is refused by name.
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "core/errors.h"
#include "kinds/job_kinds.h"

namespace railstab::jobs {
namespace {

namespace fs = std::filesystem;

// A job's context with a folder on disk and a checkpoint kept in memory, as
// the runner's CheckpointingJobContext keeps it in the store.
class FolderContext final : public JobContext {
 public:
  explicit FolderContext(fs::path folder, std::optional<std::string> checkpoint = std::nullopt)
      : folder_(std::move(folder)), loaded_(std::move(checkpoint)) {
    fs::create_directories(folder_);
    control_.cancel = &cancel;
    control_.on_series = [](const TimeSeries&, std::size_t) {};
    control_.on_progress = [this](double f) { progress.push_back(f); };
  }
  const RunControl& control() const override { return control_; }
  void Log(std::string_view, std::string_view text) override {
    logs.emplace_back(text);
    if (on_log) on_log(std::string(text));
  }
  void StreamTimeSeries(const TimeSeries&, std::size_t) override {}
  void StreamParetoFront(const v1::ParetoFront&) override {}
  void WriteResultFile(std::string_view name, const FileWriter& write) override {
    std::ofstream out(folder_ / std::string(name), std::ios::binary);
    write(out);
  }
  void SetSummary(const v1::Summary&) override {}
  fs::path ResultPath(std::string_view name) override { return folder_ / std::string(name); }
  std::optional<std::string> LoadCheckpoint() override { return loaded_; }
  void SaveCheckpoint(std::int64_t step, std::string checkpoint, std::vector<v1::JobEvent>) override {
    saved.emplace_back(step, std::move(checkpoint));
  }

  bool Logged(const std::string& part) const {
    for (const auto& l : logs) {
      if (l.find(part) != std::string::npos) return true;
    }
    return false;
  }
  std::map<std::string, std::string> Files() const {
    std::map<std::string, std::string> out;
    for (const auto& entry : fs::directory_iterator(folder_)) {
      std::ifstream in(entry.path(), std::ios::binary);
      std::stringstream bytes;
      bytes << in.rdbuf();
      out[entry.path().filename().string()] = bytes.str();
    }
    return out;
  }

  std::atomic<bool> cancel{false};
  std::vector<std::string> logs;
  std::vector<double> progress;
  std::vector<std::pair<std::int64_t, std::string>> saved;
  std::function<void(const std::string&)> on_log;

 private:
  fs::path folder_;
  std::optional<std::string> loaded_;
  RunControl control_;
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

const v1::JobSpec kSweep = ParseJobSpecJson(R"({"name": "checkpointed sweep", "sweep": {
    "base": {"linear_simulation": {"duration": 0.2, "track": {"harmonics": 50}}},
    "grid": [{"field": "linear_simulation.speed", "values": [40, 55, 70, 85]}]}})");

class SweepCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("railstab-sweep-checkpoint-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  static void Run(FolderContext& context, KindOptions options = {}) {
    MakeSweepJob(options)->Run(kSweep, ServiceLimits{}, context);
  }
  // The sweep run through without a stop.
  std::map<std::string, std::string> Reference() {
    FolderContext c(root_ / "reference");
    Run(c);
    EXPECT_EQ(c.saved.size(), 5u);  // before the first point, after each
    return c.Files();
  }

  fs::path root_;
};

TEST_F(SweepCheckpoint, ARunStoppedAfterTwoPointsGoesOnWithTheOtherTwo) {
  const auto reference = Reference();
  ASSERT_TRUE(reference.count("sweep.csv"));
  ASSERT_TRUE(reference.count("p0003_timeseries.csv"));

  // Stopped after the second point: the cancel is seen before the third.
  FolderContext first(root_ / "job");
  first.on_log = [&](const std::string& text) {
    if (text.rfind("point 2 of 4", 0) == 0) first.cancel = true;
  };
  EXPECT_THROW(Run(first), Cancelled);
  ASSERT_FALSE(first.saved.empty());
  EXPECT_EQ(first.saved.front().first, -1);  // resumable from the start
  EXPECT_EQ(first.saved.back().first, 2);
  EXPECT_FALSE(fs::exists(root_ / "job" / "p0002_timeseries.csv"));

  FolderContext second(root_ / "job", first.saved.back().second);
  Run(second);
  EXPECT_TRUE(second.Logged("resumed from the checkpoint: 2 of 4 points had ended"));
  EXPECT_FALSE(second.Logged("point 1 of 4"));
  EXPECT_FALSE(second.Logged("point 2 of 4"));
  EXPECT_TRUE(second.Logged("point 3 of 4"));
  EXPECT_TRUE(second.Logged("point 4 of 4"));
  EXPECT_EQ(second.Files(), reference);
  ASSERT_FALSE(second.saved.empty());
  EXPECT_EQ(second.saved.back().first, 4);
}

TEST_F(SweepCheckpoint, AFailedPointStaysItsRowAndAPointWithoutItsSummaryRunsAgain) {
  const auto reference = Reference();
  // Point 0 ended ok and its files are there; point 1 failed; point 2
  // "ended ok" but its summary file is gone, so it runs again.
  const fs::path job = root_ / "job";
  fs::create_directories(job);
  for (const auto& [name, bytes] : reference) {
    if (name.rfind("p0000_", 0) == 0) std::ofstream(job / name, std::ios::binary) << bytes;
  }
  FolderContext resumed(job, R"({"points": 4, "ok": "0,2", "failed": {"1": "the vehicle derailed"}})");
  Run(resumed);
  EXPECT_TRUE(resumed.Logged("resumed from the checkpoint: 2 of 4 points had ended"));
  EXPECT_FALSE(resumed.Logged("point 1 of 4"));
  EXPECT_FALSE(resumed.Logged("point 2 of 4"));
  EXPECT_TRUE(resumed.Logged("point 3 of 4"));
  const auto files = resumed.Files();
  EXPECT_EQ(files.at("p0000_summary.json"), reference.at("p0000_summary.json"));
  EXPECT_EQ(files.at("p0002_summary.json"), reference.at("p0002_summary.json"));
  EXPECT_FALSE(files.count("p0001_summary.json"));
  const auto rows = Lines(files.at("sweep.csv"));
  const auto reference_rows = Lines(reference.at("sweep.csv"));
  ASSERT_EQ(rows.size(), 5u);
  ASSERT_EQ(reference_rows.size(), 5u);
  EXPECT_EQ(rows[0], reference_rows[0]);  // the header
  EXPECT_EQ(rows[1], reference_rows[1]);  // point 0: its scalars read back from its summary file
  EXPECT_EQ(rows[3], reference_rows[3]);  // point 2, run again
  EXPECT_EQ(rows[2].rfind("1,55,failed: the vehicle derailed", 0), 0u) << rows[2];
}

TEST_F(SweepCheckpoint, WithAFanOutOnlyThePointsNotEndedAreSent) {
  const auto reference = Reference();
  class CountingPoints final : public RemotePoints {
   public:
    std::string target() const override { return "counting"; }
    int in_flight() const override { return 2; }
    int attempts() const override { return 1; }
    std::unique_ptr<PointAttempt> Start(const v1::JobSpec& spec, PointAttemptEvents events) override {
      sent.push_back(spec.name());
      PointAttemptResult r;  // refused as everywhere: the point runs here
      r.outcome = PointAttemptResult::Outcome::kRunHere;
      r.error = "refused";
      events.on_end(std::move(r));
      struct Handle final : PointAttempt {
        void Cancel() override {}
      };
      return std::make_unique<Handle>();
    }
    std::vector<std::string> sent;
  };
  FolderContext first(root_ / "job");
  first.on_log = [&](const std::string& text) {
    if (text.rfind("point 3 of 4", 0) == 0) first.cancel = true;
  };
  EXPECT_THROW(Run(first), Cancelled);
  auto remote = std::make_shared<CountingPoints>();
  KindOptions options;
  options.point_runner = [remote] { return remote; };
  FolderContext second(root_ / "job", first.saved.back().second);
  Run(second, options);
  ASSERT_EQ(remote->sent.size(), 1u);
  EXPECT_NE(remote->sent.front().find("85"), std::string::npos) << remote->sent.front();
  EXPECT_EQ(second.Files(), reference);
  for (std::size_t i = 1; i < second.progress.size(); ++i) {
    EXPECT_GE(second.progress[i], second.progress[i - 1]);  // never back
  }
}

TEST_F(SweepCheckpoint, ACheckpointThatDoesNotFitIsRefusedByName) {
  for (const char* bad : {R"({"points": 5, "ok": "0"})", R"({"points": 4, "ok": "0-9"})",
                          R"({"points": 4, "ok": "3-1"})", R"({"points": 4, "ok": "x"})",
                          R"({"points": 4, "failed": {"1-2": "two"}})", "not json"}) {
    FolderContext c(root_ / "job", std::string(bad));
    try {
      Run(c);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("sweep checkpoint"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace railstab::jobs
