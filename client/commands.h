// The `railstab` subcommands (api.md "CLI"). Each returns the process exit
// status:
//   0  the command did what was asked; for run/watch: the job SUCCEEDED
//   1  the job ended FAILED, CANCELLED or INTERRUPTED (message on stderr)
//   2  the spec was rejected (INVALID_ARGUMENT, RESOURCE_EXHAUSTED,
//      FAILED_PRECONDITION), with the server's message on stderr
//   3  any other error: server unreachable, UNAUTHENTICATED, NOT_FOUND, ...
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "connection.h"

namespace railstab::client {

enum ExitCode { kExitOk = 0, kExitJobNotSucceeded = 1, kExitRejected = 2, kExitError = 3 };

struct RunOptions {
  std::filesystem::path spec;
  std::filesystem::path out;       // empty: railstab-results/<id>
  std::filesystem::path data_dir;  // embedded server; empty: the default folder
  int workers = 0;
  bool json = false;
  std::filesystem::path hil_rigs;  // embedded server: rig profiles for hil_session jobs
};

// Where an embedded server keeps its data unless --data says otherwise:
// $RAILSTAB_DATA, else $XDG_DATA_HOME/railstab, else ~/.local/share/railstab,
// else ./railstab-data.
std::filesystem::path DefaultDataDir();

// `run`: through `connection` if the server is set, else an embedded server.
int Run(const ConnectionOptions& connection, const RunOptions& options);
int SubmitCommand(const ConnectionOptions& connection, const std::filesystem::path& spec,
                  bool json);
int WatchCommand(const ConnectionOptions& connection, const std::string& job_id,
                 std::uint64_t from_sequence, bool json, bool events);
int StatusCommand(const ConnectionOptions& connection, const std::string& job_id, bool json);
int CancelCommand(const ConnectionOptions& connection, const std::string& job_id, bool json);
int ListCommand(const ConnectionOptions& connection, const std::vector<std::string>& states,
                const std::vector<std::string>& kinds, bool json);
// json: {"job_id":..., "files":[paths]} / {"server":..., "status":"SERVING"|...}
int FetchCommand(const ConnectionOptions& connection, const std::string& job_id,
                 const std::filesystem::path& out, bool json = false);
int HealthCommand(const ConnectionOptions& connection, double timeout_s, bool json = false);
// EmergencyStop: a HIL session goes to its safe state at once.
int EmergencyStopCommand(const ConnectionOptions& connection, const std::string& job_id,
                         const std::string& reason, bool json);

// `export`: a succeeded optimisation's selected design as a ready spec of
// kind `as` (vehicle_simulation, or hil_session on `rig`), JSON on stdout or
// in `out`.
int ExportCommand(const ConnectionOptions& connection, const std::string& job_id,
                  const std::string& as, const std::string& rig, const std::filesystem::path& out);

// Maps an exception to a message on stderr and an exit code.
int ReportError(std::exception_ptr error);

}  // namespace railstab::client
