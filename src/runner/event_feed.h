// One watcher's view of a job's events: every event from `from_sequence` on,
// in order, without gaps or duplicates: from the hub's ring of recent stored
// events when it still has them, otherwise from the store. Only stored
// events are delivered, so the ring and the store never disagree and the
// boundary between them cannot lose or repeat an event.
//
// Memory: the feed itself holds at most `batch_size` events (one read); the
// job's ring is bounded by the hub (event_hub.h). A watcher that never
// reads costs nothing but its registration: nothing is queued for it.
//
// Threads: Next() is called by the consumer (one at a time). When Next()
// returns kWait, `wake` is called once, on the hub's notifier thread (never
// the job's thread or the store writer), with no feed or hub lock held, as
// soon as there may be more. After Stop() returns, `wake` is not called
// again (unless Stop() was called from inside `wake`).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "railstab/v1/job_state.h"
#include "runner/event_hub.h"
#include "runner/job_store.h"

namespace railstab::jobs {

class EventFeed : public EventSink, public std::enable_shared_from_this<EventFeed> {
 public:
  struct Options {
    std::size_t batch_size = 64;  // events per read from the ring or store
  };
  EventFeed(const JobStore& store, EventHub& hub, std::string job_id,
            std::uint64_t from_sequence, std::function<void()> wake, Options options);
  EventFeed(const JobStore& store, EventHub& hub, std::string job_id,
            std::uint64_t from_sequence, std::function<void()> wake)
      : EventFeed(store, hub, std::move(job_id), from_sequence, std::move(wake), Options()) {}

  // Subscribes to stored-event notices; call once before Next().
  void Start();
  // Unsubscribes; see the guarantee above.
  void Stop();

  enum class Status { kEvent, kWait, kEnd };
  struct Result {
    Status status;
    v1::JobEvent event;  // with kEvent
  };
  // kEnd once the job's terminal state change has been delivered, or when
  // the job is finished and has no events from here on. Throws StoreError
  // when the store cannot be read.
  Result Next();

  void OnStored() override;

  // Events the feed holds (at most batch_size).
  std::size_t buffered() const;

 private:
  // Pops the event with sequence next_ from history_ (dropping older ones).
  bool TakeLocked(v1::JobEvent* out);
  Result Deliver(v1::JobEvent event);

  const JobStore& store_;
  EventHub& hub_;
  const std::string job_id_;
  const Options options_;

  mutable std::mutex mutex_;
  std::function<void()> wake_;
  std::uint64_t next_;                // sequence of the next event to deliver
  std::deque<v1::JobEvent> history_;  // the last read, from ring or store
  bool waiting_ = false;   // Next() returned kWait; wake at the next notice
  bool notified_ = false;  // a notice came since Next() began reading
  bool ended_ = false;
};

}  // namespace railstab::jobs
