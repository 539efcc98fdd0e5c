// railstab-server: the job service on a TCP port (api.md "Server").
#include "adapter/hil_conversion.h"
#include <csignal>
#include <cstdio>
#include <fstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "service_host.h"
#include "token_auth.h"

int main(int argc, char** argv) {
  using railstab::server::ServerOptions;
  ServerOptions options;
  std::string token_file, port_file, log_level = "info";
  double grace_s = 10;
  auto& limits = options.runner.limits;

  CLI::App app{"railstab-server: gRPC job service for railway bogie hunting stability"};
  app.add_option("--listen", options.listen, "address:port to listen on (port 0: pick one)")
      ->capture_default_str();
  app.add_option("--data", options.data_dir, "folder for the job store and result files")
      ->capture_default_str();
  app.add_option("--workers", options.runner.workers, "jobs run at once (0: hardware threads)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--max-queued", options.runner.max_queued, "queued jobs before RESOURCE_EXHAUSTED")
      ->capture_default_str();
  app.add_option("--max-samples", limits.max_samples, "samples of one simulation")
      ->capture_default_str();
  app.add_option("--max-duration", limits.max_duration, "simulated seconds of one job")
      ->capture_default_str();
  app.add_option("--grace", grace_s, "seconds running jobs get to finish on SIGTERM/SIGINT")
      ->capture_default_str();
  app.add_option("--retain-days", options.retention.retain_days,
                 "delete finished jobs (and their result files) this many days after they "
                 "finished; 0: keep them")
      ->capture_default_str()->check(CLI::Range(0.0, 36500.0));
  app.add_option("--max-jobs", options.retention.max_jobs,
                 "keep at most this many jobs: the oldest finished ones are deleted beyond; "
                 "queued and running jobs are never deleted; 0: no limit")
      ->capture_default_str()->check(CLI::Range(std::int64_t{0}, std::int64_t{100000000}));
  int prune_interval_s = 600;
  app.add_option("--prune-interval", prune_interval_s,
                 "seconds between retention passes (--retain-days, --max-jobs; also one at start)")
      ->capture_default_str()->check(CLI::Range(1, 86400));
  app.add_option("--tls-cert", options.tls_cert_file, "PEM certificate chain (enables TLS)");
  app.add_option("--tls-key", options.tls_key_file, "PEM private key");
  app.add_option("--token-file", token_file,
                 "require 'authorization: Bearer <token>': one token per line, each optionally followed by "
                 "scopes (hil:<rig>, hil:*) that a session on a hardware rig needs");
  app.add_option("--port-file", port_file, "write the bound port to this file once listening");
  app.add_option("--http", options.http.listen,
                 "serve the dashboard and /metrics on HOST:PORT (loopback unless --http-public; "
                 "port 0: pick one)");
  app.add_flag("--http-public", options.http.allow_public,
               "allow --http on a non-loopback address");
  std::string http_port_file;
  app.add_option("--http-port-file", http_port_file,
                 "write the dashboard's bound port to this file once listening");
  app.add_option("--http-web", options.http.web_dir,
                 "folder of the dashboard's page (default: web/ next to this binary)");
  app.add_option("--http-stream-buffer", options.http.stream_buffer,
                 "events a dashboard stream reads ahead of a slow client before it drops "
                 "time-history, telemetry and progress events")
      ->capture_default_str()->check(CLI::PositiveNumber);
  std::string hil_rigs;
  app.add_option("--hil-rigs", hil_rigs, "HIL rig profiles (JSON, docs/hil.md \"Rigs\")");
  app.add_option("--emulator", options.kinds.emulator_path,
                 "railstab-actuator-emulator for EMULATOR rigs (default: next to this binary)");
  app.add_option("--fanout", options.fanout.target,
                 "send optimisation candidate batches and sweep points to the WorkerService of the "
                 "servers behind "
                 "this gRPC target, round_robin (e.g. dns:///railstab-headless:50051 or "
                 "ipv4:127.0.0.1:50052,127.0.0.1:50053; docs/deploy.md \"Workers\")");
  app.add_option("--fanout-deadline", options.fanout.deadline_s,
                 "seconds one batch attempt may take before it is sent to another worker")
      ->capture_default_str()->check(CLI::Range(0.001, 86400.0));
  app.add_option("--fanout-attempts", options.fanout.attempts,
                 "attempts of one batch or sweep point on the workers before it is evaluated or "
                 "run here")
      ->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--fanout-in-flight", options.fanout.in_flight,
                 "batches outstanding per optimisation job, points per sweep job (about 2 per "
                 "worker)")
      ->capture_default_str()->check(CLI::Range(1, 4096));
  app.add_option("--fanout-batch", options.fanout.batch,
                 "candidates per batch sent to a worker (split over its cores there)")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--fanout-ca", options.fanout.ca_file,
                 "PEM root certificates: TLS to the workers (default plaintext)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  options.prune_interval = std::chrono::seconds(prune_interval_s);

  spdlog::set_default_logger(spdlog::stderr_color_mt("railstab-server"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%t] %v");

  // Signals are taken by sigwait below, never by an arbitrary thread.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    if (!token_file.empty()) options.token = railstab::server::ReadTokenTable(token_file);
    if (!hil_rigs.empty()) options.kinds.hil_rigs = railstab::jobs::LoadHilRigs(hil_rigs);
    for (const auto& rig : options.kinds.hil_rigs.rigs()) {
      if (rig.kind() == railstab::v1::HilRig::UDP && options.token.empty())
        spdlog::warn("rig '{}' is hardware and the server has no --token-file: any client may start a session "
                     "on it (docs/hil.md, \"Rigs\")", rig.id());
    }
    railstab::server::ServiceHost host(options);
    host.Start();
    const std::string host_part = options.listen.substr(0, options.listen.rfind(':'));
    spdlog::info("listening on {}:{} (data {}, {}, {})", host_part, host.port(),
                 options.data_dir.string(), options.tls_cert_file.empty() ? "plaintext" : "TLS",
                 options.token.empty() ? "no auth" : "token auth");
    std::printf("listening on %s:%d\n", host_part.c_str(), host.port());
    std::fflush(stdout);
    if (host.http_port()) {
      std::printf("dashboard on http://%s:%d/\n",
                  options.http.listen.substr(0, options.http.listen.rfind(':')).c_str(),
                  host.http_port());
      std::fflush(stdout);
    }
    if (!http_port_file.empty() && host.http_port()) {
      const std::string tmp = http_port_file + ".tmp";
      std::ofstream(tmp) << host.http_port() << '\n';
      std::rename(tmp.c_str(), http_port_file.c_str());
    }
    if (!port_file.empty()) {
      const std::string tmp = port_file + ".tmp";
      std::ofstream(tmp) << host.port() << '\n';
      std::rename(tmp.c_str(), port_file.c_str());
    }
    int signal = 0;
    sigwait(&signals, &signal);
    spdlog::info("received {}", signal == SIGTERM ? "SIGTERM" : "SIGINT");
    host.Shutdown(std::chrono::milliseconds(static_cast<long>(grace_s * 1000)));
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
  return 0;
}
