#include "service_host.h"

#include <stdexcept>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <spdlog/spdlog.h>

#include "core/read_file.h"
#include "job_service.h"
#include "kinds/job_kinds.h"
#include "reflection_auth.h"
#include "worker_service.h"

namespace railstab::server {
namespace {

std::string ReadFile(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  if (!bytes) throw std::runtime_error("cannot read " + path);
  return std::move(*bytes);
}

std::shared_ptr<grpc::ServerCredentials> Credentials(const ServerOptions& options) {
  if (options.tls_cert_file.empty() != options.tls_key_file.empty()) {
    throw std::runtime_error("--tls-cert and --tls-key must be given together");
  }
  if (options.tls_cert_file.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back(
      {ReadFile(options.tls_key_file), ReadFile(options.tls_cert_file)});
  return grpc::SslServerCredentials(ssl);
}

constexpr int kMaxMessageBytes = 64 << 20;  // a spec with a long track table

}  // namespace

ServiceHost::ServiceHost(ServerOptions options) : options_(std::move(options)) {}

ServiceHost::~ServiceHost() {
  Shutdown(std::chrono::milliseconds(0));
  if (metrics_) metrics_->SetChangeListener(nullptr);
  dashboard_.reset();
}

void ServiceHost::Start() {
  if (!options_.http.listen.empty()) {
    CheckHttpListen(options_.http.listen, options_.http.allow_public);  // before any work
  }
  metrics_ = std::make_unique<ServerMetrics>();
  store_ = std::make_unique<jobs::JobStore>(options_.data_dir);
  jobs::EventHubOptions hub_options;
  hub_options.writer.on_commit = [metrics = metrics_.get()](const std::vector<jobs::JobWrite>& batch,
                                                            double seconds) {
    metrics->ObserveCommit(batch, seconds);
  };
  hub_ = std::make_unique<jobs::EventHub>(*store_, hub_options);
  if (!options_.fanout.target.empty()) {
    FanoutOptions fanout = options_.fanout;
    // Workers share the token file: the coordinator calls them with its first token.
    if (fanout.token.empty()) fanout.token = FirstToken(options_.token);
    fanout_ = std::make_shared<WorkerFanout>(std::move(fanout));
    options_.kinds.fanout = [fanout = fanout_](const v1::Optimisation& spec) {
      return fanout->ForJob(spec);
    };
    options_.kinds.point_runner = [fanout = fanout_] { return fanout->ForSweep(); };
    spdlog::info("optimisation batches and sweep points fan out to {} (round_robin, {} in flight "
                 "per job)",
                 options_.fanout.target, options_.fanout.in_flight);
  }
  runner_ = std::make_unique<jobs::JobRunner>(*store_, *hub_, jobs::DefaultJobKinds(options_.kinds),
                                              options_.runner);
  const auto [interrupted, requeued] = runner_->Recover();
  if (interrupted || requeued) {
    spdlog::info("recovered the store: {} job(s) interrupted, {} re-queued", interrupted, requeued);
  }
  const auto now_s = [] {
    return std::chrono::duration_cast<std::chrono::seconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  try {
    jobs::PruneJobs(*runner_, *store_, options_.retention, now_s());
  } catch (const std::exception& e) {
    spdlog::warn("retention: {}", e.what());
  }
  service_ = std::make_unique<JobServiceImpl>(*store_, *hub_, *runner_, TokenAuth(options_.token),
                                              options_.kinds.hil_rigs);
  worker_service_ = std::make_unique<WorkerServiceImpl>(options_.runner.limits,
                                                        TokenAuth(options_.token), options_.kinds);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  if (!options_.listen.empty()) {
    builder.AddListeningPort(options_.listen, Credentials(options_), &port_);
  }
  builder.SetMaxReceiveMessageSize(kMaxMessageBytes);
  builder.RegisterService(service_.get());
  builder.RegisterService(worker_service_.get());
  // Reflection needs the token too when auth is on (reflection_auth.h).
  if (auto interceptors = ReflectionAuthInterceptors(TokenAuth(options_.token));
      !interceptors.empty()) {
    builder.experimental().SetInterceptorCreators(std::move(interceptors));
  }
  server_ = builder.BuildAndStart();
  if (!server_ || (!options_.listen.empty() && port_ == 0)) {
    throw std::runtime_error("cannot listen on " + options_.listen);
  }
  server_->GetHealthCheckService()->SetServingStatus(true);
  runner_->Start();
  if (options_.retention.enabled()) {
    pruner_ = std::thread([this, now_s] {
      std::unique_lock lock(pruner_mutex_);
      while (!pruner_wake_.wait_for(lock, options_.prune_interval, [this] { return pruner_stop_; })) {
        lock.unlock();
        try {
          jobs::PruneJobs(*runner_, *store_, options_.retention, now_s());
        } catch (const std::exception& e) {
          spdlog::warn("retention: {}", e.what());
        }
        lock.lock();
      }
    });
  }
  if (!options_.http.listen.empty()) {
    dashboard_ = std::make_unique<HttpDashboard>(options_.http, *store_, *hub_, *runner_, *metrics_,
                                                 TokenAuth(options_.token));
    metrics_->SetChangeListener([dashboard = dashboard_.get()] { dashboard->NotifyChange(); });
    dashboard_->Start();
  }
}

std::shared_ptr<grpc::Channel> ServiceHost::InProcessChannel() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  args.SetMaxSendMessageSize(kMaxMessageBytes);
  return server_->InProcessChannel(args);
}

void ServiceHost::Shutdown(std::chrono::milliseconds grace) {
  if (shut_down_ || !server_) return;
  shut_down_ = true;
  if (pruner_.joinable()) {
    {
      std::lock_guard lock(pruner_mutex_);
      pruner_stop_ = true;
    }
    pruner_wake_.notify_all();
    pruner_.join();
  }
  server_->GetHealthCheckService()->SetServingStatus(false);
  spdlog::info("shutting down: no new jobs, {} running get {} ms to finish", runner_->running(),
               grace.count());
  runner_->Drain(grace);
  if (dashboard_) {
    metrics_->SetChangeListener(nullptr);
    dashboard_->Stop();
  }
  // Watch streams of finished jobs have ended; idle ones are cancelled.
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  server_->Wait();
  spdlog::info("server stopped");
}

}  // namespace railstab::server
