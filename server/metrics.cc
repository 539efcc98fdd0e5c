#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "railstab/v1/job_state.h"
#include "stream_reactors.h"

namespace railstab::server {
namespace {

const std::vector<double> kDurationBounds = {0.1, 0.5, 1, 2, 5, 10, 30, 60, 120, 300, 600, 1800, 3600};
const std::vector<double> kCommitBounds = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                           0.05,   0.1,   0.25,   0.5,   1};

// Prometheus sample values: Go-style floats, +Inf/-Inf/NaN spelled out.
std::string Number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string Escape(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string Label(const std::string& name, const std::string& value) {
  return name + "=\"" + Escape(value) + "\"";
}

void Header(std::string& out, const std::string& name, const char* type, const char* help) {
  out += "# HELP " + name + " " + help + "\n";
  out += "# TYPE " + name + " " + type + "\n";
}

void Sample(std::string& out, const std::string& name, const std::string& labels, double value) {
  out += name;
  if (!labels.empty()) out += "{" + labels + "}";
  out += " " + Number(value) + "\n";
}

double Seconds(const google::protobuf::Timestamp& t) {
  return static_cast<double>(t.seconds()) + 1e-9 * t.nanos();
}

constexpr v1::JobState kStates[] = {v1::QUEUED,    v1::RUNNING,   v1::SUCCEEDED,
                                    v1::FAILED,    v1::CANCELLED, v1::INTERRUPTED};

}  // namespace

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), counts_(bounds_.size() + 1, 0) {}

void Histogram::Observe(double value) {
  std::size_t i = 0;
  while (i < bounds_.size() && value > bounds_[i]) ++i;
  ++counts_[i];
  ++count_;
  sum_ += value;
}

void Histogram::Write(std::string& out, const std::string& name, const std::string& labels) const {
  const std::string prefix = labels.empty() ? "" : labels + ",";
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < bounds_.size(); ++i) {
    cumulative += counts_[i];
    Sample(out, name + "_bucket", prefix + Label("le", Number(bounds_[i])),
           static_cast<double>(cumulative));
  }
  Sample(out, name + "_bucket", prefix + Label("le", "+Inf"), static_cast<double>(count_));
  Sample(out, name + "_sum", labels, sum_);
  Sample(out, name + "_count", labels, static_cast<double>(count_));
}

ServerMetrics::ServerMetrics() : commit_seconds_(kCommitBounds) {}

void ServerMetrics::SetChangeListener(std::function<void()> listener) {
  std::lock_guard lock(mutex_);
  change_listener_ = std::move(listener);
}

void ServerMetrics::ObserveCommit(const std::vector<jobs::JobWrite>& batch, double commit_seconds) {
  std::function<void()> listener;
  {
    std::lock_guard lock(mutex_);
    commit_seconds_.Observe(commit_seconds);
    for (const jobs::JobWrite& write : batch) {
      const v1::Job& record = write.record;
      stored_events_ += write.events.size();
      for (const v1::JobEvent& event : write.events) {
        if (event.has_state_change()) {
          const v1::JobState state = event.state_change().state();
          ++transitions_[{record.kind(), v1::JobState_Name(state)}];
          if (v1::IsTerminal(state)) {
            if (record.has_started_at() && record.has_finished_at()) {
              auto it = durations_.try_emplace(record.kind(), kDurationBounds).first;
              it->second.Observe(
                  std::max(0.0, Seconds(record.finished_at()) - Seconds(record.started_at())));
            }
          }
          if (state != v1::RUNNING) {
            job_evaluations_.erase(record.id());
            job_evaluation_rate_.erase(record.id());
            hil_.erase(record.id());
          }
        } else if (event.has_pareto_front()) {
          const v1::ParetoFront& front = event.pareto_front();
          auto [it, inserted] = job_evaluations_.try_emplace(record.id(), 0);
          // A resumed run reports its evaluations from the checkpoint on;
          // count only what is new since this server saw the job.
          if (!inserted && front.evaluations() > it->second) {
            evaluations_ += front.evaluations() - it->second;
          } else if (inserted) {
            evaluations_ += front.evaluations();
          }
          it->second = std::max<std::uint64_t>(it->second, front.evaluations());
          if (front.elapsed_s() > 0) {
            job_evaluation_rate_[record.id()] =
                static_cast<double>(front.evaluations()) / front.elapsed_s();
          }
        } else if (event.has_hil_timing()) {
          const v1::HilTiming& t = event.hil_timing();
          hil_[record.id()] = {t.lateness_p99_us(), t.lateness_max_us(), t.exec_p99_us(),
                               t.overruns(),        t.rx_missed(),       t.cycles()};
        }
      }
    }
    listener = change_listener_;
  }
  if (listener) listener();
}

