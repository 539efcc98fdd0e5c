#include "runner/event_feed.h"

#include <utility>

#include <fmt/format.h>

#include "runner/job_errors.h"

namespace railstab::jobs {

EventFeed::EventFeed(const JobStore& store, EventHub& hub, std::string job_id,
                     std::uint64_t from_sequence, std::function<void()> wake, Options options)
    : store_(store),
      hub_(hub),
      job_id_(std::move(job_id)),
      options_(options),
      wake_(std::move(wake)),
      next_(from_sequence == 0 ? 1 : from_sequence) {}

void EventFeed::Start() { hub_.Subscribe(job_id_, shared_from_this()); }

void EventFeed::Stop() {
  hub_.Unsubscribe(job_id_, this);
  std::lock_guard lock(mutex_);
  wake_ = nullptr;
  history_.clear();
}

bool EventFeed::TakeLocked(v1::JobEvent* out) {
  while (!history_.empty() && history_.front().sequence() < next_) history_.pop_front();
  if (history_.empty() || history_.front().sequence() != next_) return false;
  *out = std::move(history_.front());
  history_.pop_front();
  return true;
}

EventFeed::Result EventFeed::Deliver(v1::JobEvent event) {
  ++next_;
  if (event.has_state_change() && v1::IsTerminal(event.state_change().state())) ended_ = true;
  return {Status::kEvent, std::move(event)};
}

EventFeed::Result EventFeed::Next() {
  v1::JobEvent event;
  for (;;) {
    std::uint64_t from;
    {
      std::lock_guard lock(mutex_);
      if (ended_) return {Status::kEnd, {}};
      if (TakeLocked(&event)) return Deliver(std::move(event));
      notified_ = false;
      from = next_;
    }
    // Read without the feed's lock. The ring first: it has every stored
    // event from its first on; what is older is in the store.
    bool covered = false;
    bool finished = false;
    auto batch = hub_.Recent(job_id_, from, options_.batch_size, &covered, &finished);
    bool end = covered && finished && batch.empty();
    if (!covered) {
      batch = store_.ReadEvents(job_id_, from, options_.batch_size);
      if (batch.empty()) {
        const auto job = store_.GetJob(job_id_);
        end = job && v1::IsTerminal(job->state()) && job->last_sequence() < from;
      }
    }

    std::lock_guard lock(mutex_);
    if (!batch.empty()) {
      history_.assign(std::make_move_iterator(batch.begin()), std::make_move_iterator(batch.end()));
      if (TakeLocked(&event)) return Deliver(std::move(event));
      throw StoreError(fmt::format("job {}: no event {} in the log", job_id_, next_));
    }
    if (end) {
      ended_ = true;
      return {Status::kEnd, {}};
    }
    if (notified_) continue;  // stored while we read: look again
    waiting_ = true;
    return {Status::kWait, {}};
  }
}

void EventFeed::OnStored() {
  std::function<void()> wake;
  {
    std::lock_guard lock(mutex_);
    notified_ = true;
    if (waiting_) {
      waiting_ = false;
      wake = wake_;
    }
  }
  if (wake) wake();
}

std::size_t EventFeed::buffered() const {
  std::lock_guard lock(mutex_);
  return history_.size();
}

}  // namespace railstab::jobs
