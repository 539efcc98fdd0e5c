// Durable job store under a data folder:
//   DATA/railstab.db       SQLite (WAL): the job table and every job's events
//   DATA/jobs/<id>/        the job's result files
// A job row holds its Job record (without spec) and its spec separately, so
// listing never loads track rows. Each update of a job and the event that
// announces it are one transaction: the record and the event log never
// disagree, even after a kill -9.
//
// Resumable jobs (optimisations) keep their latest checkpoint in a third
// table, written in the same transaction as the events of the step it ends;
// it is deleted with the update that finishes the job (any terminal state
// but INTERRUPTED).
//
// Thread-safe: one connection for writes and one for reads (WAL lets readers
// run beside the writer), each behind its own mutex. Running jobs do not
// call it for their events: those go through EventHub, whose one writer
// thread stores them in batches with WriteBatch().
//
// Errors: every SQLite failure and every row that does not parse is thrown
// as StoreError (runner/job_errors.h); a failed write leaves nothing of its
// transaction behind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "railstab/v1/job_service.pb.h"

namespace railstab::jobs {

class SqliteDb;

// The state a resumable job needs to continue after `step` (for an
// optimisation: the generation), opaque to the store.
struct StoredCheckpoint {
  std::int64_t step = 0;
  std::string data;
};

// One job's share of a batch: its newest record, the events since the last
// write (in sequence order) and, when given, its new checkpoint.
struct JobWrite {
  v1::Job record;
  std::vector<v1::JobEvent> events;
  std::optional<StoredCheckpoint> checkpoint;
};

struct ListQuery {
  std::vector<v1::JobState> states;  // empty: any
  std::vector<std::string> kinds;    // empty: any
  int page_size = 50;                // clamped to [1, 500]
  std::string page_token;            // opaque, from ListPage
};

struct ListPage {
  std::vector<v1::Job> jobs;
  std::string next_page_token;  // empty when there are no more
};

class JobStore {
 public:
  explicit JobStore(const std::filesystem::path& data_dir);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  const std::filesystem::path& data_dir() const { return data_dir_; }
  // DATA/jobs/<id>; created by CreateJob.
  std::filesystem::path JobFolder(std::string_view id) const;

  // Inserts a new job (its id must be new) with its first event.
  void CreateJob(const v1::Job& job, const v1::JobSpec& spec, const v1::JobEvent& event);
  // Replaces the job's record and appends the events, in one transaction,
  // with the job's new checkpoint when given.
  void UpdateJob(const v1::Job& job, const std::vector<v1::JobEvent>& events,
                 const StoredCheckpoint* checkpoint = nullptr);
  // Several jobs' updates in one transaction: all are stored or none.
  void WriteBatch(const std::vector<JobWrite>& writes);
  std::optional<StoredCheckpoint> GetCheckpoint(std::string_view id) const;

  // Tests only: while `fault` returns true for a job id, a write that
  // touches that job fails with StoreError (rolled back, as a real error).
  void SetWriteFaultForTesting(std::function<bool(std::string_view job_id)> fault);

  std::optional<v1::Job> GetJob(std::string_view id, bool include_spec = false) const;
  std::optional<v1::JobSpec> GetSpec(std::string_view id) const;
  ListPage ListJobs(const ListQuery& query) const;
  // How many jobs there are of each (kind, state) present (metrics).
  struct KindStateCount {
    std::string kind;
    v1::JobState state;
    std::int64_t count;
  };
  std::vector<KindStateCount> CountJobs() const;
  // Ids of the jobs in `state`, oldest first.
  std::vector<std::string> JobIdsInState(v1::JobState state) const;

  // Deletes a finished job's row, events and checkpoint in one transaction,
  // then its result folder; returns the job as it was (nullopt: no such
  // job). A QUEUED or RUNNING job is left alone: FailedPrecondition naming
  // its state.
  std::optional<v1::Job> DeleteJob(std::string_view id);
  // Finished jobs (SUCCEEDED, FAILED, CANCELLED, INTERRUPTED), oldest first,
  // and how many jobs there are in all (retention.h).
  struct FinishedJob {
    std::string id;
    std::int64_t finished_at_s;  // Unix seconds; created_at when never finished
  };
  std::vector<FinishedJob> FinishedJobs() const;
  std::int64_t JobCount() const;

  // Events with sequence >= from_sequence, in order, at most `limit`.
  std::vector<v1::JobEvent> ReadEvents(std::string_view id, std::uint64_t from_sequence,
                                       std::size_t limit) const;

 private:
  std::filesystem::path data_dir_;
  mutable std::mutex write_mutex_;
  std::unique_ptr<SqliteDb> write_db_;
  std::function<bool(std::string_view)> write_fault_;  // under write_mutex_
  mutable std::mutex read_mutex_;
  std::unique_ptr<SqliteDb> read_db_;
};

}  // namespace railstab::jobs
