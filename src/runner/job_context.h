// The JobContext the runner gives a running job: progress throttled into
// events (at most one per percent and per 50 ms), time series decimated to
// a bounded number of streamed rows (the CSV keeps every row), result files
// in the job's folder.
#pragma once

#include <chrono>
#include <memory>
#include <optional>

#include "runner/active_job.h"
#include "runner/job_kind.h"

namespace railstab::jobs {

struct StreamOptions {
  std::size_t max_rows = 2000;   // time-history rows streamed per job
  std::size_t chunk_rows = 250;  // rows per event
};

class RunnerJobContext final : public JobContext {
 public:
  RunnerJobContext(ActiveJob& job, std::filesystem::path folder, StreamOptions options);

  const RunControl& control() const override { return control_; }
  void Log(std::string_view level, std::string_view text) override;
  void StreamTimeSeries(const TimeSeries& series, std::size_t total_rows) override;
  void StreamParetoFront(const v1::ParetoFront& front) override;
  void WriteResultFile(std::string_view name, const FileWriter& write) override;
  void SetSummary(const v1::Summary& summary) override;
  JobAttachment* attachment() override { return job_.attachment.get(); }
  std::string job_id() const override { return job_.id(); }
  std::filesystem::path ResultPath(std::string_view name) override { return folder_ / std::string(name); }
  void Publish(v1::JobEvent event) override;

  const std::optional<v1::Summary>& summary() const { return summary_; }
  const std::filesystem::path& folder() const { return folder_; }

 private:
  void OnProgress(double fraction);

  ActiveJob& job_;
  const std::filesystem::path folder_;
  const StreamOptions options_;
  RunControl control_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_progress_time_{};
  double last_progress_ = 0;
  std::optional<v1::Summary> summary_;
  std::size_t next_row_ = 0;  // first row of the series not streamed yet
};

}  // namespace railstab::jobs
