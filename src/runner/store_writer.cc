#include "runner/store_writer.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <iterator>

#include <spdlog/spdlog.h>

#include "railstab/v1/job_state.h"
#include "runner/job_errors.h"

namespace railstab::jobs {

StoreWriter::StoreWriter(JobStore& store, StoredCallback on_stored, ErrorCallback on_job_error,
                         StoreWriterOptions options)
    : store_(store),
      on_stored_(std::move(on_stored)),
      on_job_error_(std::move(on_job_error)),
      options_(options) {
  thread_ = std::thread([this] { Loop(); });
}

StoreWriter::~StoreWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_.notify_all();
  thread_.join();
}

std::uint64_t StoreWriter::Append(const v1::Job& record, std::vector<v1::JobEvent> events,
                                  const StoredCheckpoint* checkpoint, bool urgent) {
  std::size_t bytes = 0;
  for (const v1::JobEvent& event : events) bytes += event.ByteSizeLong();
  std::unique_lock lock(mutex_);
  const std::string& id = record.id();
  // Back-pressure: only when this job is far ahead of the store.
  if (pending_[id].bytes > options_.max_pending_bytes) {
    urgent_ = true;
    work_.notify_one();
    progress_.wait(lock, [&] {
      const Pending& p = pending_[id];
      return p.bytes <= options_.max_pending_bytes || !p.error.empty() || exited_;
    });
  }
  Pending& p = pending_[id];
  p.write.record = record;
  p.write.events.insert(p.write.events.end(), std::make_move_iterator(events.begin()),
                        std::make_move_iterator(events.end()));
  if (checkpoint) p.write.checkpoint = *checkpoint;
  p.bytes += bytes;
  pending_events_ += events.size();
  if (!p.has_write) {
    p.has_write = true;
    ++dirty_;
  }
  const std::uint64_t ticket = ++p.appended;
  if (urgent) urgent_ = true;
  if (urgent || pending_events_ >= options_.batch_events || dirty_ == 1) work_.notify_one();
  return ticket;
}

void StoreWriter::Wait(const std::string& job_id, std::uint64_t ticket) {
  std::unique_lock lock(mutex_);
  auto done = [&] {
    auto it = pending_.find(job_id);
    return it == pending_.end() || it->second.stored >= ticket || it->second.failed >= ticket ||
           exited_;
  };
  if (!done()) {
    urgent_ = true;
    work_.notify_one();
    progress_.wait(lock, done);
  }
  auto it = pending_.find(job_id);
  if (it == pending_.end() || it->second.stored >= ticket) return;
  throw StoreError(it->second.error.empty() ? std::string("the job store is closed")
                                            : it->second.error);
}

std::size_t StoreWriter::Discard(const std::string& job_id) {
  std::lock_guard lock(mutex_);
  auto it = pending_.find(job_id);
  if (it == pending_.end()) return 0;
  const std::size_t dropped = it->second.write.events.size();
  pending_events_ -= dropped;
  if (it->second.has_write) --dirty_;
  pending_.erase(it);
  progress_.notify_all();
  return dropped;
}

std::size_t StoreWriter::pending_bytes(const std::string& job_id) const {
  std::lock_guard lock(mutex_);
  auto it = pending_.find(job_id);
  return it == pending_.end() ? 0 : it->second.bytes;
}

void StoreWriter::Loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (dirty_ == 0) {
      work_.wait(lock, [&] { return stopping_ || dirty_ > 0; });
    } else {
      work_.wait_for(lock, options_.flush_interval, [&] {
        return stopping_ || urgent_ || pending_events_ >= options_.batch_events;
      });
    }
    if (dirty_ > 0) RunBatch(lock);
    if (stopping_) {
      // One more pass for what came in meanwhile; what still fails is lost.
      if (dirty_ > 0) RunBatch(lock);
      for (const auto& [id, p] : pending_) {
        if (p.has_write) {
          spdlog::error("job {}: {} event(s) could not be stored: {}", id,
                        p.write.events.size(), p.error);
        }
      }
      exited_ = true;
      progress_.notify_all();
      return;
    }
  }
}

