// The HTTP side of railstab-server (--http, docs/dashboard.md): the live
// dashboard page and its static files, a small read-only JSON API, the
// server-sent-event streams the page follows, and /metrics. cpp-httplib
// (Debian's libcpp-httplib-dev) on its own thread pool; nothing here runs on
// a job's thread or the store writer's.
//
// Events: /events?job=ID&from=SEQ relays the job's stored events as WatchJob
// does (an EventFeed: ring, then store). Each stream holds at most
// HttpOptions::stream_buffer (256) events read ahead of its socket; when a slow client lets it
// fill up, the oldest time-history, HIL-telemetry/timing and progress events
// are dropped (counted, and announced to the client by a `dropped` event);
// state changes, summaries, Pareto fronts, logs and HIL state/fault events
// are never dropped.
//
// Auth: with a token, every route needs it, as "Authorization: Bearer
// <token>" or as ?token=<token> (for the page and EventSource, which cannot
// set headers); 401 otherwise.
#pragma once

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "metrics.h"
#include "runner/event_hub.h"
#include "runner/job_runner.h"
#include "runner/job_store.h"
#include "token_auth.h"

namespace httplib {
class Server;
}

namespace railstab::server {

struct HttpOptions {
  std::string listen;            // host:port; empty: no HTTP
  bool allow_public = false;     // a non-loopback host needs it
  std::filesystem::path web_dir; // the page's files; empty: next to the binary
  std::size_t max_streams = 16;  // concurrent SSE streams
  std::size_t stream_buffer = 256;  // events one stream reads ahead of its socket
};

// Throws std::invalid_argument unless `listen` is HOST:PORT with a loopback
// host (127.0.0.0/8, ::1, localhost) or `allow_public`.
void CheckHttpListen(const std::string& listen, bool allow_public);

class HttpDashboard {
 public:
  HttpDashboard(HttpOptions options, const jobs::JobStore& store, jobs::EventHub& hub,
                jobs::JobRunner& runner, ServerMetrics& metrics, TokenAuth auth);
  ~HttpDashboard();  // Stop()
  HttpDashboard(const HttpDashboard&) = delete;
  HttpDashboard& operator=(const HttpDashboard&) = delete;

  // Binds (throws when it cannot) and serves on a thread of its own.
  void Start();
  int port() const { return port_; }
  // Ends every stream and stops the server. Idempotent.
  void Stop();

  // Something changed in the store (job-list streams look again).
  void NotifyChange();

 private:
  void Routes();
  bool Authorized(const void* request) const;

  HttpOptions options_;
  const jobs::JobStore& store_;
  jobs::EventHub& hub_;
  jobs::JobRunner& runner_;
  ServerMetrics& metrics_;
  const TokenAuth auth_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;

  // Streams wait here for news or for the stop.
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t change_count_ = 0;
  bool stopping_ = false;
};

}  // namespace railstab::server
