#include "runner/event_hub.h"

#include <algorithm>

namespace railstab::jobs {

void EventHub::Subscribe(const std::string& job_id, const std::shared_ptr<EventSink>& sink) {
  std::lock_guard lock(mutex_);
  sinks_[job_id].push_back(sink);
}

void EventHub::Unsubscribe(const std::string& job_id, const EventSink* sink) {
  std::lock_guard lock(mutex_);
  auto it = sinks_.find(job_id);
  if (it == sinks_.end()) return;
  auto& list = it->second;
  list.erase(std::remove_if(list.begin(), list.end(),
                            [sink](const std::weak_ptr<EventSink>& weak) {
                              auto strong = weak.lock();
                              return !strong || strong.get() == sink;
                            }),
             list.end());
  if (list.empty()) sinks_.erase(it);
}

void EventHub::Publish(const v1::JobEvent& event) {
  std::vector<std::shared_ptr<EventSink>> targets;
  {
    std::lock_guard lock(mutex_);
    auto it = sinks_.find(event.job_id());
    if (it == sinks_.end()) return;
    for (const auto& weak : it->second) {
      if (auto strong = weak.lock()) targets.push_back(std::move(strong));
    }
  }
  // Outside the lock, so a sink may unsubscribe from inside OnEvent.
  for (const auto& sink : targets) sink->OnEvent(event);
}

std::size_t EventHub::SubscriberCount() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [id, list] : sinks_) n += list.size();
  return n;
}

}  // namespace railstab::jobs
