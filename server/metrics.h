// Server metrics in the Prometheus text exposition format (version 0.0.4),
// written by hand: prometheus-cpp is not packaged in Debian 12. The names,
// units and labels are listed in docs/dashboard.md.
//
// Where the numbers come from, so that no job thread pays for them:
//  - the store writer's commit observer (ObserveCommit, on the writer
//    thread, once per batch): state changes by kind, job durations,
//    optimisation evaluations, the latest HIL timing, the commit time;
//  - at scrape time (Render): jobs by kind and state from the store (one
//    GROUP BY query), queue length and running jobs from the runner,
//    watchers from the stream counters below.
// Thread-safe: one mutex around the observed state (taken by the writer
// once per batch and by a scrape), atomics for the stream counters.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "runner/job_runner.h"
#include "runner/job_store.h"

namespace railstab::server {

// A cumulative histogram with fixed upper bounds (seconds).
class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void Observe(double value);
  // Appends the _bucket, _sum and _count lines; `labels` without braces,
  // e.g. `kind="optimisation"` (may be empty).
  void Write(std::string& out, const std::string& name, const std::string& labels) const;

 private:
  std::vector<double> bounds_;
  std::vector<std::uint64_t> counts_;  // per bucket, not cumulative
  std::uint64_t count_ = 0;
  double sum_ = 0;
};

class ServerMetrics {
 public:
  ServerMetrics();

  // The store writer's commit observer (StoreWriterOptions::on_commit).
  void ObserveCommit(const std::vector<jobs::JobWrite>& batch, double commit_seconds);
  // Called (writer thread) after each observed commit; the dashboard uses
  // it to wake its job-list streams.
  void SetChangeListener(std::function<void()> listener);

  // Server-sent-event streams of the dashboard.
  std::atomic<std::int64_t> sse_streams{0};
  std::atomic<std::uint64_t> sse_dropped{0};
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> http_unauthorized{0};

  // The whole exposition.
  std::string Render(const jobs::JobStore& store, const jobs::JobRunner& runner,
                     const jobs::EventHub& hub) const;

 private:
  struct HilTiming {
    double lateness_p99_us = 0, lateness_max_us = 0, exec_p99_us = 0;
    std::uint64_t overruns = 0, rx_missed = 0, cycles = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> transitions_;  // kind, state
  std::map<std::string, Histogram> durations_;                               // by kind
  Histogram commit_seconds_;
  std::uint64_t stored_events_ = 0;
  std::uint64_t evaluations_ = 0;
  std::map<std::string, std::uint64_t> job_evaluations_;  // running optimisations
  std::map<std::string, double> job_evaluation_rate_;     // evaluations / s, latest front
  std::map<std::string, HilTiming> hil_;                  // running HIL sessions
  std::function<void()> change_listener_;
};

}  // namespace railstab::server
