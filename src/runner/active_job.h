// A job the runner holds in memory while it is queued or running: its
// record, spec and stop flags, and the one place its events are made. Each
// change of the record goes out with the events that announce it: under the
// job's mutex the sequence numbers are assigned and record and events are
// handed to the hub (event_hub.h), so the store and every watcher see one
// order.
//
// Durability: Commit() returns as soon as the events are queued (no I/O on
// the job's thread); they are stored within about 50 ms. ChangeState()
// (every state change) and a Commit() with a checkpoint return only when
// the record, the events and the checkpoint are stored, in one
// transaction; they throw StoreError when that fails. A write that failed
// stays queued and is retried with every batch until it is stored or the
// runner discards it (EventHub::DiscardPending), so the store's log never
// has a gap.
//
// Store errors found later (a queued write that fails) set store_error()
// and the cancel flag, so a running job stops soon and the runner records
// it FAILED with the message.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "runner/event_hub.h"
#include "runner/job_kind.h"
#include "runner/job_store.h"

namespace railstab::jobs {

google::protobuf::Timestamp Now();

class ActiveJob {
 public:
  // A new job: stores it in state QUEUED with its first event (synchronous,
  // on the caller's thread; throws StoreError).
  static std::shared_ptr<ActiveJob> Create(JobStore& store, EventHub& hub, v1::Job record,
                                           v1::JobSpec spec);
  // A job already in the store (recovery after a restart).
  ActiveJob(JobStore& store, EventHub& hub, v1::Job record, v1::JobSpec spec);
  ~ActiveJob();
  ActiveJob(const ActiveJob&) = delete;
  ActiveJob& operator=(const ActiveJob&) = delete;

  // Applies `change` to the record and emits the events (payload only; id,
  // sequence and time are filled in), with the job's new checkpoint in the
  // same transaction when given. Returns the updated record. Durable (waits
  // for the store) when `durable` or with a checkpoint.
  v1::Job Commit(const std::function<void(v1::Job&)>& change,
                 std::vector<v1::JobEvent> events = {},
                 const StoredCheckpoint* checkpoint = nullptr, bool durable = false);
  // The same for one state change, with its message in the record too.
  // Always durable.
  v1::Job ChangeState(v1::JobState state, const std::string& message,
                      const std::function<void(v1::Job&)>& change = {});

  v1::Job record() const;
  const v1::JobSpec& spec() const { return spec_; }
  const std::string& id() const { return id_; }
  // Empty unless a queued write of this job failed.
  std::string store_error() const;

  // Stop flags: cancel asks the run to stop; interrupt says why (shutdown).
  std::atomic<bool> cancel{false};
  std::atomic<bool> emergency_stop{false};  // set before cancel by EmergencyStop
  std::atomic<bool> interrupt{false};
  // Given by the submitter before the job is queued; read by its run.
  std::shared_ptr<JobAttachment> attachment;

 private:
  EventHub& hub_;
  const std::string id_;
  const v1::JobSpec spec_;
  mutable std::mutex mutex_;
  v1::Job record_;
  mutable std::mutex error_mutex_;
  std::string store_error_;
};

}  // namespace railstab::jobs
