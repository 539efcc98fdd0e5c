// Test harness for the integration tests: the real railstab-server binary on
// a free loopback port (port 0, read back from --port-file), the real CLI as
// a child process, and a C++ client (client/connection.h) to drive both.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "connection.h"

namespace railstab::testing {

std::filesystem::path SourceDir();
std::filesystem::path ExamplePath(const std::string& name);
// A fresh empty folder under the system temp dir.
std::filesystem::path MakeTempDir(const std::string& tag);
void WriteText(const std::filesystem::path& path, const std::string& text);
std::string ReadText(const std::filesystem::path& path);
// fork + exec with stdout/stderr to files; returns the child's pid.
pid_t Spawn(const std::string& binary, const std::vector<std::string>& args, const std::filesystem::path& out,
            const std::filesystem::path& err);

class ServerProcess {
 public:
  // Starts railstab-server --listen 127.0.0.1:0 --data DATA ARGS... and waits
  // until it listens.
  ServerProcess(std::filesystem::path data_dir, std::vector<std::string> args = {});
  ~ServerProcess();  // SIGKILL if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& address() const { return address_; }
  const std::filesystem::path& data_dir() const { return data_dir_; }
  client::Connection Connect(const std::string& token = "") const;

  void Kill();  // kill -9, waits
  // SIGTERM; returns the exit status once it exits (-1 on timeout).
  int Terminate(std::chrono::seconds timeout = std::chrono::seconds(30));
  bool Running();

 private:
  std::filesystem::path data_dir_;
  std::string address_;
  pid_t pid_ = -1;
};

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
// Runs `railstab ARGS...`, waits (at most `timeout`).
CliResult RunCli(const std::vector<std::string>& args,
                 std::chrono::seconds timeout = std::chrono::seconds(60));

// A linear_simulation spec JSON with the given duration and extra fields.
std::string SimulationSpec(double duration, const std::string& extra = "");

}  // namespace railstab::testing
