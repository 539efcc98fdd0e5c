#include "commands.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "adapter/design_export.h"
#include "adapter/hil_conversion.h"
#include "adapter/spec_json.h"
#include "core/errors.h"
#include "health_check.h"
#include "job_client.h"
#include "json_output.h"
#include "output.h"
#include "progress_display.h"
#include "railstab/v1/job_state.h"
#include "service_host.h"
#include "spec_file.h"

namespace railstab::client {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void OnInterrupt(int) { g_interrupted = true; }

// A job that did not succeed can still have a summary: a cancelled
// optimisation's is that of its last complete generation.
int OutcomeExit(const v1::Job& job, bool json, const std::filesystem::path& results = {}) {
  if (json) {
    std::printf("%s\n", OutcomeJson(job).c_str());
  } else if (job.state() == v1::SUCCEEDED ||
             job.summary().kind_case() != v1::Summary::KIND_NOT_SET) {
    const std::string summary = HumanSummary(job, results);
    if (!summary.empty()) std::printf("%s\n", summary.c_str());
  }
  if (job.state() == v1::SUCCEEDED) return kExitOk;
  std::fprintf(stderr, "railstab: job %s %s%s%s\n", job.id().c_str(),
               v1::JobState_Name(job.state()).c_str(), job.message().empty() ? "" : ": ",
               job.message().c_str());
  return kExitJobNotSucceeded;
}

// Follows a job to its end with progress on stderr; Ctrl-C cancels it.
v1::Job FollowWithProgress(Connection& connection, const std::string& job_id, bool show,
                           std::optional<int> generations) {
  ProgressDisplay display(show, generations);
  g_interrupted = false;
  auto previous = std::signal(SIGINT, OnInterrupt);
  std::atomic<bool> done{false};
  std::thread canceller([&] {
    while (!done) {
      if (g_interrupted.exchange(false)) {
        std::fprintf(stderr, "\nrailstab: cancelling job %s\n", job_id.c_str());
        try {
          CancelJob(connection, job_id);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "railstab: cancel failed: %s\n", e.what());
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  struct Join {
    std::atomic<bool>& done;
    std::thread& thread;
    void (*previous)(int);
    ~Join() {
      done = true;
      thread.join();
      std::signal(SIGINT, previous);
    }
  } join{done, canceller, previous};
  v1::Job job = FollowJob(connection, job_id, [&](const v1::JobEvent& e) { display.OnEvent(e); });
  display.Finish();
  return job;
}

int RunOn(Connection& connection, const RunOptions& options, const std::string& data_note) {
  const v1::JobSpec spec = LoadSpecFile(options.spec);
  const v1::Job submitted = Submit(connection, spec);
  std::fprintf(stderr, "railstab: job %s submitted (%s)%s\n", submitted.id().c_str(),
               submitted.kind().c_str(), data_note.c_str());
  v1::Job job =
      FollowWithProgress(connection, submitted.id(), true, RequestedGenerations(spec));
  if (spec.has_optimisation()) *job.mutable_spec() = spec;  // for "generations 37/100"
  std::filesystem::path out;
  if (job.state() == v1::SUCCEEDED || !job.result_files().empty()) {
    out = options.out.empty() ? std::filesystem::path("railstab-results") / job.id() : options.out;
    const auto files = FetchResults(connection, job.id(), out);
    std::fprintf(stderr, "railstab: %zu result file(s) in %s\n", files.size(),
                 out.string().c_str());
  }
  return OutcomeExit(job, options.json, out);
}

v1::JobState ParseState(const std::string& name) {
  v1::JobState state;
  if (!v1::JobState_Parse(name, &state) || state == v1::JOB_STATE_UNSPECIFIED) {
    throw InvalidArgument(fmt::format(
        "--state {} is not a job state (QUEUED, RUNNING, SUCCEEDED, FAILED, CANCELLED, "
        "INTERRUPTED)", name));
  }
  return state;
}

}  // namespace

std::filesystem::path DefaultDataDir() {
  if (const char* dir = std::getenv("RAILSTAB_DATA"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg) {
    return std::filesystem::path(xdg) / "railstab";
  }
  if (const char* home = std::getenv("HOME"); home && *home) {
    return std::filesystem::path(home) / ".local/share/railstab";
  }
  return "railstab-data";
}

int Run(const ConnectionOptions& connection_options, const RunOptions& options) {
  if (!connection_options.server.empty()) {
    Connection connection = Connection::Open(connection_options);
    return RunOn(connection, options, "");
  }
  server::ServerOptions server_options;
  server_options.listen.clear();  // in process only
  server_options.data_dir = options.data_dir.empty() ? DefaultDataDir() : options.data_dir;
  server_options.runner.workers = options.workers;
  if (!options.hil_rigs.empty()) server_options.kinds.hil_rigs = jobs::LoadHilRigs(options.hil_rigs);
  server::ServiceHost host(server_options);
  host.Start();
  Connection connection(host.InProcessChannel(), "");
  const int code =
      RunOn(connection, options, ", embedded server, data in " + server_options.data_dir.string());
  host.Shutdown(std::chrono::milliseconds(0));
  return code;
}

int SubmitCommand(const ConnectionOptions& options, const std::filesystem::path& spec_path,
                  bool json) {
  Connection connection = Connection::Open(options);
  const v1::Job job = Submit(connection, LoadSpecFile(spec_path));
  if (json) {
    std::printf("%s\n", OutcomeJson(job).c_str());
  } else {
    std::printf("%s\n", job.id().c_str());
  }
  return kExitOk;
}

int WatchCommand(const ConnectionOptions& options, const std::string& job_id,
                 std::uint64_t from_sequence, bool json, bool events) {
  Connection connection = Connection::Open(options);
  // Only an optimisation's spec is needed (its generations); other specs can
  // carry a whole track.
  v1::JobSpec spec;
  if (GetJob(connection, job_id).kind() == "optimisation") {
    spec = GetJob(connection, job_id, /*include_spec=*/true).spec();
  }
  ProgressDisplay display(!events, RequestedGenerations(spec));
  v1::Job job = FollowJob(
      connection, job_id,
      [&](const v1::JobEvent& event) {
        if (events) {
          std::printf("%s\n", jobs::ToJson(event, false).c_str());
          std::fflush(stdout);
        } else {
          display.OnEvent(event);
        }
      },
      from_sequence);
  display.Finish();
  if (spec.has_optimisation()) *job.mutable_spec() = spec;
  if (events) return job.state() == v1::SUCCEEDED ? kExitOk : kExitJobNotSucceeded;
  return OutcomeExit(job, json);
}

int StatusCommand(const ConnectionOptions& options, const std::string& job_id, bool json) {
  Connection connection = Connection::Open(options);
  const v1::Job job = GetJob(connection, job_id);
  if (json) {
    std::printf("%s\n", OutcomeJson(job).c_str());
  } else if (job.state() == v1::RUNNING) {
    std::printf("RUNNING %.0f%% (eta %.1f s)\n", job.progress() * 100, job.eta_s());
  } else {
    std::printf("%s%s%s\n", v1::JobState_Name(job.state()).c_str(),
                job.message().empty() ? "" : ": ", job.message().c_str());
  }
  return kExitOk;
}

int CancelCommand(const ConnectionOptions& options, const std::string& job_id, bool json) {
  Connection connection = Connection::Open(options);
  const v1::Job job = CancelJob(connection, job_id);
  if (json) {
    std::printf("%s\n", OutcomeJson(job).c_str());
  } else {
    std::printf("%s\n", v1::IsTerminal(job.state()) ? v1::JobState_Name(job.state()).c_str()
                                                      : "cancelling");
  }
  return kExitOk;
}

int EmergencyStopCommand(const ConnectionOptions& options, const std::string& job_id,
                         const std::string& reason, bool json) {
  Connection connection = Connection::Open(options);
  v1::EmergencyStopRequest request;
  request.set_job_id(job_id);
  request.set_reason(reason);
  v1::Job job;
  auto context = connection.Context();
  Check(connection.stub().EmergencyStop(context.get(), request, &job));
  if (json) {
    std::printf("%s\n", OutcomeJson(job).c_str());
  } else {
    std::printf("%s\n", v1::IsTerminal(job.state()) ? v1::JobState_Name(job.state()).c_str()
                                                      : "emergency stop sent");
  }
  return kExitOk;
}

int ListCommand(const ConnectionOptions& options, const std::vector<std::string>& states,
                const std::vector<std::string>& kinds, bool json) {
  Connection connection = Connection::Open(options);
  v1::ListJobsRequest request;
  for (const std::string& state : states) request.add_states(ParseState(state));
  for (const std::string& kind : kinds) request.add_kinds(kind);
  request.set_page_size(500);
  v1::ListJobsResponse all;
  do {
    v1::ListJobsResponse page;
    auto context = connection.Context();
    Check(connection.stub().ListJobs(context.get(), request, &page));
    for (const v1::Job& job : page.jobs()) {
      if (json) {
        *all.add_jobs() = job;
      } else {
        std::printf("%s\n", JobLine(job).c_str());
      }
    }
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  if (json) std::printf("%s\n", jobs::ToJson(all, false).c_str());
  return kExitOk;
}

int FetchCommand(const ConnectionOptions& options, const std::string& job_id,
                 const std::filesystem::path& out, bool json) {
  Connection connection = Connection::Open(options);
  const std::vector<std::string> names = FetchResults(connection, job_id, out);
  if (json) {
    std::printf("%s\n", FetchJson(job_id, out, names).c_str());
    return kExitOk;
  }
  for (const std::string& name : names) {
    std::printf("%s\n", (out / name).string().c_str());
  }
  return kExitOk;
}

int ExportCommand(const ConnectionOptions& options, const std::string& job_id,
                  const std::string& as, const std::string& rig, const std::filesystem::path& out) {
  Connection connection = Connection::Open(options);
  const v1::Job job = GetJob(connection, job_id, true);
  const std::string json = jobs::ToJson(jobs::ExportDesign(job, as, rig)) + "\n";
  if (out.empty()) {
    std::fputs(json.c_str(), stdout);
    return kExitOk;
  }
  std::ofstream file(out, std::ios::binary | std::ios::trunc);
  file << json;
  file.close();
  if (!file) throw std::runtime_error(fmt::format("cannot write {}", out.string()));
  std::printf("%s\n", out.string().c_str());
  return kExitOk;
}

int HealthCommand(const ConnectionOptions& options, double timeout_s, bool json) {
  std::string detail;
  const Health health = CheckHealth(
      MakeChannel(options), std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)),
      &detail);
  if (json) {
    std::printf("%s\n", HealthJson(options.server, health, detail).c_str());
    return health == Health::kServing      ? kExitOk
           : health == Health::kNotServing ? kExitJobNotSucceeded
                                           : kExitError;
  }
  switch (health) {
    case Health::kServing:
      std::printf("SERVING\n");
      return kExitOk;
    case Health::kNotServing:
      std::printf("NOT_SERVING\n");
      return kExitJobNotSucceeded;
    case Health::kUnreachable:
      std::fprintf(stderr, "railstab: %s unreachable: %s\n", options.server.c_str(),
                   detail.c_str());
      return kExitError;
  }
  return kExitError;
}

int ReportError(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const RpcError& e) {
    const bool rejected = e.code == grpc::StatusCode::INVALID_ARGUMENT ||
                          e.code == grpc::StatusCode::RESOURCE_EXHAUSTED ||
                          e.code == grpc::StatusCode::FAILED_PRECONDITION;
    static const char* const kNames[] = {
        "OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED", "NOT_FOUND",
        "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION",
        "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED", "INTERNAL", "UNAVAILABLE", "DATA_LOSS",
        "UNAUTHENTICATED"};
    const int code = static_cast<int>(e.code);
    std::fprintf(stderr, "railstab: %s (%s): %s\n", rejected ? "rejected" : "error",
                 code >= 0 && code <= 16 ? kNames[code] : "?", e.what());
    return rejected ? kExitRejected : kExitError;
  } catch (const InvalidArgument& e) {
    std::fprintf(stderr, "railstab: rejected (INVALID_ARGUMENT): %s\n", e.what());
    return kExitRejected;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "railstab: error: %s\n", e.what());
    return kExitError;
  }
}

}  // namespace railstab::client
