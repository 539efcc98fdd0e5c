// Retention of finished jobs (railstab-server --retain-days, --max-jobs):
// finished jobs older than the age limit, then the oldest finished ones
// while the store holds more jobs than the count limit, are deleted with
// their events and result files. A queued or running job is never deleted
// (it still counts toward the limit). The server prunes at start and every
// --prune-interval seconds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runner/job_runner.h"
#include "runner/job_store.h"

namespace railstab::jobs {

struct RetentionPolicy {
  double retain_days = 0;     // 0: no age limit
  std::int64_t max_jobs = 0;  // 0: no count limit
  bool enabled() const { return retain_days > 0 || max_jobs > 0; }
};

// The ids to delete, oldest first. `finished` oldest first (as
// JobStore::FinishedJobs), `total` every job in the store, `now_s` Unix
// seconds.
std::vector<std::string> JobsToPrune(const std::vector<JobStore::FinishedJob>& finished,
                                     std::int64_t total, const RetentionPolicy& policy,
                                     std::int64_t now_s);

// Deletes them through the runner; a job that cannot be deleted now is
// skipped (logged). Returns how many were deleted.
std::size_t PruneJobs(JobRunner& runner, const JobStore& store, const RetentionPolicy& policy,
                      std::int64_t now_s);

}  // namespace railstab::jobs
