// The real railstab-actuator-emulator on a loopback port, under --lockstep,
// driven by a small master written here on the codec alone: the handshake
// to RUNNING, CMD/MEAS cycles with the delays in whole cycles, STOP, STATS,
// BYE; and --not-ready refusing START. Every wait is for a datagram or a
// state; the timeouts are failure guards only.
#include <signal.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "hil/actuator_link.h"
#include "hil/codec.h"
#include "hil/sdk/udp.h"

extern char** environ;

namespace railstab::hil {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& tag) {
  std::random_device rd;
  const fs::path dir =
      fs::temp_directory_path() / ("railstab-hil-" + tag + "-" + std::to_string(rd()));
  fs::create_directories(dir);
  return dir;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The emulator as a child process, its log in `dir`.
class EmulatorProcess {
 public:
  EmulatorProcess(const fs::path& dir, std::vector<std::string> extra) : dir_(dir) {
    const fs::path port_file = dir / "port";
    std::vector<std::string> args = {RAILSTAB_EMULATOR_BIN, "--listen", "127.0.0.1:0",
                                     "--port-file", port_file.string(), "--log-level", "debug"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string log = (dir / "emulator.log").string();
    posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    EXPECT_EQ(posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    // Ready when it has written its port (a guard of 20 s against a hang).
    for (int i = 0; i < 2000 && port_ == 0; ++i) {
      std::ifstream in(port_file);
      int port = 0;
      if (in >> port) port_ = port;
      else std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~EmulatorProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_);  // kept for a failed test
  }
  int Terminate() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // Waits for the process to end by itself; the signal that ended it, or 0.
  int WaitSignal() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }
  int port() const { return port_; }
  std::string Log() const { return ReadFile(dir_ / "emulator.log"); }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
  int port_ = 0;
};

// A minimal simulator side on the codec and a socket.
class TestMaster {
 public:
  explicit TestMaster(int port) {
    std::string error;
    EXPECT_TRUE(socket_.Open("127.0.0.1:0", &error)) << error;
    EXPECT_TRUE(ParseEndpoint("127.0.0.1:" + std::to_string(port), &emulator_, &error)) << error;
  }
  std::uint32_t Send(const Body& body, std::uint8_t expected = kAnyState, std::uint64_t cycle = 0) {
    Header h;
    h.seq = seq_++;
    h.session_id = session_;
    h.cycle = cycle;
    h.t_send_ns = MonotonicNs();
    h.expected_state = expected;
    h.flags = IsControl(TypeOf(body)) ? kFlagAckReq : 0;
    Buffer b{};
    const std::size_t n = Encode(h, body, b);
    EXPECT_GT(n, 0u);
    EXPECT_TRUE(socket_.SendTo(std::span<const std::uint8_t>(b.data(), n), emulator_));
    return h.seq;
  }
  // Receives until `want` accepts a datagram; a 10 s guard against a hang.
  bool WaitFor(const std::function<bool(const Datagram&)>& want) {
    const auto guard = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < guard) {
      if (!socket_.Wait(100)) continue;
      Buffer b;
      sockaddr_in from{};
      const ssize_t n = socket_.Receive(b, &from);
      if (n <= 0) continue;
      Datagram d;
      if (Decode(std::span<const std::uint8_t>(b.data(), static_cast<std::size_t>(n)),
                 Role::kSimulator, &d) != Drop::kNone)
        continue;
      EXPECT_EQ(d.header.session_id, session_);
      seen_.push_back(d);
      if (want(d)) return true;
    }
    return false;
  }
  bool WaitAck(std::uint32_t seq) {
    return WaitFor([&](const Datagram& d) {
      const auto* a = std::get_if<Ack>(&d.body);
      return a && a->acked_seq == seq;
    });
  }
  const std::vector<Datagram>& seen() const { return seen_; }

