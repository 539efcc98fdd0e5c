#include "runner/event_hub.h"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "railstab/v1/job_state.h"

namespace railstab::jobs {

EventHub::EventHub(JobStore& store, EventHubOptions options) : options_(options) {
  notifier_ = std::thread([this] { NotifierLoop(); });
  writer_ = std::make_unique<StoreWriter>(
      store, [this](const std::vector<v1::JobEvent>& events) { OnStoredBatch(events); },
      [this](const std::string& id, const std::string& message) { OnJobError(id, message); },
      options_.writer);
}

EventHub::~EventHub() {
  writer_.reset();
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  notify_.notify_all();
  notifier_.join();
}

std::uint64_t EventHub::Publish(const v1::Job& record, std::vector<v1::JobEvent> events,
                                const StoredCheckpoint* checkpoint, bool durable) {
  return writer_->Append(record, std::move(events), checkpoint, durable);
}

void EventHub::WaitStored(const std::string& job_id, std::uint64_t ticket) {
  writer_->Wait(job_id, ticket);
}

std::size_t EventHub::DiscardPending(const std::string& job_id) {
  return writer_->Discard(job_id);
}

std::size_t EventHub::pending_bytes(const std::string& job_id) const {
  return writer_->pending_bytes(job_id);
}

void EventHub::SetErrorHandler(const std::string& job_id, const void* owner,
                               ErrorHandler handler) {
  std::lock_guard lock(error_mutex_);
  error_handlers_[job_id] = {owner, std::move(handler)};
}

void EventHub::ClearErrorHandler(const std::string& job_id, const void* owner) {
  std::lock_guard lock(error_mutex_);
  auto it = error_handlers_.find(job_id);
  if (it != error_handlers_.end() && it->second.first == owner) error_handlers_.erase(it);
}

void EventHub::OnJobError(const std::string& job_id, const std::string& message) {
  std::lock_guard lock(error_mutex_);
  auto it = error_handlers_.find(job_id);
  if (it != error_handlers_.end() && it->second.second) it->second.second(message);
}

void EventHub::OnStoredBatch(const std::vector<v1::JobEvent>& events) {
  {
    std::lock_guard lock(mutex_);
    for (const v1::JobEvent& event : events) {
      Channel& channel = channels_[event.job_id()];
      if (!channel.ring.empty() && channel.ring.back().sequence() + 1 != event.sequence()) {
        // Not contiguous (cannot happen with one writer): start again, the
        // store has everything.
        channel.ring.clear();
        channel.bytes = 0;
      }
      channel.bytes += event.ByteSizeLong();
      channel.ring.push_back(event);
      while (channel.ring.size() > 1 && (channel.ring.size() > options_.ring_events ||
                                         channel.bytes > options_.ring_bytes)) {
        channel.bytes -= channel.ring.front().ByteSizeLong();
        channel.ring.pop_front();
      }
      if (event.has_state_change() && v1::IsTerminal(event.state_change().state())) {
        channel.finished = true;
      } else if (event.has_state_change()) {
        channel.finished = false;  // re-queued by a restart
      }
    }
    std::set<std::string> touched;
    for (const v1::JobEvent& event : events) touched.insert(event.job_id());
    for (const std::string& id : touched) {
      auto it = channels_.find(id);
      Channel& channel = it->second;
      std::erase_if(channel.sinks, [](const auto& weak) { return weak.expired(); });
      if (!channel.sinks.empty()) {
        to_wake_.insert(id);
      } else if (channel.finished) {
        channels_.erase(it);
      }
    }
  }
  notify_.notify_one();
}

std::vector<v1::JobEvent> EventHub::Recent(const std::string& job_id, std::uint64_t from_sequence,
                                           std::size_t limit, bool* covered,
                                           bool* finished) const {
  std::vector<v1::JobEvent> out;
  std::lock_guard lock(mutex_);
  *covered = false;
  *finished = false;
  auto it = channels_.find(job_id);
  if (it == channels_.end() || it->second.ring.empty()) return out;
  const Channel& channel = it->second;
  *finished = channel.finished;
  const std::uint64_t first = channel.ring.front().sequence();
  if (from_sequence < first) return out;
  *covered = true;
  for (std::size_t i = from_sequence - first; i < channel.ring.size() && out.size() < limit; ++i) {
    out.push_back(channel.ring[i]);
  }
  return out;
}

void EventHub::Subscribe(const std::string& job_id, const std::shared_ptr<EventSink>& sink) {
  std::lock_guard lock(mutex_);
  channels_[job_id].sinks.push_back(sink);
}

void EventHub::Unsubscribe(const std::string& job_id, const EventSink* sink) {
  std::unique_lock lock(mutex_);
  auto it = channels_.find(job_id);
  if (it != channels_.end()) {
    auto& sinks = it->second.sinks;
    std::erase_if(sinks, [sink](const std::weak_ptr<EventSink>& weak) {
      auto strong = weak.lock();
      return !strong || strong.get() == sink;
    });
    if (sinks.empty() && (it->second.finished || it->second.ring.empty())) channels_.erase(it);
  }
  if (std::this_thread::get_id() == notifier_.get_id()) return;
  called_.wait(lock, [&] {
    return std::find(calling_.begin(), calling_.end(), sink) == calling_.end();
  });
}

std::size_t EventHub::SubscriberCount() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [id, channel] : channels_) {
    for (const auto& weak : channel.sinks) n += weak.expired() ? 0 : 1;
  }
  return n;
}

std::pair<std::size_t, std::size_t> EventHub::RingSize(const std::string& job_id) const {
  std::lock_guard lock(mutex_);
  auto it = channels_.find(job_id);
  if (it == channels_.end()) return {0, 0};
  return {it->second.ring.size(), it->second.bytes};
}

void EventHub::NotifierLoop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    notify_.wait(lock, [&] { return stopping_ || !to_wake_.empty(); });
    if (stopping_) return;
    std::vector<std::shared_ptr<EventSink>> targets;
    for (const std::string& id : to_wake_) {
      auto it = channels_.find(id);
      if (it == channels_.end()) continue;
      for (const auto& weak : it->second.sinks) {
        if (auto strong = weak.lock()) targets.push_back(std::move(strong));
      }
    }
    to_wake_.clear();
    for (const auto& target : targets) calling_.push_back(target.get());
    lock.unlock();
    for (auto& target : targets) {
      try {
        target->OnStored();
      } catch (const std::exception& e) {
        spdlog::error("event watcher: {}", e.what());
      } catch (...) {
        spdlog::error("event watcher: unknown error");
      }
      const EventSink* done = target.get();
      target.reset();  // a sink whose owner let go ends here, outside the lock
      lock.lock();
      calling_.erase(std::find(calling_.begin(), calling_.end(), done));
      called_.notify_all();
      lock.unlock();
    }
    lock.lock();
  }
}

}  // namespace railstab::jobs
