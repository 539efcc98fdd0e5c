#include "runner/retention.h"

#include <spdlog/spdlog.h>

namespace railstab::jobs {

std::vector<std::string> JobsToPrune(const std::vector<JobStore::FinishedJob>& finished,
                                     std::int64_t total, const RetentionPolicy& policy,
                                     std::int64_t now_s) {
  std::vector<std::string> ids;
  std::vector<bool> taken(finished.size(), false);
  if (policy.retain_days > 0) {
    const auto cutoff = now_s - static_cast<std::int64_t>(policy.retain_days * 86400.0);
    for (std::size_t i = 0; i < finished.size(); ++i) {
      if (finished[i].finished_at_s < cutoff) taken[i] = true;
    }
  }
  std::int64_t left = total;
  for (bool t : taken) left -= t ? 1 : 0;
  if (policy.max_jobs > 0) {
    for (std::size_t i = 0; i < finished.size() && left > policy.max_jobs; ++i) {
      if (!taken[i]) {
        taken[i] = true;
        --left;
      }
    }
  }
  for (std::size_t i = 0; i < finished.size(); ++i) {
    if (taken[i]) ids.push_back(finished[i].id);
  }
  return ids;
}

std::size_t PruneJobs(JobRunner& runner, const JobStore& store, const RetentionPolicy& policy,
                      std::int64_t now_s) {
  if (!policy.enabled()) return 0;
  std::size_t deleted = 0;
  for (const std::string& id : JobsToPrune(store.FinishedJobs(), store.JobCount(), policy, now_s)) {
    try {
      runner.Delete(id);
      ++deleted;
    } catch (const std::exception& e) {
      spdlog::warn("retention: job {} not deleted: {}", id, e.what());
    }
  }
  if (deleted) spdlog::info("retention: {} finished job(s) deleted", deleted);
  return deleted;
}

}  // namespace railstab::jobs
