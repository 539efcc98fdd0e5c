// railstab: the command-line client (api.md "CLI"); exit codes in commands.h.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "commands.h"
#include "latency_check.h"
#include "service_commands.h"

namespace {

void AddConnection(CLI::App* command, railstab::client::ConnectionOptions& options,
                   bool required) {
  command->add_option("--server", options.server,
                      std::string("server address host:port (default: ") +
                          (required ? "127.0.0.1:50051)" : "an embedded server)"));
  command->add_option("--token-file", options.token_file, "file with the bearer token");
  command->add_option("--ca-cert", options.ca_cert, "PEM root certificates: connect with TLS");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace railstab::client;
  // Logs of an embedded server go to stderr, so stdout stays the result.
  spdlog::set_default_logger(spdlog::stderr_color_mt("railstab"));
  spdlog::set_level(spdlog::level::warn);

  CLI::App app{"railstab: railway bogie hunting-stability jobs"};
  app.require_subcommand(1);
  ConnectionOptions connection;
  std::string log_level = "warn";
  app.add_option("--log-level", log_level, "log level of an embedded server")
      ->capture_default_str();
  bool json = false;
  std::string job_id;
  int code = kExitOk;

  RunOptions run;
  auto* run_cmd = app.add_subcommand("run", "run a job and wait for it (embedded server without --server)");
  run_cmd->add_option("spec", run.spec, "job spec (JSON)")->required()->check(CLI::ExistingFile);
  AddConnection(run_cmd, connection, false);
  run_cmd->add_option("--out", run.out, "folder for the result files (default railstab-results/ID)");
  run_cmd->add_option("--data", run.data_dir, "data folder of the embedded server");
  run_cmd->add_option("--workers", run.workers, "workers of the embedded server");
  run_cmd->add_flag("--json", run.json, "print one JSON object on stdout");
  run_cmd->add_option("--hil-rigs", run.hil_rigs, "rig profiles of the embedded server (JSON, docs/hil.md)")
      ->check(CLI::ExistingFile);

  std::filesystem::path spec;
  auto* submit_cmd = app.add_subcommand("submit", "submit a job, print its id");
  submit_cmd->add_option("spec", spec, "job spec (JSON)")->required()->check(CLI::ExistingFile);
  AddConnection(submit_cmd, connection, true);
  submit_cmd->add_flag("--json", json, "print one JSON object on stdout");

  std::uint64_t from_sequence = 1;
  bool events = false;
  auto* watch_cmd = app.add_subcommand("watch", "follow a job's events to its end");
  watch_cmd->add_option("id", job_id, "job id")->required();
  AddConnection(watch_cmd, connection, true);
  watch_cmd->add_option("--from", from_sequence, "first event sequence number")->capture_default_str();
  watch_cmd->add_flag("--json", json, "print the outcome as one JSON object");
  watch_cmd->add_flag("--events", events, "print every event as a JSON line on stdout");

  auto* status_cmd = app.add_subcommand("status", "print a job's state");
  status_cmd->add_option("id", job_id, "job id")->required();
  AddConnection(status_cmd, connection, true);
  status_cmd->add_flag("--json", json, "print one JSON object on stdout");

  auto* cancel_cmd = app.add_subcommand("cancel", "cancel a queued or running job");
  cancel_cmd->add_option("id", job_id, "job id")->required();
  AddConnection(cancel_cmd, connection, true);
  cancel_cmd->add_flag("--json", json, "print one JSON object on stdout");

  std::vector<std::string> states, kinds;
  auto* list_cmd = app.add_subcommand("list", "list jobs, oldest first");
  AddConnection(list_cmd, connection, true);
  list_cmd->add_option("--state", states, "only jobs in these states");
  list_cmd->add_option("--kind", kinds, "only jobs of these kinds");
  list_cmd->add_flag("--json", json, "print one JSON object on stdout");

  std::filesystem::path out;
  auto* fetch_cmd = app.add_subcommand("fetch", "download a finished job's result files");
  fetch_cmd->add_option("id", job_id, "job id")->required();
  fetch_cmd->add_option("--out", out, "folder for the files")->required();
  fetch_cmd->add_flag("--json", json, "print one JSON object on stdout");
  AddConnection(fetch_cmd, connection, true);

  std::string reason;
  auto* estop_cmd = app.add_subcommand("estop", "emergency stop: a HIL session goes to its safe state at once");
  estop_cmd->add_option("id", job_id, "job id")->required();
  estop_cmd->add_option("--reason", reason, "recorded with the stop");
  AddConnection(estop_cmd, connection, true);
  estop_cmd->add_flag("--json", json, "print one JSON object on stdout");

  std::string export_as;
  std::filesystem::path export_out;
  auto* export_cmd = app.add_subcommand(
      "export", "a finished optimisation's selected design as a ready spec (--as vehicle_simulation, or hil_session --rig ID)");
  export_cmd->add_option("id", job_id, "optimisation job id")->required();
  export_cmd->add_option("--as", export_as, "kind of the spec: vehicle_simulation or hil_session")->required();
  std::string export_rig;
  export_cmd->add_option("--rig", export_rig, "hil_session: the rig (an id of the server's --hil-rigs)");
  export_cmd->add_option("--out", export_out, "write the spec here (default: stdout)");
  AddConnection(export_cmd, connection, true);

  LatencyCheckOptions latency;
  auto* hil_cmd = app.add_subcommand("hil", "hardware-in-the-loop tools");
  hil_cmd->require_subcommand(1);
  auto* latency_cmd = hil_cmd->add_subcommand(
      "latency-check", "the real-time loop with no plant: its lateness histogram on this machine");
  latency_cmd->add_option("--duration", latency.duration, "seconds")->capture_default_str();
  latency_cmd->add_option("--period", latency.period, "seconds per cycle")->capture_default_str();
  latency_cmd->add_option("--cpu", latency.cpu, "core of the loop (-1: the last)")->capture_default_str();
  latency_cmd->add_option("--fifo", latency.fifo, "try SCHED_FIFO (true/false)")->capture_default_str();
  latency_cmd->add_option("--priority", latency.priority, "SCHED_FIFO priority")->capture_default_str()
      ->check(CLI::Range(1, 99));
  latency_cmd->add_option("--spin-us", latency.spin_us, "busy-wait before each target, us")->capture_default_str()
      ->check(CLI::Range(0, 1000));
  latency_cmd->add_flag("--json", latency.json, "print one JSON object on stdout");

  double timeout_s = 3;
  auto* health_cmd = app.add_subcommand("health", "check the server's gRPC health (exit 0: SERVING)");
  AddConnection(health_cmd, connection, true);
  health_cmd->add_option("--timeout", timeout_s, "seconds")->capture_default_str();
  health_cmd->add_flag("--json", json, "print one JSON object on stdout");
  // delete, plot (service_commands.h)
  const auto service_commands = AddServiceCommands(app, connection, AddConnection);

  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));

  if (!*run_cmd && connection.server.empty()) connection.server = "127.0.0.1:50051";
  if (*latency_cmd) return LatencyCheckCommand(latency);
  try {
    if (*run_cmd) code = Run(connection, run);
    if (*submit_cmd) code = SubmitCommand(connection, spec, json);
    if (*watch_cmd) code = WatchCommand(connection, job_id, from_sequence, json, events);
    if (*status_cmd) code = StatusCommand(connection, job_id, json);
    if (*cancel_cmd) code = CancelCommand(connection, job_id, json);
    if (*list_cmd) code = ListCommand(connection, states, kinds, json);
    if (*fetch_cmd) code = FetchCommand(connection, job_id, out, json);
    if (*health_cmd) code = HealthCommand(connection, timeout_s, json);
    RunServiceCommands(*service_commands, connection, code);
    if (*estop_cmd) code = EmergencyStopCommand(connection, job_id, reason, json);
    if (*export_cmd) code = ExportCommand(connection, job_id, export_as, export_rig, export_out);
  } catch (...) {
    code = ReportError(std::current_exception());
  }
  return code;
}