 private:
  UdpSocket socket_;
  sockaddr_in emulator_{};
  std::uint64_t session_ = 0x5EED0001;
  std::uint32_t seq_ = 1;
  std::vector<Datagram> seen_;
};

Config OneChannel() {
  Config c;
  c.period_us = 1000;
  c.adapter_watchdog_cycles = 20;
  c.n_ch = 1;
  c.ramp_out_s = 0;
  c.channels[0].adapter_channel = 0;
  c.channels[0].inner_loop = InnerLoopCode::kRigDefault;
  c.channels[0].force_limit_N = 3000;
  c.channels[0].rate_limit_N_s = 0;
  c.channels[0].stroke_trip_m = 0.025;
  c.channels[0].gain = std::nan("");
  return c;
}

bool IsStatus(const Datagram& d, State s) {
  const auto* st = std::get_if<Status>(&d.body);
  return st && st->state == s;
}

TEST(HilEmulator, LockstepHandshakeCyclesAndStop) {
  const fs::path dir = TempDir("lockstep");
  // 1 ms period: 3 + 2 cycles of delay, no noise, an ideal actuator.
  EmulatorProcess emulator(dir, {"--lockstep", "--actuator", "ideal", "--channels", "1",
                                 "--delay-cmd", "0.003", "--delay-meas", "0.002",
                                 "--noise-N", "0", "--jitter", "0"});
  ASSERT_GT(emulator.port(), 0) << emulator.Log();
  TestMaster m(emulator.port());

  Hello hello;
  hello.expected_rig_id = MakeRigId("emulator");
  m.Send(hello);
  ASSERT_TRUE(m.WaitFor([](const Datagram& d) {
    const auto* a = std::get_if<HelloAck>(&d.body);
    return a && RigIdText(a->rig_id) == "emulator" && a->n_ch == 1 && (a->caps & kCapEmulator);
  })) << emulator.Log();

  ASSERT_TRUE(m.WaitAck(m.Send(OneChannel(), static_cast<std::uint8_t>(State::kConfiguration))))
      << emulator.Log();
  // Heartbeats until STATUS shows READY with the amplifier on and tared.
  m.Send(Heartbeat{});
  ASSERT_TRUE(m.WaitFor([&](const Datagram& d) {
    const auto* st = std::get_if<Status>(&d.body);
    if (st && st->state == State::kReady &&
        (st->adapter_flags & (kAdapterAmpEnabled | kAdapterTared)) ==
            (kAdapterAmpEnabled | kAdapterTared))
      return true;
    if (st) m.Send(Heartbeat{});
    return false;
  })) << emulator.Log();

  ASSERT_TRUE(m.WaitAck(m.Send(Start{0}, static_cast<std::uint8_t>(State::kReady))));
  const int cycles = 12;
  for (int k = 0; k < cycles; ++k) {
    Cmd cmd;
    cmd.n_ch = 1;
    cmd.flags = kCmdForcesEnabled;
    cmd.demand[0] = 100.0 * (k + 1);
    m.Send(cmd, kAnyState, static_cast<std::uint64_t>(k));
    Meas meas;
    std::uint64_t cycle = 0;
    ASSERT_TRUE(m.WaitFor([&](const Datagram& d) {
      const auto* p = std::get_if<Meas>(&d.body);
      if (!p) return false;
      meas = *p;
      cycle = d.header.cycle;
      return true;
    })) << "no MEAS for CMD " << k << "\n" << emulator.Log();
    // Delays in whole cycles: the MEAS of CMD k shows CMD k - 5.
    EXPECT_EQ(cycle, static_cast<std::uint64_t>(k) - 5) << k;
    const double expected = k >= 5 ? 100.0 * (k - 4) : 0.0;
    EXPECT_EQ(meas.channels[0].f_t, expected) << k;
    EXPECT_TRUE(meas.adapter_flags & kAdapterEmulated);
    if (k >= 5) {
      EXPECT_TRUE(meas.channels[0].status & kChActive);
    }
  }

  m.Send(Stop{StopMode::kImmediate, StopReason::kEnd});
  ASSERT_TRUE(m.WaitFor([](const Datagram& d) { return IsStatus(d, State::kStopped); }));
  Stats stats;
  ASSERT_TRUE(m.WaitFor([&](const Datagram& d) {
    const auto* s = std::get_if<Stats>(&d.body);
    if (s) stats = *s;
    return s != nullptr;
  }));
  EXPECT_EQ(stats.cmd_rx, static_cast<std::uint64_t>(cycles));
  EXPECT_EQ(stats.cmd_lost, 0u);
  EXPECT_EQ(stats.meas_tx, static_cast<std::uint64_t>(cycles));
  EXPECT_EQ(stats.injected_drops + stats.injected_dups + stats.injected_reorders, 0u);

  ASSERT_TRUE(m.WaitAck(m.Send(Bye{})));
  EXPECT_EQ(emulator.Terminate(), 0);
  EXPECT_NE(emulator.Log().find("START accepted"), std::string::npos);
}

TEST(HilEmulator, NotReadyRefusesStart) {
  const fs::path dir = TempDir("not-ready");
  EmulatorProcess emulator(dir, {"--lockstep", "--not-ready", "--channels", "1"});
  ASSERT_GT(emulator.port(), 0) << emulator.Log();
  TestMaster m(emulator.port());
  m.Send(Hello{});
  ASSERT_TRUE(m.WaitFor([](const Datagram& d) { return std::holds_alternative<HelloAck>(d.body); }));
  ASSERT_TRUE(m.WaitAck(m.Send(OneChannel(), static_cast<std::uint8_t>(State::kConfiguration))));
  m.Send(Heartbeat{});
  ASSERT_TRUE(m.WaitFor([](const Datagram& d) {
    const auto* st = std::get_if<Status>(&d.body);
    return st && st->fault_code == static_cast<std::uint32_t>(ErrorCode::kNotReady);
  })) << emulator.Log();
  const std::uint32_t start = m.Send(Start{0}, static_cast<std::uint8_t>(State::kReady));
  ASSERT_TRUE(m.WaitFor([&](const Datagram& d) {
    const auto* n = std::get_if<Nack>(&d.body);
    return n && n->nacked_seq == start && n->code == ErrorCode::kPduNotAllowedInThisState;
  }));
  EXPECT_EQ(emulator.Terminate(), 0);
  EXPECT_EQ(emulator.Log().find("START accepted"), std::string::npos);
}

// HELLO, CONFIG, heartbeats until READY, START: the handshake of the test
// above, for the fault tests.
void ToRunning(TestMaster& m, const Config& config = OneChannel()) {
  m.Send(Hello{});
  ASSERT_TRUE(m.WaitFor([](const Datagram& d) { return std::holds_alternative<HelloAck>(d.body); }));
  ASSERT_TRUE(m.WaitAck(m.Send(config, static_cast<std::uint8_t>(State::kConfiguration))));
  m.Send(Heartbeat{});
  ASSERT_TRUE(m.WaitFor([&](const Datagram& d) {
    if (IsStatus(d, State::kReady)) return true;
    if (std::holds_alternative<Status>(d.body)) m.Send(Heartbeat{});
    return false;
  }));
  ASSERT_TRUE(m.WaitAck(m.Send(Start{0}, static_cast<std::uint8_t>(State::kReady))));
}

Cmd Demand(double f) {
  Cmd cmd;
  cmd.n_ch = 1;
  cmd.flags = kCmdForcesEnabled;
  cmd.demand[0] = f;
  return cmd;
}

// One CMD per cycle until `answer` accepts what comes back (MEAS or not).
bool CycleUntil(TestMaster& m, int max_cycles, const std::function<bool(const Datagram&)>& answer) {
  for (int k = 0; k < max_cycles; ++k) {
    m.Send(Demand(10), kAnyState, static_cast<std::uint64_t>(k));
    bool done = false;
    if (!m.WaitFor([&](const Datagram& d) {
          done = answer(d);
          return done || std::holds_alternative<Meas>(d.body);
        }))
      return false;
    if (done) return true;
  }
  return false;
}

TEST(HilEmulator, FaultStrokeTripGoesSafeWithLimitTrip) {
  const fs::path dir = TempDir("stroke-trip");
  EmulatorProcess emulator(dir, {"--lockstep", "--channels", "1", "--delay-cmd", "0",
                                 "--delay-meas", "0", "--fault-at", "5ms:stroke-trip"});
  ASSERT_GT(emulator.port(), 0) << emulator.Log();
  TestMaster m(emulator.port());
  ToRunning(m);
  ASSERT_TRUE(CycleUntil(m, 50, [](const Datagram& d) {
    const auto* e = std::get_if<Error>(&d.body);
    return e && e->code == ErrorCode::kLimitTrip;
  })) << emulator.Log();
  ASSERT_TRUE(m.WaitFor([](const Datagram& d) {
    const auto* st = std::get_if<Status>(&d.body);
    return st && st->state == State::kSafe && (st->adapter_flags & kAdapterLimitTrip) &&
           st->fault_code == 0x5001;
  }));
  EXPECT_TRUE(m.WaitAck(m.Send(Bye{})));  // BYE leaves SAFE
  EXPECT_EQ(emulator.Terminate(), 0);
}

TEST(HilEmulator, FaultNackRefusesEveryCmd) {
  const fs::path dir = TempDir("nack");
  EmulatorProcess emulator(dir, {"--lockstep", "--channels", "1", "--fault-at", "3ms:nack"});
  ASSERT_GT(emulator.port(), 0) << emulator.Log();
  TestMaster m(emulator.port());
  ToRunning(m);
  ASSERT_TRUE(CycleUntil(m, 50, [](const Datagram& d) {
    const auto* n = std::get_if<Nack>(&d.body);
    return n && n->code == ErrorCode::kInvalidPayload;
  })) << emulator.Log();
  EXPECT_EQ(emulator.Terminate(), 0);
}

TEST(HilEmulator, FaultCrashKillsTheProcess) {
  const fs::path dir = TempDir("crash");
  EmulatorProcess emulator(dir, {"--lockstep", "--channels", "1", "--fault-at", "2ms:crash"});
  ASSERT_GT(emulator.port(), 0) << emulator.Log();
  TestMaster m(emulator.port());
  ToRunning(m);
  for (int k = 0; k < 3; ++k) {  // two MEAS, then the crash at the third CMD's check
    m.Send(Demand(1), kAnyState, static_cast<std::uint64_t>(k));
    if (k < 2) {
      ASSERT_TRUE(
          m.WaitFor([](const Datagram& d) { return std::holds_alternative<Meas>(d.body); }));
    }
  }
  EXPECT_EQ(emulator.WaitSignal(), SIGKILL);
  EXPECT_NE(emulator.Log().find("injecting fault 'crash'"), std::string::npos);
}

// Lockstep is deterministic: the same options and seed give the same MEAS
// values, noise and inertial dynamics included.
TEST(HilEmulator, LockstepRunsRepeatExactly) {
  std::vector<double> runs[2];
  for (auto& run : runs) {
    const fs::path dir = TempDir("repeat");
    EmulatorProcess emulator(dir, {"--lockstep", "--channels", "1", "--seed", "11",
                                   "--delay-cmd", "0.004", "--delay-meas", "0.003"});
    ASSERT_GT(emulator.port(), 0) << emulator.Log();
    TestMaster m(emulator.port());
    ToRunning(m);
    for (int k = 0; k < 40; ++k) {
      m.Send(Demand(500 * std::sin(0.3 * k)), kAnyState, static_cast<std::uint64_t>(k));
      ASSERT_TRUE(m.WaitFor([&](const Datagram& d) {
        const auto* p = std::get_if<Meas>(&d.body);
        if (p) {
          run.push_back(p->channels[0].f_t);
          run.push_back(p->channels[0].z);
        }
        return p != nullptr;
      }));
    }
    EXPECT_EQ(emulator.Terminate(), 0);
  }
  EXPECT_EQ(runs[0], runs[1]);
  EXPECT_NE(runs[0].back(), 0.0);
}

// The paper's topology: the PID and the allocation run in the adapter. CONFIG
// lists all four positions, two with hardware; MEAS returns F_c for all four.
TEST(HilEmulator, AdapterPidAllocatesToAllFourPositions) {
  const fs::path dir = TempDir("adapter-pid");
  EmulatorProcess emulator(dir, {"--lockstep", "--actuator", "ideal", "--channels", "2",
                                 "--delay-cmd", "0", "--delay-meas", "0", "--noise-N", "0"});
  ASSERT_GT(emulator.port(), 0) << emulator.Log();
  TestMaster m(emulator.port());
  Config c = OneChannel();
  c.controller_location = ControllerLocation::kAdapter;
  c.n_ch = 4;
  const Position order[4] = {Position::kB1Front, Position::kB2Front, Position::kB1Rear,
                             Position::kB2Rear};
  for (int i = 0; i < 4; ++i) {
    c.channels[i] = c.channels[0];
    c.channels[i].position = order[i];
    c.channels[i].adapter_channel = i < 2 ? static_cast<std::uint8_t>(i) : kNoAdapterChannel;
  }
  c.pid = {2e5, 0, 0, 1e5, 0, 0, 1.0};  // kp_y N/m, kp_psi N m/rad, lever arm 1 m
  ToRunning(m, c);
  Cmd cmd;
  cmd.n_ch = 4;
  cmd.flags = kCmdForcesEnabled;
  cmd.frame = {0.001, 0.002, -0.001, 0};  // y_b1, psi_b1, y_b2, psi_b2
  for (int i = 0; i < 4; ++i) cmd.demand[i] = std::nan("");
  m.Send(cmd, kAnyState, 0);
  Meas meas;
  ASSERT_TRUE(m.WaitFor([&](const Datagram& d) {
    const auto* p = std::get_if<Meas>(&d.body);
    if (p) meas = *p;
    return p != nullptr;
  })) << emulator.Log();
  ASSERT_EQ(meas.n_ch, 4);
  // e = -y: F_y1 = -200 N, M1 = -200 N m; F_y2 = +200 N, M2 = 0.
  // front = F_y/2 + M/(2 l), rear = F_y/2 - M/(2 l).
  EXPECT_DOUBLE_EQ(meas.channels[0].f_c, -200);  // B1_FRONT
  EXPECT_DOUBLE_EQ(meas.channels[1].f_c, 100);   // B2_FRONT
  EXPECT_DOUBLE_EQ(meas.channels[2].f_c, 0);     // B1_REAR
  EXPECT_DOUBLE_EQ(meas.channels[3].f_c, 100);   // B2_REAR
  EXPECT_DOUBLE_EQ(meas.channels[0].f_t, -200);  // ideal actuator with hardware
  EXPECT_TRUE(meas.channels[0].status & kChActive);
  EXPECT_TRUE(std::isnan(meas.channels[2].f_t));  // no hardware: NaN, not ACTIVE
  EXPECT_TRUE(std::isnan(meas.channels[3].z));
  EXPECT_FALSE(meas.channels[3].status & kChActive);
  EXPECT_EQ(emulator.Terminate(), 0);
}

// Real time at 1 kHz through UdpActuatorLink, with every MEAS-path
// impairment on: what the link counts must be what the emulator injected.
TEST(HilEmulator, RealTimeImpairmentsMatchStats) {
  const fs::path dir = TempDir("impaired");
  EmulatorProcess emulator(dir, {"--actuator", "ideal", "--channels", "1", "--noise-N", "0",
                                 "--delay-cmd", "0.002", "--delay-meas", "0.002",
                                 "--jitter", "0.002", "--loss", "0.02", "--dup", "0.01",
                                 "--reorder", "0.01", "--seed", "3"});
  ASSERT_GT(emulator.port(), 0) << emulator.Log();
  UdpActuatorLink link("127.0.0.1:" + std::to_string(emulator.port()));
  MasterSetup job;
  job.session_id = 0xC0FFEE;
  job.expected_rig_id = MakeRigId("emulator");
  job.config = OneChannel();
  // The test thread is not real-time: on a loaded machine it can sleep past
  // 20 cycles, and this test is about the counters, not the watchdog.
  job.config.adapter_watchdog_cycles = 500;
  job.max_meas_age = 1000;  // delayed MEAS are counted as received, not late
  std::string error;
  ASSERT_TRUE(link.Open(job, &error)) << error << emulator.Log();
  ASSERT_TRUE(link.Start(0, &error)) << error;

  const int cycles = 2000;
  std::vector<std::int64_t> rtt;
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (int k = 0; k < cycles; ++k) {
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    MeasFrame m;
    if (link.PollNewest(&m)) rtt.push_back(link.Counters().rtt_ns);
    Cmd cmd;
    cmd.n_ch = 1;
    cmd.flags = kCmdForcesEnabled;
    cmd.demand[0] = static_cast<double>(k);
    link.Send({static_cast<std::uint64_t>(k), cmd});
  }
  ASSERT_TRUE(link.Close(StopMode::kImmediate, StopReason::kEnd, &error)) << error;
  const Stats& s = link.master().stats();
  const LinkCounters c = link.Counters();
  EXPECT_GT(s.injected_drops + s.injected_dups + s.injected_reorders, 0u);
  EXPECT_EQ(c.rx_duplicate, s.injected_dups);
  EXPECT_EQ(c.rx_reordered, s.injected_reorders);
  // Loss counts gaps up to the newest MEAS received: a drop after it (the
  // run's last cycles) is the only difference allowed.
  const std::uint64_t tail = cycles - 1 - link.master().meas_newest_cycle();
  EXPECT_LE(c.meas_lost, s.injected_drops);
  EXPECT_LE(s.injected_drops - c.meas_lost, tail);
  EXPECT_EQ(c.meas_rx + c.rx_reordered + c.meas_lost + (s.injected_drops - c.meas_lost),
            s.meas_tx);
  std::sort(rtt.begin(), rtt.end());
  ASSERT_FALSE(rtt.empty());
  const auto pct = [&](double p) { return rtt[static_cast<std::size_t>(p * (rtt.size() - 1))] / 1e3; };
  std::printf("RSHL loopback, 1 kHz, 2+2 ms delay, 2 ms jitter: RTT p50 %.0f us, p99 %.0f us, "
              "max %.0f us; injected drops %llu dups %llu reorders %llu; cmd_rx %llu of %d\n",
              pct(0.5), pct(0.99), pct(1.0), static_cast<unsigned long long>(s.injected_drops),
              static_cast<unsigned long long>(s.injected_dups),
              static_cast<unsigned long long>(s.injected_reorders),
              static_cast<unsigned long long>(s.cmd_rx), cycles);
  EXPECT_EQ(emulator.Terminate(), 0);
}

}  // namespace
}  // namespace railstab::hil
