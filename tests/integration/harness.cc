#include "harness.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

namespace railstab::testing {

pid_t Spawn(const std::string& binary, const std::vector<std::string>& args,
            const std::filesystem::path& out, const std::filesystem::path& err) {
  std::vector<std::string> argv_storage{binary};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

namespace {

// Waits for the child; -1 on timeout.
int WaitExit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (std::chrono::steady_clock::now() > deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace

std::filesystem::path SourceDir() { return RAILSTAB_SOURCE_DIR; }

std::filesystem::path ExamplePath(const std::string& name) {
  return SourceDir() / "examples" / name;
}

std::filesystem::path MakeTempDir(const std::string& tag) {
  static std::mt19937_64 random{std::random_device{}()};
  auto dir = std::filesystem::temp_directory_path() /
             fmt::format("railstab-it-{}-{}-{:x}", tag, getpid(), random() & 0xffffff);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

ServerProcess::ServerProcess(std::filesystem::path data_dir, std::vector<std::string> args)
    : data_dir_(std::move(data_dir)) {
  std::filesystem::create_directories(data_dir_);
  const auto port_file = data_dir_ / "port";
  std::filesystem::remove(port_file);
  std::vector<std::string> all{"--listen", "127.0.0.1:0", "--data", data_dir_.string(),
                               "--port-file", port_file.string(), "--log-level", "warn"};
  all.insert(all.end(), args.begin(), args.end());
  pid_ = Spawn(RAILSTAB_SERVER_BIN, all, data_dir_ / "server.out", data_dir_ / "server.err");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!std::filesystem::exists(port_file)) {
    if (std::chrono::steady_clock::now() > deadline || !Running()) {
      throw std::runtime_error("server did not start: " + ReadText(data_dir_ / "server.err"));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::string port = ReadText(port_file);
  while (!port.empty() && (port.back() == '\n')) port.pop_back();
  address_ = "127.0.0.1:" + port;
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) Kill();
}

client::Connection ServerProcess::Connect(const std::string& token) const {
  client::ConnectionOptions options;
  options.server = address_;
  return client::Connection(client::MakeChannel(options), token);
}

bool ServerProcess::Running() {
  if (pid_ <= 0) return false;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

void ServerProcess::Kill() {
  if (pid_ <= 0) return;
  kill(pid_, SIGKILL);
  WaitExit(pid_, std::chrono::seconds(10));
  pid_ = -1;
}

int ServerProcess::Terminate(std::chrono::seconds timeout) {
  if (pid_ <= 0) return -1;
  kill(pid_, SIGTERM);
  const int code = WaitExit(pid_, timeout);
  if (code >= 0) pid_ = -1;
  return code;
}

CliResult RunCli(const std::vector<std::string>& args, std::chrono::seconds timeout) {
  const auto dir = MakeTempDir("cli");
  const pid_t pid = Spawn(RAILSTAB_CLI_BIN, args, dir / "out", dir / "err");
  CliResult result;
  result.exit_code = WaitExit(pid, timeout);
  if (result.exit_code < 0) {
    kill(pid, SIGKILL);
    WaitExit(pid, std::chrono::seconds(5));
  }
  result.out = ReadText(dir / "out");
  result.err = ReadText(dir / "err");
  std::filesystem::remove_all(dir);
  return result;
}

std::string SimulationSpec(double duration, const std::string& extra) {
  return fmt::format(R"({{"name": "it", "linear_simulation": {{"duration": {}{}{}}}}})", duration,
                     extra.empty() ? "" : ", ", extra);
}

}  // namespace railstab::testing
