// Everything a railstab server is, in one object: the job store, runner and
// event hub under a data folder, the JobService, health checking and
// reflection, on a TCP port and/or in process. `railstab-server` runs one
// on --listen; `railstab run` without --server runs one in process, so both
// go through the same service code.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <filesystem>
#include <memory>
#include <string>

#include <grpcpp/channel.h>
#include <grpcpp/server.h>

#include "http_dashboard.h"
#include "kinds/job_kinds.h"
#include "metrics.h"
#include "runner/job_runner.h"
#include "runner/retention.h"
#include "worker_fanout.h"

namespace railstab::server {

struct ServerOptions {
  std::string listen = "127.0.0.1:50051";  // empty: in-process only
  std::filesystem::path data_dir = "railstab-data";
  jobs::RunnerOptions runner;
  std::string tls_cert_file;  // with tls_key_file: serve TLS
  std::string tls_key_file;
  std::string token;          // non-empty: bearer-token auth
  jobs::KindOptions kinds;    // HIL rigs, the emulator's path
  HttpOptions http;           // listen non-empty: the dashboard and /metrics
  jobs::RetentionPolicy retention;  // finished jobs pruned at start and periodically
  std::chrono::seconds prune_interval{600};
  // --fanout: optimisation batches and sweep points go to the WorkerService
  // of these servers (worker_fanout.h); the token is set from `token` at Start.
  FanoutOptions fanout;
};

class JobServiceImpl;
class WorkerServiceImpl;

class ServiceHost {
 public:
  explicit ServiceHost(ServerOptions options);
  ~ServiceHost();
  ServiceHost(const ServiceHost&) = delete;
  ServiceHost& operator=(const ServiceHost&) = delete;

  // Recovers the store, starts the workers and the server. Throws when the
  // port cannot be bound.
  void Start();
  // The bound port (useful with --listen HOST:0); 0 when in-process only.
  int port() const { return port_; }
  // The dashboard's bound port; 0 without --http.
  int http_port() const { return dashboard_ ? dashboard_->port() : 0; }
  std::shared_ptr<grpc::Channel> InProcessChannel();

  // Health NOT_SERVING and no new jobs; running jobs get `grace` to finish,
  // then are recorded INTERRUPTED; then the server stops. Idempotent.
  void Shutdown(std::chrono::milliseconds grace);

 private:
  ServerOptions options_;
  // Declared first: the hub's writer reports to it until the hub is gone.
  std::unique_ptr<ServerMetrics> metrics_;
  std::unique_ptr<jobs::JobStore> store_;
  std::unique_ptr<jobs::EventHub> hub_;
  std::unique_ptr<jobs::JobRunner> runner_;
  std::unique_ptr<JobServiceImpl> service_;
  std::unique_ptr<WorkerServiceImpl> worker_service_;
  std::shared_ptr<WorkerFanout> fanout_;  // shared with the optimisation and sweep kinds
  std::unique_ptr<HttpDashboard> dashboard_;
  std::unique_ptr<grpc::Server> server_;
  // Retention (options_.retention): prunes every prune_interval until Shutdown.
  std::thread pruner_;
  std::mutex pruner_mutex_;
  std::condition_variable pruner_wake_;
  bool pruner_stop_ = false;
  int port_ = 0;
  bool shut_down_ = false;
};

}  // namespace railstab::server
