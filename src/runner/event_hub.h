// Live fan-out of job events to whoever watches them. The job runner
// publishes each event after it is stored; sinks must not block (they copy
// into a bounded buffer and return), so a slow watcher never slows a job.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "railstab/v1/job_service.pb.h"

namespace railstab::jobs {

class EventSink {
 public:
  virtual ~EventSink() = default;
  // Called on the publishing thread, in sequence order per job. Must not block.
  virtual void OnEvent(const v1::JobEvent& event) = 0;
};

class EventHub {
 public:
  void Subscribe(const std::string& job_id, const std::shared_ptr<EventSink>& sink);
  void Unsubscribe(const std::string& job_id, const EventSink* sink);
  void Publish(const v1::JobEvent& event);
  std::size_t SubscriberCount() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<std::weak_ptr<EventSink>>> sinks_;
};

}  // namespace railstab::jobs
