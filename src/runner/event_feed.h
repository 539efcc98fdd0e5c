// One watcher's view of a job's events: every event from `from_sequence` on,
// in order, without gaps or duplicates: first the history from the store,
// then live events from the hub.
//
// Memory is bounded: live events wait in a buffer of at most
// `live_capacity`; when a slow consumer lets it fill, newer live events are
// dropped and later re-read from the store (which has them all), so the
// producer never waits and the consumer still sees every event. Reads from
// the store come in batches of at most `batch_size`.
//
// The consumer calls Next() whenever it can take an event; when Next()
// returns kWait, `wake` is called (once, on the publishing thread, no lock
// held) as soon as there may be more.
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
    std::size_t live_capacity = 64;
    std::size_t batch_size = 16;
  };
  EventFeed(const JobStore& store, EventHub& hub, std::string job_id,
            std::uint64_t from_sequence, std::function<void()> wake, Options options);
  EventFeed(const JobStore& store, EventHub& hub, std::string job_id,
            std::uint64_t from_sequence, std::function<void()> wake)
      : EventFeed(store, hub, std::move(job_id), from_sequence, std::move(wake), Options()) {}

  // Subscribes to live events; call once before Next().
  void Start();
  // Unsubscribes; `wake` is not called after Stop() returns.
  void Stop();

  enum class Status { kEvent, kWait, kEnd };
  struct Result {
    Status status;
    v1::JobEvent event;  // with kEvent
  };
  // kEnd once the job's terminal state change has been delivered, or when
  // the job is finished and has no events from here on.
  Result Next();

  void OnEvent(const v1::JobEvent& event) override;

  std::size_t buffered() const;

 private:
  // Pops the event with sequence next_ from `queue` (dropping older ones).
  bool TakeFrom(std::deque<v1::JobEvent>& queue, v1::JobEvent* out);
  Result Deliver(v1::JobEvent event);

  const JobStore& store_;
  EventHub& hub_;
  const std::string job_id_;
  const Options options_;

  mutable std::mutex mutex_;
  std::function<void()> wake_;
  std::uint64_t next_;                // sequence of the next event to deliver
  std::deque<v1::JobEvent> history_;  // from the store; consumer only
  std::deque<v1::JobEvent> live_;     // from the hub; bounded
  bool waiting_ = false;
  bool ended_ = false;
};

}  // namespace railstab::jobs
