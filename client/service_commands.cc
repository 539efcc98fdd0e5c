#include "service_commands.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <system_error>
#include <vector>

#include <google/protobuf/struct.pb.h>

#include "adapter/spec_json.h"
#include "commands.h"
#include "core/errors.h"
#include "job_client.h"
#include "output.h"

namespace railstab::client {

struct ServiceCommands {
  CLI::App* delete_cmd = nullptr;
  CLI::App* plot_cmd = nullptr;
  std::string job_id;
  bool json = false;
  std::filesystem::path out;
};

int DeleteCommand(const ConnectionOptions& options, const std::string& job_id, bool json) {
  Connection connection = Connection::Open(options);
  v1::DeleteJobRequest request;
  request.set_job_id(job_id);
  v1::Job job;
  auto context = connection.Context();
  Check(connection.stub().DeleteJob(context.get(), request, &job));
  if (json) {
    google::protobuf::Value id, state;
    id.set_string_value(job.id());
    state.set_string_value(v1::JobState_Name(job.state()));
    std::printf("{\"deleted\":%s,\"state\":%s}\n", jobs::ToJson(id, false).c_str(),
                jobs::ToJson(state, false).c_str());
  } else {
    std::printf("deleted %s (%s)\n", job.id().c_str(), v1::JobState_Name(job.state()).c_str());
  }
  return kExitOk;
}

std::filesystem::path PlotScript() {
  if (const char* env = std::getenv("RAILSTAB_PLOT_SCRIPT"); env && *env) return env;
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    for (const auto& candidate : {self.parent_path() / "plot_results.py",
                                  self.parent_path().parent_path() / "share" / "railstab" /
                                      "plot_results.py"}) {
      if (std::filesystem::is_regular_file(candidate, error)) return candidate;
    }
  }
  return "/usr/share/railstab/plot_results.py";
}

int PlotCommand(const ConnectionOptions& options, const std::string& job_id,
                const std::filesystem::path& out_arg) {
  const std::filesystem::path out = out_arg.empty() ? std::filesystem::path(job_id + ".png") : out_arg;
  const std::string extension = out.extension().string();
  if (extension != ".png" && extension != ".svg") {
    throw InvalidArgument("--out " + out.string() + ": must end in .png or .svg");
  }
  const std::filesystem::path script = PlotScript();
  if (!std::filesystem::is_regular_file(script)) {
    throw std::runtime_error("plot script not found: " + script.string() +
                             " (set RAILSTAB_PLOT_SCRIPT)");
  }
  Connection connection = Connection::Open(options);
  const v1::Job job = GetJob(connection, job_id);
  if (job.state() != v1::SUCCEEDED) {
    std::fprintf(stderr, "railstab: job %s is %s: only a SUCCEEDED job has results to plot\n",
                 job_id.c_str(), v1::JobState_Name(job.state()).c_str());
    return kExitJobNotSucceeded;
  }
  std::string pattern = (std::filesystem::temp_directory_path() / "railstab-plot-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot create a temporary folder");
  const std::filesystem::path folder = pattern;
  struct Cleanup {
    std::filesystem::path folder;
    ~Cleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(folder, ignored);
    }
  } cleanup{folder};
  FetchResults(connection, job_id, folder);

  const char* python_env = std::getenv("RAILSTAB_PYTHON");
  const std::string python = python_env && *python_env ? python_env : "/usr/bin/python3";
  const std::string title = job.name().empty() ? job.id() : job.id() + " " + job.name();
  std::vector<std::string> args = {python, script.string(), folder.string(), out.string(), title};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start " + python);
  if (pid == 0) {
    execv(python.c_str(), argv.data());
    std::fprintf(stderr, "railstab: cannot run %s (python3-matplotlib is needed for plot)\n",
                 python.c_str());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "railstab: the plot script failed (%s %s)\n", python.c_str(),
                 script.string().c_str());
    return kExitError;
  }
  return kExitOk;
}

std::shared_ptr<ServiceCommands> AddServiceCommands(CLI::App& app, ConnectionOptions& connection,
                                                    AddConnectionFn add_connection) {
  auto commands = std::make_shared<ServiceCommands>();
  commands->delete_cmd = app.add_subcommand(
      "delete", "delete a finished job with its result files (not a queued or running one)");
  commands->delete_cmd->add_option("id", commands->job_id, "job id")->required();
  add_connection(commands->delete_cmd, connection, true);
  commands->delete_cmd->add_flag("--json", commands->json, "print one JSON object on stdout");

  commands->plot_cmd = app.add_subcommand(
      "plot", "plot a finished job's main results (matplotlib) to a PNG or SVG file");
  commands->plot_cmd->add_option("id", commands->job_id, "job id")->required();
  commands->plot_cmd->add_option("--out", commands->out, "FILE.png or FILE.svg (default ID.png)");
  add_connection(commands->plot_cmd, connection, true);
  return commands;
}

bool RunServiceCommands(const ServiceCommands& commands, const ConnectionOptions& connection,
                        int& code) {
  if (*commands.delete_cmd) {
    code = DeleteCommand(connection, commands.job_id, commands.json);
    return true;
  }
  if (*commands.plot_cmd) {
    code = PlotCommand(connection, commands.job_id, commands.out);
    return true;
  }
  return false;
}

}  // namespace railstab::client
