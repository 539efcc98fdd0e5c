// A job the runner holds in memory while it is queued or running: its
// record, spec and stop flags, and the one place its events are made. Each
// change of the record goes out with the events that announce it: the
// sequence numbers are assigned, record and events are stored in one
// transaction, then published to live watchers, all under the job's mutex,
// so every watcher sees one order.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <vector>

#include "runner/event_hub.h"
#include "runner/job_store.h"

namespace railstab::jobs {

google::protobuf::Timestamp Now();

class ActiveJob {
 public:
  // A new job: stores it in state QUEUED with its first event.
  static std::shared_ptr<ActiveJob> Create(JobStore& store, EventHub& hub, v1::Job record,
                                           v1::JobSpec spec);
  // A job already in the store (recovery after a restart).
  ActiveJob(JobStore& store, EventHub& hub, v1::Job record, v1::JobSpec spec);

  // Applies `change` to the record and emits the events (payload only; id,
  // sequence and time are filled in), with the job's new checkpoint in the
  // same transaction when given. Returns the updated record.
  v1::Job Commit(const std::function<void(v1::Job&)>& change,
                 std::vector<v1::JobEvent> events = {},
                 const StoredCheckpoint* checkpoint = nullptr);
  // The same for one state change, with its message in the record too.
  v1::Job ChangeState(v1::JobState state, const std::string& message,
                      const std::function<void(v1::Job&)>& change = {});

  v1::Job record() const;
  const v1::JobSpec& spec() const { return spec_; }
  const std::string& id() const { return id_; }

  // Stop flags: cancel asks the run to stop; interrupt says why (shutdown).
  std::atomic<bool> cancel{false};
  std::atomic<bool> interrupt{false};

 private:
  JobStore& store_;
  EventHub& hub_;
  const std::string id_;
  const v1::JobSpec spec_;
  mutable std::mutex mutex_;
  v1::Job record_;
};

}  // namespace railstab::jobs
