#include "runner/event_feed.h"

#include <utility>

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
  live_.clear();
  history_.clear();
}

bool EventFeed::TakeFrom(std::deque<v1::JobEvent>& queue, v1::JobEvent* out) {
  while (!queue.empty() && queue.front().sequence() < next_) queue.pop_front();
  if (queue.empty() || queue.front().sequence() != next_) return false;
  *out = std::move(queue.front());
  queue.pop_front();
  return true;
}

EventFeed::Result EventFeed::Deliver(v1::JobEvent event) {
  ++next_;
  if (event.has_state_change() && v1::IsTerminal(event.state_change().state())) ended_ = true;
  return {Status::kEvent, std::move(event)};
}

EventFeed::Result EventFeed::Next() {
  v1::JobEvent event;
  {
    std::lock_guard lock(mutex_);
    if (ended_) return {Status::kEnd, {}};
    if (TakeFrom(history_, &event) || TakeFrom(live_, &event)) return Deliver(std::move(event));
  }
  // Nothing buffered at next_: the store has every stored event. Read it
  // without the lock, so the publisher is never held up by this read.
  std::uint64_t from;
  {
    std::lock_guard lock(mutex_);
    from = next_;
  }
  auto batch = store_.ReadEvents(job_id_, from, options_.batch_size);
  std::optional<v1::Job> job;
  if (batch.empty()) job = store_.GetJob(job_id_);

  std::lock_guard lock(mutex_);
  if (!batch.empty()) {
    history_.assign(std::make_move_iterator(batch.begin()), std::make_move_iterator(batch.end()));
    if (TakeFrom(history_, &event)) return Deliver(std::move(event));
  }
  if (TakeFrom(live_, &event)) return Deliver(std::move(event));
  if (job && v1::IsTerminal(job->state()) && job->last_sequence() < next_) {
    ended_ = true;
    return {Status::kEnd, {}};
  }
  waiting_ = true;
  return {Status::kWait, {}};
}

void EventFeed::OnEvent(const v1::JobEvent& event) {
  std::function<void()> wake;
  {
    std::lock_guard lock(mutex_);
    if (event.sequence() < next_) return;
    // When full, the event is dropped here and re-read from the store later.
    if (live_.size() < options_.live_capacity) live_.push_back(event);
    if (waiting_) {
      waiting_ = false;
      wake = wake_;
    }
  }
  if (wake) wake();
}

std::size_t EventFeed::buffered() const {
  std::lock_guard lock(mutex_);
  return live_.size() + history_.size();
}

}  // namespace railstab::jobs
