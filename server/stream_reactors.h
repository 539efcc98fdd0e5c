// Server-streaming reactors of the job service, one object per RPC. Each
// owns its state, never waits inside a reaction, writes the next message
// only after the previous OnWriteDone (so a slow client slows only its own
// stream), and deletes itself in OnDone.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>

#include <grpcpp/support/server_callback.h>

#include "railstab/v1/job_service.pb.h"
#include "runner/event_feed.h"
#include "runner/job_store.h"

namespace railstab::server {

// A stream that fails before its first message (bad id, no auth, ...).
template <class Response>
class FailedWriteReactor final : public grpc::ServerWriteReactor<Response> {
 public:
  explicit FailedWriteReactor(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

// WatchJob: the job's events from a sequence number, history then live.
// The feed's wake runs on the event hub's notifier thread (never a job's);
// a store error ends the stream UNAVAILABLE (the client reconnects).
class WatchReactor final : public grpc::ServerWriteReactor<v1::JobEvent> {
 public:
  WatchReactor(const jobs::JobStore& store, jobs::EventHub& hub, const std::string& job_id,
               std::uint64_t from_sequence);
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

  // Open WatchJob streams of this process (metrics).
  static inline std::atomic<std::int64_t> active{0};

 private:
  // Shared with the feed's wake callback, which may outlive the reactor.
  struct Shared {
    std::mutex mutex;
    WatchReactor* reactor = nullptr;
  };
  // Starts the next write or the finish if one is due; needs shared_->mutex.
  void PumpLocked();

  std::shared_ptr<Shared> shared_;
  std::shared_ptr<jobs::EventFeed> feed_;
  v1::JobEvent current_;
  bool writing_ = false;
  bool finishing_ = false;
};

// FetchResult: the job's result files in chunks of at most 1 MiB.
class FetchReactor final : public grpc::ServerWriteReactor<v1::ResultChunk> {
 public:
  static constexpr std::size_t kChunkBytes = 1 << 20;
  FetchReactor(std::filesystem::path folder, std::deque<v1::ResultFile> files);
  void OnWriteDone(bool ok) override;
  void OnDone() override { delete this; }

 private:
  void WriteNext();

  const std::filesystem::path folder_;
  std::deque<v1::ResultFile> files_;
  std::ifstream in_;
  std::uint64_t offset_ = 0;
  v1::ResultChunk chunk_;
};

}  // namespace railstab::server
