// The path of job events from a running job to the store and to watchers.
//
// Threads:
//  - A job publishes on its own thread (Publish). That copies the events
//    into the job's pending writes and returns: no I/O, no store lock, no
//    watcher code. Sequence numbers are assigned by the caller (ActiveJob)
//    before it publishes, under its own lock.
//  - One writer thread (StoreWriter) stores every job's pending events in
//    batches: one transaction per batch, at least every 50 ms or per 512
//    events. A durable publish (state changes, checkpoints) starts a batch
//    at once and waits until it is committed.
//  - One notifier thread wakes watchers (EventSink::OnStored) after their
//    job's events are stored. Neither the job's thread nor the writer ever
//    runs watcher code.
//
// Watchers see stored events only: first from a per-job ring of the most
// recent stored events (memory), older ones from the store. What a watcher
// was sent is in the store, even after a kill -9.
//
// Bounds: the ring keeps at most `ring_events` (1024) events and
// `ring_bytes` (1 MiB, serialised; the newest event is kept even if larger)
// per job; a job's ring exists while it may still publish, or while it has
// watchers. A job's pending (not yet stored) events are bounded by 64 MiB
// (StoreWriterOptions): above that, Publish blocks that job until the writer
// has taken them. No event is ever dropped.
//
// Store errors: a job whose events cannot be stored is told through the
// handler it registered (SetErrorHandler, called on the writer thread); a
// durable publish that fails throws StoreError.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "railstab/v1/job_service.pb.h"
#include "runner/job_store.h"
#include "runner/store_writer.h"

namespace railstab::jobs {

class EventSink {
 public:
  virtual ~EventSink() = default;
  // New events of the job are stored (and in the ring). Called on the
  // hub's notifier thread with no hub lock held; may call Recent() or read
  // the store; should not block for long (it holds up other watchers'
  // wakes, never a job).
  virtual void OnStored() = 0;
};

struct EventHubOptions {
  std::size_t ring_events = 1024;
  std::size_t ring_bytes = std::size_t{1} << 20;
  StoreWriterOptions writer;
};

class EventHub {
 public:
  explicit EventHub(JobStore& store, EventHubOptions options = {});
  // Stores what is pending (logging what cannot be stored), stops both
  // threads. Never throws.
  ~EventHub();
  EventHub(const EventHub&) = delete;
  EventHub& operator=(const EventHub&) = delete;

  // Job side. Queues the job's newest record and its new events (numbered)
  // for the store, with the checkpoint when given. Returns a ticket for
  // WaitStored(). `durable`: starts a batch at once (the caller then waits).
  std::uint64_t Publish(const v1::Job& record, std::vector<v1::JobEvent> events,
                        const StoredCheckpoint* checkpoint, bool durable);
  // Blocks until the job's publishes up to `ticket` are stored; throws
  // StoreError when that failed.
  void WaitStored(const std::string& job_id, std::uint64_t ticket);
  // Drops the job's pending writes (after its final write failed).
  std::size_t DiscardPending(const std::string& job_id);
  std::size_t pending_bytes(const std::string& job_id) const;

  using ErrorHandler = std::function<void(const std::string& message)>;
  // One handler per job id, keyed by its owner; called on the writer
  // thread when the job's events cannot be stored. ClearErrorHandler()
  // waits for a call in progress.
  void SetErrorHandler(const std::string& job_id, const void* owner, ErrorHandler handler);
  void ClearErrorHandler(const std::string& job_id, const void* owner);

  // Watcher side. Stored events of the job from `from_sequence` on, at most
  // `limit`, from the ring. `covered` is true when the ring has everything
  // from `from_sequence` on (so an empty answer means: nothing newer is
  // stored yet); false means: read the store. `finished` is true when the
  // job's terminal state change is stored.
  std::vector<v1::JobEvent> Recent(const std::string& job_id, std::uint64_t from_sequence,
                                   std::size_t limit, bool* covered, bool* finished) const;
  void Subscribe(const std::string& job_id, const std::shared_ptr<EventSink>& sink);
  // After it returns, the sink is not called again (unless called from
  // inside the sink's own OnStored, which then is the last call).
  void Unsubscribe(const std::string& job_id, const EventSink* sink);
  std::size_t SubscriberCount() const;
  // Events and bytes in the job's ring (for tests and limits).
  std::pair<std::size_t, std::size_t> RingSize(const std::string& job_id) const;

 private:
  struct Channel {
    std::deque<v1::JobEvent> ring;  // contiguous sequences
    std::size_t bytes = 0;
    bool finished = false;
    std::vector<std::weak_ptr<EventSink>> sinks;
  };
  void OnStoredBatch(const std::vector<v1::JobEvent>& events);
  void OnJobError(const std::string& job_id, const std::string& message);
  void NotifierLoop();

  const EventHubOptions options_;

  mutable std::mutex mutex_;
  std::map<std::string, Channel> channels_;
  std::set<std::string> to_wake_;
  std::vector<const EventSink*> calling_;  // sinks the notifier is calling
  std::condition_variable notify_;         // the notifier waits for work
  std::condition_variable called_;         // Unsubscribe waits for calling_
  bool stopping_ = false;
  std::thread notifier_;

  std::mutex error_mutex_;  // held while a handler runs
  std::map<std::string, std::pair<const void*, ErrorHandler>> error_handlers_;

  // Stopped first in the destructor (storing what is pending), then the
  // notifier.
  std::unique_ptr<StoreWriter> writer_;
};

}  // namespace railstab::jobs