std::string ServerMetrics::Render(const jobs::JobStore& store, const jobs::JobRunner& runner,
                                  const jobs::EventHub& hub) const {
  std::string out;
  out.reserve(8192);

  // Jobs by kind and state, from the store.
  const auto counts = store.CountJobs();
  std::map<std::string, std::map<v1::JobState, std::int64_t>> by_kind;
  for (const auto& c : counts) by_kind[c.kind][c.state] += c.count;
  Header(out, "railstab_jobs", "gauge", "Jobs in the store by kind and state.");
  for (const auto& [kind, states] : by_kind) {
    for (v1::JobState state : kStates) {
      auto it = states.find(state);
      Sample(out, "railstab_jobs", Label("kind", kind) + "," + Label("state", v1::JobState_Name(state)),
             static_cast<double>(it == states.end() ? 0 : it->second));
    }
  }
  Header(out, "railstab_queue_length", "gauge", "Jobs queued in this server's runner.");
  Sample(out, "railstab_queue_length", "", static_cast<double>(runner.queued()));
  Header(out, "railstab_jobs_running", "gauge", "Jobs running in this server's runner.");
  Sample(out, "railstab_jobs_running", "", static_cast<double>(runner.running()));

  Header(out, "railstab_watchers", "gauge", "Open event streams by transport.");
  Sample(out, "railstab_watchers", Label("transport", "grpc"),
         static_cast<double>(WatchReactor::active.load()));
  Sample(out, "railstab_watchers", Label("transport", "sse"),
         static_cast<double>(sse_streams.load()));
  Header(out, "railstab_event_subscribers", "gauge",
         "Watchers registered with the event hub (all transports, co-simulations included).");
  Sample(out, "railstab_event_subscribers", "", static_cast<double>(hub.SubscriberCount()));
  Header(out, "railstab_stream_dropped_events_total", "counter",
         "Time-history, telemetry and progress events not sent to a slow dashboard client.");
  Sample(out, "railstab_stream_dropped_events_total", Label("transport", "sse"),
         static_cast<double>(sse_dropped.load()));
  Header(out, "railstab_http_requests_total", "counter", "HTTP requests served by the dashboard.");
  Sample(out, "railstab_http_requests_total", "", static_cast<double>(http_requests.load()));
  Header(out, "railstab_http_unauthorized_total", "counter",
         "HTTP requests refused with 401 (no or wrong token).");
  Sample(out, "railstab_http_unauthorized_total", "", static_cast<double>(http_unauthorized.load()));

  std::lock_guard lock(mutex_);
  Header(out, "railstab_job_transitions_total", "counter",
         "State changes stored by the job runner since the server started, by kind and new state.");
  for (const auto& [key, n] : transitions_) {
    Sample(out, "railstab_job_transitions_total",
           Label("kind", key.first) + "," + Label("state", key.second), static_cast<double>(n));
  }
  Header(out, "railstab_job_duration_seconds", "histogram",
         "Wall time from RUNNING to the terminal state of the jobs that ran on this server, by kind.");
  for (const auto& [kind, histogram] : durations_) {
    histogram.Write(out, "railstab_job_duration_seconds", Label("kind", kind));
  }
  Header(out, "railstab_store_commit_seconds", "histogram",
         "Wall time of one store-writer batch transaction (events of all running jobs).");
  commit_seconds_.Write(out, "railstab_store_commit_seconds", "");
  Header(out, "railstab_stored_events_total", "counter", "Job events stored by the store writer.");
  Sample(out, "railstab_stored_events_total", "", static_cast<double>(stored_events_));
  Header(out, "railstab_optimisation_evaluations_total", "counter",
         "Candidates evaluated by optimisation jobs (from their Pareto-front events).");
  Sample(out, "railstab_optimisation_evaluations_total", "", static_cast<double>(evaluations_));
  Header(out, "railstab_optimisation_evaluations_per_second", "gauge",
         "Evaluations per second of a running optimisation over its run so far (latest front).");
  for (const auto& [job, rate] : job_evaluation_rate_) {
    Sample(out, "railstab_optimisation_evaluations_per_second", Label("job", job), rate);
  }
  // HIL: the latest hil_timing event of each running session.
  Header(out, "railstab_hil_lateness_p99_seconds", "gauge",
         "99th percentile of cycle start lateness, latest hil_timing event of a running session.");
  for (const auto& [job, t] : hil_) {
    Sample(out, "railstab_hil_lateness_p99_seconds", Label("job", job), t.lateness_p99_us * 1e-6);
  }
  Header(out, "railstab_hil_lateness_max_seconds", "gauge",
         "Largest cycle start lateness, latest hil_timing event of a running session.");
  for (const auto& [job, t] : hil_) {
    Sample(out, "railstab_hil_lateness_max_seconds", Label("job", job), t.lateness_max_us * 1e-6);
  }
  Header(out, "railstab_hil_exec_p99_seconds", "gauge",
         "99th percentile of the cycle's execution time, latest hil_timing event.");
  for (const auto& [job, t] : hil_) {
    Sample(out, "railstab_hil_exec_p99_seconds", Label("job", job), t.exec_p99_us * 1e-6);
  }
  Header(out, "railstab_hil_overruns", "gauge",
         "Cycles that overran their period so far in a running session (latest hil_timing event).");
  for (const auto& [job, t] : hil_) {
    Sample(out, "railstab_hil_overruns", Label("job", job), static_cast<double>(t.overruns));
  }
  Header(out, "railstab_hil_rx_missed", "gauge",
         "Cycles without a measurement from the rig so far in a running session.");
  for (const auto& [job, t] : hil_) {
    Sample(out, "railstab_hil_rx_missed", Label("job", job), static_cast<double>(t.rx_missed));
  }
  return out;
}

}  // namespace railstab::server