void StoreWriter::RunBatch(std::unique_lock<std::mutex>& lock) {
  std::vector<std::string> ids;
  std::vector<JobWrite> batch;
  for (auto& [id, p] : pending_) {
    if (!p.has_write) continue;
    ids.push_back(id);
    batch.push_back(std::move(p.write));
    p.write = JobWrite();
    p.has_write = false;
    p.bytes = 0;
    p.in_flight = p.appended;
  }
  dirty_ = 0;
  pending_events_ = 0;
  urgent_ = false;
  progress_.notify_all();  // writers held back by the bound may go on
  lock.unlock();

  std::vector<std::string> errors(batch.size());
  try {
    const auto commit_start = std::chrono::steady_clock::now();
    store_.WriteBatch(batch);
    if (options_.on_commit) {
      // Its own try: an observer's error must not make a stored batch retried.
      try {
        options_.on_commit(batch, std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                                commit_start).count());
      } catch (const std::exception& e) {
        spdlog::error("job store writer: commit observer: {}", e.what());
      }
    }
  } catch (const std::exception& batch_error) {
    // Find the job(s) at fault: each alone, in its own transaction.
    for (std::size_t i = 0; i < batch.size(); ++i) {
      try {
        store_.WriteBatch({batch[i]});
      } catch (const std::exception& e) {
        errors[i] = e.what();
      } catch (...) {
        errors[i] = "unknown store error";
      }
    }
  } catch (...) {
    for (auto& error : errors) error = "unknown store error";
  }

  // Report what is stored before releasing waiters, so a caller whose
  // durable write returned finds its events where watchers read them.
  std::vector<v1::JobEvent> stored;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    if (!errors[i].empty()) continue;
    stored.insert(stored.end(), std::make_move_iterator(batch[i].events.begin()),
                  std::make_move_iterator(batch[i].events.end()));
  }
  try {
    if (!stored.empty() && on_stored_) on_stored_(stored);
  } catch (const std::exception& e) {
    spdlog::error("job store writer: {}", e.what());
  }

  std::vector<std::pair<std::string, std::string>> newly_failed;
  lock.lock();
  for (std::size_t i = 0; i < batch.size(); ++i) {
    auto it = pending_.find(ids[i]);
    if (it == pending_.end()) continue;  // discarded meanwhile
    Pending& p = it->second;
    if (errors[i].empty()) {
      p.stored = std::max(p.stored, p.in_flight);
      p.error.clear();
      if (v1::IsTerminal(batch[i].record.state()) && !p.has_write) pending_.erase(it);
      continue;
    }
    // Keep the events (they go first again) and the newest record.
    if (p.error.empty()) newly_failed.emplace_back(ids[i], errors[i]);
    p.error = errors[i];
    p.failed = std::max(p.failed, p.in_flight);
    JobWrite& failed = batch[i];
    std::size_t bytes = 0;
    for (const v1::JobEvent& event : failed.events) bytes += event.ByteSizeLong();
    pending_events_ += failed.events.size();
    failed.events.insert(failed.events.end(), std::make_move_iterator(p.write.events.begin()),
                         std::make_move_iterator(p.write.events.end()));
    if (p.has_write) {
      failed.record = std::move(p.write.record);
      if (p.write.checkpoint) failed.checkpoint = std::move(p.write.checkpoint);
    } else {
      p.has_write = true;
      ++dirty_;
    }
    p.write = std::move(failed);
    p.bytes += bytes;
  }
  progress_.notify_all();
  lock.unlock();
  try {
    for (const auto& [id, message] : newly_failed) {
      spdlog::error("job {}: cannot store its events: {}", id, message);
      if (on_job_error_) on_job_error_(id, message);
    }
  } catch (const std::exception& e) {
    spdlog::error("job store writer: {}", e.what());
  } catch (...) {
    spdlog::error("job store writer: unknown error");
  }
  lock.lock();
}

}  // namespace railstab::jobs
