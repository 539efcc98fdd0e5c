#include "stream_reactors.h"

#include <spdlog/spdlog.h>

#include "runner/job_errors.h"

namespace railstab::server {

WatchReactor::WatchReactor(const jobs::JobStore& store, jobs::EventHub& hub,
                           const std::string& job_id, std::uint64_t from_sequence)
    : shared_(std::make_shared<Shared>()) {
  active.fetch_add(1, std::memory_order_relaxed);
  shared_->reactor = this;
  std::weak_ptr<Shared> weak = shared_;
  feed_ = std::make_shared<jobs::EventFeed>(store, hub, job_id, from_sequence, [weak] {
    if (auto shared = weak.lock()) {
      std::lock_guard lock(shared->mutex);
      if (shared->reactor) shared->reactor->PumpLocked();
    }
  });
  feed_->Start();
  std::lock_guard lock(shared_->mutex);
  PumpLocked();
}

void WatchReactor::PumpLocked() {
  if (writing_ || finishing_) return;
  jobs::EventFeed::Result next;
  try {
    next = feed_->Next();
  } catch (const jobs::StoreError& e) {
    spdlog::error("watch: {}", e.what());
    finishing_ = true;
    Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, e.what()));
    return;
  } catch (const std::exception& e) {
    spdlog::error("watch: {}", e.what());
    finishing_ = true;
    Finish(grpc::Status(grpc::StatusCode::INTERNAL, e.what()));
    return;
  }
  switch (next.status) {
    case jobs::EventFeed::Status::kEvent:
      current_ = std::move(next.event);
      writing_ = true;
      StartWrite(&current_);
      break;
    case jobs::EventFeed::Status::kEnd:
      finishing_ = true;
      Finish(grpc::Status::OK);
      break;
    case jobs::EventFeed::Status::kWait:
      break;
  }
}

void WatchReactor::OnWriteDone(bool ok) {
  std::lock_guard lock(shared_->mutex);
  writing_ = false;
  if (!ok) {
    // The client went away or the call was cancelled.
    if (!finishing_) {
      finishing_ = true;
      Finish(grpc::Status::CANCELLED);
    }
    return;
  }
  PumpLocked();
}

void WatchReactor::OnCancel() {
  std::lock_guard lock(shared_->mutex);
  if (!finishing_ && !writing_) {
    finishing_ = true;
    Finish(grpc::Status::CANCELLED);
  }
}

void WatchReactor::OnDone() {
  {
    std::lock_guard lock(shared_->mutex);
    shared_->reactor = nullptr;
  }
  feed_->Stop();
  active.fetch_sub(1, std::memory_order_relaxed);
  delete this;
}

FetchReactor::FetchReactor(std::filesystem::path folder, std::deque<v1::ResultFile> files)
    : folder_(std::move(folder)), files_(std::move(files)) {
  WriteNext();
}

void FetchReactor::WriteNext() {
  if (files_.empty()) {
    Finish(grpc::Status::OK);
    return;
  }
  const v1::ResultFile& file = files_.front();
  if (!in_.is_open()) {
    in_.open(folder_ / file.name(), std::ios::binary);
    offset_ = 0;
    if (!in_) {
      Finish(grpc::Status(grpc::StatusCode::NOT_FOUND, "cannot open result file " + file.name()));
      return;
    }
  }
  std::string data(kChunkBytes, '\0');
  in_.read(data.data(), static_cast<std::streamsize>(data.size()));
  data.resize(static_cast<std::size_t>(in_.gcount()));
  chunk_.Clear();
  chunk_.set_file(file.name());
  chunk_.set_offset(offset_);
  chunk_.set_file_size(file.size_bytes());
  offset_ += data.size();
  const bool last = in_.eof() || offset_ >= file.size_bytes();
  chunk_.set_last(last);
  *chunk_.mutable_data() = std::move(data);
  if (last) {
    in_.close();
    in_.clear();
    files_.pop_front();
  }
  StartWrite(&chunk_);
}

void FetchReactor::OnWriteDone(bool ok) {
  if (!ok) {
    Finish(grpc::Status::CANCELLED);
    return;
  }
  WriteNext();
}

}  // namespace railstab::server
