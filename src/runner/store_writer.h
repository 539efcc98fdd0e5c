// The one thread that stores running jobs' events. Jobs hand it their newest
// record and new events (Append); it drains every job's pending writes in
// batches, one SQLite transaction per batch, at least every
// `flush_interval` (50 ms), sooner when `batch_events` (512) are pending or
// a caller waits for durability. After each commit it reports the stored
// events (`on_stored`, called on the writer thread, no lock held) before
// it lets Wait() return for them.
//
// Bounds: a job's pending (appended, not yet stored) events are bounded by
// `max_pending_bytes` (64 MiB of serialised events). Append never drops an
// event; it blocks the calling job only while that job's pending bytes are
// above the bound (the store is more than 64 MiB behind), until the writer
// has taken them.
//
// Errors: when a batch fails, each job in it is retried in its own
// transaction, so one bad job does not fail the others. A job whose write
// fails keeps its pending events (retried with the next batch) and is marked
// failed: `on_job_error(id, message)` is called (writer thread, no lock
// held) and Wait() for a write included in a failed attempt throws
// StoreError. Nothing escapes the thread; the destructor stores what is
// pending, logs what it cannot, and never throws.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "runner/job_store.h"

namespace railstab::jobs {

struct StoreWriterOptions {
  std::chrono::milliseconds flush_interval{50};
  std::size_t batch_events = 512;
  std::size_t max_pending_bytes = std::size_t{64} << 20;
  // Optional observer (metrics): called on the writer thread after a batch
  // was committed in one transaction, with its writes (records, events) and
  // the commit's wall time in seconds, before `on_stored`. Not called for a
  // batch that failed. Must be quick and must not throw.
  std::function<void(const std::vector<JobWrite>& batch, double commit_seconds)> on_commit;
};

class StoreWriter {
 public:
  using StoredCallback = std::function<void(const std::vector<v1::JobEvent>&)>;
  using ErrorCallback = std::function<void(const std::string& job_id, const std::string& message)>;

  StoreWriter(JobStore& store, StoredCallback on_stored, ErrorCallback on_job_error,
              StoreWriterOptions options = {});
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  // Queues the job's new record and events (and checkpoint). Returns a
  // ticket for Wait(). `urgent` starts a batch at once.
  std::uint64_t Append(const v1::Job& record, std::vector<v1::JobEvent> events,
                       const StoredCheckpoint* checkpoint, bool urgent);
  // Blocks until the job's writes up to `ticket` are stored; throws
  // StoreError when the attempt that carried them failed.
  void Wait(const std::string& job_id, std::uint64_t ticket);
  // Forgets the job's pending writes (after its last one failed for good).
  // Returns how many events were dropped.
  std::size_t Discard(const std::string& job_id);

  std::size_t pending_bytes(const std::string& job_id) const;

 private:
  struct Pending {
    JobWrite write;  // newest record, events not stored yet, checkpoint
    std::size_t bytes = 0;
    std::uint64_t appended = 0;     // tickets handed out
    std::uint64_t in_flight = 0;    // highest ticket the running batch carries
    std::uint64_t stored = 0;       // highest ticket stored
    std::uint64_t failed = 0;       // highest ticket in a failed attempt
    std::string error;
    bool has_write = false;
  };
  void Loop();
  void RunBatch(std::unique_lock<std::mutex>& lock);

  JobStore& store_;
  const StoredCallback on_stored_;
  const ErrorCallback on_job_error_;
  const StoreWriterOptions options_;

  mutable std::mutex mutex_;
  std::condition_variable work_;     // the writer waits for writes
  std::condition_variable progress_; // callers wait for stored / failed / taken
  std::map<std::string, Pending> pending_;
  std::size_t pending_events_ = 0;  // events in pending writes, all jobs
  std::size_t dirty_ = 0;           // jobs with a pending write
  bool urgent_ = false;
  bool stopping_ = false;
  bool exited_ = false;
  std::thread thread_;
};

}  // namespace railstab::jobs
