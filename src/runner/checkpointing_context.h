// The JobContext of a resumable job: the runner's context with durable
// checkpoints in the job store. Every other call goes to the wrapped context.
//
// SaveCheckpoint() stores the checkpoint, the step's events and the record's
// progress in one SQLite transaction, so after a kill -9 the checkpoint and
// the event log agree: a resumed job repeats no step's events and skips none,
// and its events keep numbering from the last stored one.
#pragma once

#include "runner/active_job.h"
#include "runner/job_kind.h"
#include "runner/job_store.h"

namespace railstab::jobs {

class CheckpointingJobContext final : public JobContext {
 public:
  CheckpointingJobContext(JobContext& inner, ActiveJob& job, JobStore& store)
      : inner_(inner), job_(job), store_(store) {}

  const RunControl& control() const override { return inner_.control(); }
  void Log(std::string_view level, std::string_view text) override { inner_.Log(level, text); }
  void StreamTimeSeries(const TimeSeries& series, std::size_t total_rows) override {
    inner_.StreamTimeSeries(series, total_rows);
  }
  void StreamParetoFront(const v1::ParetoFront& front) override {
    inner_.StreamParetoFront(front);
  }
  void WriteResultFile(std::string_view name, const FileWriter& write) override {
    inner_.WriteResultFile(name, write);
  }
  void SetSummary(const v1::Summary& summary) override { inner_.SetSummary(summary); }
  JobAttachment* attachment() override { return inner_.attachment(); }
  std::string job_id() const override { return inner_.job_id(); }
  std::filesystem::path ResultPath(std::string_view name) override { return inner_.ResultPath(name); }
  void Publish(v1::JobEvent event) override { inner_.Publish(std::move(event)); }

  std::optional<std::string> LoadCheckpoint() override;
  void SaveCheckpoint(std::int64_t step, std::string checkpoint,
                      std::vector<v1::JobEvent> events) override;

 private:
  JobContext& inner_;
  ActiveJob& job_;
  JobStore& store_;
};

}  // namespace railstab::jobs
