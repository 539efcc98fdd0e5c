#include "runner/active_job.h"

#include <chrono>

namespace railstab::jobs {

google::protobuf::Timestamp Now() {
  const auto since_epoch = std::chrono::system_clock::now().time_since_epoch();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(since_epoch).count();
  google::protobuf::Timestamp t;
  t.set_seconds(ns / 1'000'000'000);
  t.set_nanos(static_cast<int>(ns % 1'000'000'000));
  return t;
}

ActiveJob::ActiveJob(JobStore& /*store*/, EventHub& hub, v1::Job record, v1::JobSpec spec)
    : hub_(hub), id_(record.id()), spec_(std::move(spec)), record_(std::move(record)) {
  hub_.SetErrorHandler(id_, this, [this](const std::string& message) {
    {
      std::lock_guard lock(error_mutex_);
      if (store_error_.empty()) store_error_ = message;
    }
    cancel = true;
  });
}

ActiveJob::~ActiveJob() { hub_.ClearErrorHandler(id_, this); }

std::shared_ptr<ActiveJob> ActiveJob::Create(JobStore& store, EventHub& hub, v1::Job record,
                                             v1::JobSpec spec) {
  record.set_state(v1::QUEUED);
  record.set_last_sequence(1);
  v1::JobEvent event;
  event.set_job_id(record.id());
  event.set_sequence(1);
  *event.mutable_time() = record.created_at();
  event.mutable_state_change()->set_state(v1::QUEUED);
  store.CreateJob(record, spec, event);
  return std::make_shared<ActiveJob>(store, hub, std::move(record), std::move(spec));
}

v1::Job ActiveJob::Commit(const std::function<void(v1::Job&)>& change,
                          std::vector<v1::JobEvent> events, const StoredCheckpoint* checkpoint,
                          bool durable) {
  durable = durable || checkpoint != nullptr;
  std::uint64_t ticket = 0;
  v1::Job result;
  {
    std::lock_guard lock(mutex_);
    v1::Job next = record_;
    if (change) change(next);
    const auto now = Now();
    std::uint64_t sequence = next.last_sequence();
    for (v1::JobEvent& event : events) {
      event.set_job_id(id_);
      event.set_sequence(++sequence);
      *event.mutable_time() = now;
    }
    next.set_last_sequence(sequence);
    record_ = std::move(next);
    ticket = hub_.Publish(record_, std::move(events), checkpoint, durable);
    result = record_;
  }
  if (durable) hub_.WaitStored(id_, ticket);
  return result;
}

v1::Job ActiveJob::ChangeState(v1::JobState state, const std::string& message,
                               const std::function<void(v1::Job&)>& change) {
  v1::JobEvent event;
  event.mutable_state_change()->set_state(state);
  event.mutable_state_change()->set_message(message);
  return Commit(
      [&](v1::Job& job) {
        job.set_state(state);
        job.set_message(message);
        if (change) change(job);
      },
      {std::move(event)}, nullptr, /*durable=*/true);
}

v1::Job ActiveJob::record() const {
  std::lock_guard lock(mutex_);
  return record_;
}

std::string ActiveJob::store_error() const {
  std::lock_guard lock(error_mutex_);
  return store_error_;
}

}  // namespace railstab::jobs
