// hil_session against railstab-actuator-emulator on loopback, through the
// real server (docs/hil.md, "Tests"): the test plan's T3 and T5-T13 except
// T4 (a benchmark, bench/hil_latency.sh) and T11 (the delay identification
// tests). Rigs come from a --hil-rigs file written here: EMULATOR rigs the
// server spawns, and UDP rigs pointing at an emulator this test starts (so
// that it can kill, stop or read it). Every wait is on a job event or state;
// the timeouts are failure guards. Time bounds are checked on the session's
// own cycle records (CLOCK_MONOTONIC), with the slack stated at each check.
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include "harness.h"
#include "hil/session/cycle_record.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// An emulator this test owns, for UDP rigs.
class Emulator {
 public:
  Emulator(const fs::path& dir, std::vector<std::string> args, const std::string& rig_id = "bogie-rig-1")
      : dir_(dir) {
    fs::create_directories(dir);
    const fs::path port_file = dir / "port";
    // Ideal actuators: the link and the safety logic are under test here.
    std::vector<std::string> all = {"--listen", "127.0.0.1:0", "--port-file", port_file.string(), "--rig-id",
                                    rig_id, "--log-level", "debug", "--actuator", "ideal"};
    all.insert(all.end(), args.begin(), args.end());
    pid_ = Spawn(RAILSTAB_EMULATOR_BIN, all, dir / "emulator.out", dir / "emulator.log");
    EXPECT_TRUE(WaitUntil([&] {
      std::ifstream in(port_file);
      return static_cast<bool>(in >> port_) && port_ > 0;
    }, 20s)) << "the emulator did not start";
  }
  ~Emulator() { Kill(); }
  int port() const { return port_; }
  void Signal(int sig) { ::kill(pid_, sig); }
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  std::string Log() const { return ReadText(dir_ / "emulator.log"); }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
  int port_ = 0;
};

// "emu" and "bogie-rig-slack" have 50-cycle MEAS timeouts and 100 ms
// adapter watchdogs: neither the test's emulator nor the server is a
// real-time process on a shared machine, and a 20-cycle adapter watchdog
// (bogie-rig-1's) fires now and then under load. T5, T6 and T13 test the
// simulator's MEAS timeout and the emulator going SAFE, not how soon.
std::string RigsJson(int udp_port, const std::string& lockstep_extra = "") {
  return fmt::format(R"({{"rigs": [
    {{"id": "emu", "kind": "EMULATOR", "emulator_args": ["--channels", "2", "--actuator", "ideal", "--delay-cmd", "0.001",
      "--delay-meas", "0.001", "--jitter", "0"],
      "limits": {{"force_max": 3000, "rate_max": 2e5, "stroke_trip": 0.025}},
      "watchdog": {{"meas_timeout_cycles": 50, "adapter_watchdog_cycles": 100}}}},
    {{"id": "emu30", "kind": "EMULATOR", "emulator_args": ["--channels", "2", "--actuator", "ideal", "--noise-N", "0",
      "--delay-cmd", "0.015", "--delay-meas", "0.015", "--jitter", "0.001"],
      "limits": {{"force_max": 3000, "rate_max": 2e5, "stroke_trip": 0.025}},
      "watchdog": {{"meas_timeout_cycles": 80, "adapter_watchdog_cycles": 100}}}},
    {{"id": "lockstep", "kind": "EMULATOR", "emulator_args": ["--channels", "2", "--lockstep", "--actuator", "ideal",
      "--noise-N", "0", "--coil-limit", "1e6", "--delay-cmd", "0.015", "--delay-meas", "0.015"{}],
      "limits": {{"force_max": 1e6, "rate_max": 1e9}}}},
    {{"id": "bogie-rig-1", "kind": "UDP", "endpoint": "127.0.0.1:{}", "require_fifo": false,
      "limits": {{"force_max": 3000, "rate_max": 2e5, "stroke_trip": 0.025}},
      "watchdog": {{"meas_timeout_cycles": 50, "adapter_watchdog_cycles": 20}}}},
    {{"id": "bogie-rig-slack", "kind": "UDP", "endpoint": "127.0.0.1:{}", "require_fifo": false,
      "limits": {{"force_max": 3000, "rate_max": 2e5, "stroke_trip": 0.025}},
      "watchdog": {{"meas_timeout_cycles": 50, "adapter_watchdog_cycles": 200}}}}]}})",
                     lockstep_extra, udp_port, udp_port);
}

// The paper's Table 1 gains.
const char* kController = R"("controller": {"lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}})";

// Overrun rules for a shared 2-core machine, where a wake can be
// milliseconds late: generous, so that only the tests about them fault.
const char* kTolerantOverruns = R"("overruns": {"max_lag_periods": 200, "max_consecutive": 200, "max_ratio": 0.5})";

std::string Session(const std::string& rig, double duration, const std::string& extra,
                    const std::string& overruns = kTolerantOverruns) {
  return fmt::format(R"({{"name": "hil", "hil_session": {{"rig": "{}", "plant": "LINEAR_BOGIE",
      "bogie": {{"preset": "paper"}}, "speed": 100, "duration": {}, "ramp_in": 0.2, "ramp_out": 0.2,
      "dry_run": 0.2, "track": {{"seed": 1}}, {}, {},
      "channels": [{{"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0}},
                   {{"position": "B1_REAR", "mode": "HARDWARE", "adapter_channel": 1}}]{}}}}})",
                     rig, duration, kController, overruns, extra);
}

google::protobuf::Struct ReadJson(const fs::path& path) {
  google::protobuf::Struct s;
  const auto status = google::protobuf::util::JsonStringToMessage(ReadText(path), &s);
  EXPECT_TRUE(status.ok()) << path << ": " << status.message();
  return s;
}

double Number(const google::protobuf::Struct& s, const std::string& key) {
  auto it = s.fields().find(key);
  if (it == s.fields().end()) {
    ADD_FAILURE() << "no summary key " << key;
    return std::nan("");
  }
  return it->second.number_value();
}

std::string Text(const google::protobuf::Struct& s, const std::string& key) {
  auto it = s.fields().find(key);
  return it == s.fields().end() ? std::string() : it->second.string_value();
}

class HilSessionTest : public ::testing::Test {
 protected:
  void StartServer(int udp_port = 1, const std::string& lockstep_extra = "") {
    dir_ = MakeTempDir("hil-session");
    WriteText(dir_ / "rigs.json", RigsJson(udp_port, lockstep_extra));
    server_.emplace(dir_ / "data", std::vector<std::string>{"--hil-rigs", (dir_ / "rigs.json").string(),
                                                            "--emulator", RAILSTAB_EMULATOR_BIN});
  }
  fs::path JobDir(const std::string& id) const { return dir_ / "data" / "jobs" / id; }
  std::vector<hil::CycleRecord> Records(const std::string& id, std::size_t* partial = nullptr) const {
    return hil::ReadCycleRecords((JobDir(id) / "cycles.bin").string(), partial);
  }
  // The message of a spec the server refuses at submission with
  // INVALID_ARGUMENT (a failure if it is accepted).
  std::string Refused(const std::string& spec) {
    auto connection = server_->Connect();
    try {
      SubmitJson(connection, spec);
    } catch (const client::RpcError& e) {
      EXPECT_EQ(e.code, grpc::StatusCode::INVALID_ARGUMENT) << e.what();
      return std::string(e.what());
    }
    ADD_FAILURE() << "accepted: " << spec;
    return std::string();
  }
  // The summary of the offline linear_simulation the lockstep sessions
  // equal: the paper bogie at 100 m/s, track seed 3, 4 s, the Table 1
  // gains, a 30 ms loop delay.
  google::protobuf::Struct OfflineWith30ms() {
    const std::string offline = R"({"name": "offline, 30 ms", "linear_simulation": {"bogie": {"preset": "paper"},
        "speed": 100, "duration": 4, "sample_time": 0.001, "track": {"seed": 3},
        "controller": {"lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}, "delay": 0.03}}})";
    std::string id, message;
    EXPECT_EQ(Run(offline, &id, &message), v1::SUCCEEDED) << message;
    return ReadJson(JobDir(id) / "summary.json");
  }
  // Runs a spec to its end; the terminal state and message.
  v1::JobState Run(const std::string& spec, std::string* id, std::string* message = nullptr,
                   std::vector<v1::JobEvent>* events = nullptr) {
    auto connection = server_->Connect();
    *id = SubmitJson(connection, spec).id();
    std::vector<v1::JobEvent> seen;
    const v1::JobState state = WaitForTerminalState(connection, *id, 120s, &seen);
    if (message && !seen.empty()) *message = seen.back().state_change().message();
    if (events) *events = seen;
    return state;
  }

  fs::path dir_;
  std::optional<ServerProcess> server_;
};

// T3: LOCKSTEP, ideal emulated actuators, 15 + 15 cycles of link delay: the
// session is the offline linear_simulation with a 30 ms delay.
TEST_F(HilSessionTest, LockstepSessionEqualsTheOfflineRunWithTheSameDelay) {
  StartServer();
  const std::string session = R"({"name": "T3", "hil_session": {"rig": "lockstep", "plant": "LINEAR_BOGIE",
      "pace": "LOCKSTEP", "bogie": {"preset": "paper"}, "speed": 100, "duration": 4, "ramp_in": 0, "ramp_out": 0,
      "track": {"seed": 3},
      "controller": {"lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}},
      "channels": [{"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0},
                   {"position": "B1_REAR", "mode": "HARDWARE", "adapter_channel": 1}]}})";
  std::string hil_id, message;
  ASSERT_EQ(Run(session, &hil_id, &message), v1::SUCCEEDED) << message;
  const auto b = OfflineWith30ms();
  const auto a = ReadJson(JobDir(hil_id) / "summary.json");
  EXPECT_GT(Number(b, "y_s"), 1e-4);  // not a trivially quiet case
  EXPECT_NEAR(Number(a, "y_s"), Number(b, "y_s"), 1e-9 * Number(b, "y_s"));
  EXPECT_NEAR(Number(a, "phi_s"), Number(b, "phi_s"), 1e-9 * Number(b, "phi_s"));
  EXPECT_EQ(Number(a, "meas_age_cycles_max"), 30);
  // The record file: one 296-byte record per cycle, as its schema says.
  std::size_t partial = 1;
  const auto records = Records(hil_id, &partial);
  EXPECT_EQ(partial, 0u);
  EXPECT_EQ(records.size(), 4001u);
  EXPECT_EQ(records.back().k, 4000u);
  const auto schema = ReadJson(JobDir(hil_id) / "cycles.schema.json");
  EXPECT_EQ(Number(schema, "record_size"), sizeof(hil::CycleRecord));
  // The force on the model at cycle k is the demand of cycle k - 30.
  for (std::size_t k = 30; k < records.size(); k += 97) {
    EXPECT_DOUBLE_EQ(records[k].position[0].f_applied, records[k - 30].position[0].f_c) << k;
  }
}

// The PID in the adapter (controller.location ADAPTER, the paper's lower
// computer), LOCKSTEP: the emulator's PID runs on each CMD's frame with the
// gains in SI units, and the loop is again the offline run with the 30 ms
// delay. B1_FRONT goes through the emulator's ideal actuator; B1_REAR is
// IDEAL_DELAYED 0 s and applies the F_c that the MEAS brought, so its
// effective delay is the link's 30 cycles.
TEST_F(HilSessionTest, AdapterPidInLockstepEqualsTheOfflineRunWithTheSameDelay) {
  StartServer();
  const std::string session = R"({"name": "adapter PID", "hil_session": {"rig": "lockstep",
      "plant": "LINEAR_BOGIE", "pace": "LOCKSTEP", "bogie": {"preset": "paper"}, "speed": 100, "duration": 4,
      "ramp_in": 0, "ramp_out": 0, "track": {"seed": 3},
      "controller": {"location": "ADAPTER", "lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}},
      "channels": [{"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0},
                   {"position": "B1_REAR", "mode": "IDEAL_DELAYED", "delay": 0}]}})";
  std::string hil_id, message;
  ASSERT_EQ(Run(session, &hil_id, &message), v1::SUCCEEDED) << message;
  const auto b = OfflineWith30ms();
  const auto a = ReadJson(JobDir(hil_id) / "summary.json");
  EXPECT_GT(Number(b, "y_s"), 1e-4);
  EXPECT_NEAR(Number(a, "y_s"), Number(b, "y_s"), 1e-9 * Number(b, "y_s"));
  EXPECT_NEAR(Number(a, "phi_s"), Number(b, "phi_s"), 1e-9 * Number(b, "phi_s"));
  EXPECT_EQ(Text(a, "controller_location"), "ADAPTER");
  EXPECT_EQ(Number(a, "delay_B1_REAR_s"), 0);
  EXPECT_NEAR(Number(a, "delay_effective_B1_REAR_s"), 0.030, 1e-12);
  // Both positions carry the adapter's F_c; the hardware one measured F_t
  // equal to it (ideal actuator), the delayed one applies it at once.
  const auto records = Records(hil_id);
  ASSERT_EQ(records.size(), 4001u);
  double peak = 0;
  for (std::size_t k = 31; k < records.size(); ++k) {
    const auto& r = records[k];
    ASSERT_DOUBLE_EQ(r.position[1].f_applied, r.position[1].f_c) << k;
    ASSERT_NEAR(r.position[0].f_t, r.position[0].f_c, 1e-9 * (1 + std::abs(r.position[0].f_c))) << k;
    peak = std::max(peak, std::abs(r.position[1].f_c));
  }
  EXPECT_GT(peak, 10.0);  // the adapter's PID did act
}

// The paper's topology on the linear plant in real time: the PID in the
// adapter, one HARDWARE channel and one IDEAL_DELAYED at 30 ms. The
// session ends by STOP(RAMP): the adapter ramps its own outputs out while
// the CMDs go on, and the effective delay adds the link's age.
TEST_F(HilSessionTest, AdapterPidSessionRampsOutThroughTheAdapter) {
  StartServer();
  const std::string session = std::string(R"({"name": "adapter PID rt", "hil_session": {"rig": "emu",
      "plant": "LINEAR_BOGIE", "bogie": {"preset": "paper"}, "speed": 100, "duration": 2, "ramp_in": 0.2,
      "ramp_out": 0.3, "dry_run": 0.2, "track": {"seed": 1},
      "controller": {"location": "ADAPTER", "lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}}, )") +
                              kTolerantOverruns + R"(,
      "channels": [{"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0},
                   {"position": "B1_REAR", "mode": "IDEAL_DELAYED", "delay": 0.030}]}})";
  std::string id, message;
  ASSERT_EQ(Run(session, &id, &message), v1::SUCCEEDED) << message;
  const auto s = ReadJson(JobDir(id) / "summary.json");
  EXPECT_EQ(Text(s, "stop_kind"), "END");
  EXPECT_EQ(Text(s, "controller_location"), "ADAPTER");
  EXPECT_GT(Number(s, "actuator_force_rms"), 1.0);
  // 30 ms plus at least the one cycle a loopback MEAS with 1 ms delays
  // each way is old; under 20 cycles more on a loaded machine.
  EXPECT_GT(Number(s, "delay_effective_B1_REAR_s"), 0.031 - 1e-9);
  EXPECT_LT(Number(s, "delay_effective_B1_REAR_s"), 0.050);
  const auto records = Records(id);
  double peak = 0;
  std::size_t ramp = 0;
  for (const auto& r : records) {
    peak = std::max(peak, std::abs(r.position[0].f_c));
    if (r.state == static_cast<std::uint8_t>(hil::CycleState::kRampOut)) ++ramp;
  }
  ASSERT_GT(ramp, 0u);
  ASSERT_GT(peak, 10.0);
  // The adapter ramped its output to (nearly) zero before the loop ended:
  // the last F_c it reported is within 5 % of the peak.
  EXPECT_LT(std::abs(records.back().position[0].f_c), 0.05 * peak);
  EXPECT_LT(std::abs(records.back().position[1].f_c), 0.05 * peak);
  // The delayed position applies the adapter's F_c 30 cycles after it came.
  for (std::size_t k = 30; k < records.size(); k += 53)
    EXPECT_DOUBLE_EQ(records[k].position[1].f_applied, records[k - 30].position[1].f_c) << k;
}

// T11 on the emulator over UDP: the delay identification drives the rig's
// actuator with the test signal through the real-time loop, open loop, and
// identifies the delay from F_c as sent and F_t as it came back. LOCKSTEP
// with 15 + 15 cycles of link delay and an ideal actuator: every method
// finds 30 ms (within its interval and 0.3 ms); in real time with 15 + 15 ms
// and 1 ms of jitter, the loop's delay, which the protocol measures on its
// own as the mean MEAS age.
TEST_F(HilSessionTest, DelayIdentificationOnTheEmulatorFindsTheLinksDelay) {
  StartServer();
  const std::string signal = R"("frequencies_hz": [5, 10], "periods": 20, "amplitude": 500, "bootstrap_samples": 200)";
  {
    std::string id, message;
    ASSERT_EQ(Run(R"({"name": "delay lockstep", "hil_delay_identification": {"rig": "lockstep", )" + signal + "}}",
                  &id, &message),
              v1::SUCCEEDED)
        << message;
    const auto s = ReadJson(JobDir(id) / "summary.json");
    EXPECT_EQ(Text(s, "pace"), "LOCKSTEP");
    EXPECT_EQ(Text(s, "rig"), "lockstep");
    for (const char* m : {"peak", "xcorr", "frf"}) {
      const std::string key = std::string("delay_") + m + "_s";
      EXPECT_NEAR(Number(s, key), 0.030, 3e-4) << key;
      EXPECT_LE(Number(s, std::string("delay_") + m + "_ci_low_s"), Number(s, key) + 1e-12) << m;
      EXPECT_GE(Number(s, std::string("delay_") + m + "_ci_high_s"), Number(s, key) - 1e-12) << m;
    }
    EXPECT_TRUE(fs::exists(JobDir(id) / "delay_raw.csv"));
    EXPECT_TRUE(fs::exists(JobDir(id) / "cycles.bin"));
  }
  {
    std::string id, message;
    ASSERT_EQ(Run(R"({"name": "delay rt", "hil_delay_identification": {"rig": "emu30", )" + signal + ", " +
                      kTolerantOverruns + "}}",
                  &id, &message),
              v1::SUCCEEDED)
        << message;
    const auto s = ReadJson(JobDir(id) / "summary.json");
    EXPECT_EQ(Text(s, "pace"), "REAL_TIME");
    // The independent measure: the age of each MEAS in cycles, from the
    // protocol's cycle echo (the cycle of the CMD the emulator had applied
    // when it sampled F_t). Over the record its mean is the delay the
    // loop saw: 30 ms of transport, the jitter's mean on both paths, the
    // emulator's tick and the wait for the next cycle's top.
    double age = 0;
    std::size_t n = 0;
    for (const auto& r : Records(id)) {
      if (r.meas_age < 0 || r.state != static_cast<std::uint8_t>(hil::CycleState::kRunning)) continue;
      age += static_cast<double>(r.meas_age);
      ++n;
    }
    ASSERT_GT(n, 1000u);
    const double loop = age / static_cast<double>(n) * 0.001;
    EXPECT_GT(loop, 0.030);
    EXPECT_LT(loop, 0.036);
    // Every method between the transport delay and the transport plus both
    // paths' largest jitter and one and a half cycles of sampling; the
    // cross-correlation and the FRF within 1.5 ms of the mean MEAS age (the
    // spec's 1 ms plus half a cycle: the age is whole cycles, unweighted,
    // where the methods weight by the signal).
    // The peak interval reads the peak of a held (staircase) F_t, whose flat
    // top biases the parabola up to half a cycle late (docs/hil.md).
    for (const char* m : {"peak", "xcorr", "frf"}) {
      const std::string key = std::string("delay_") + m + "_s";
      EXPECT_GT(Number(s, key), 0.030) << key;
      EXPECT_LT(Number(s, key), 0.0335) << key;
    }
    for (const char* m : {"xcorr", "frf"}) {
      const std::string key = std::string("delay_") + m + "_s";
      EXPECT_NEAR(Number(s, key), loop, 1.5e-3) << key << ", the MEAS age gives " << loop;
    }
  }
}

// The delay identification on a rig refuses what the rig owns, and an
// amplitude over half its force limit.
TEST_F(HilSessionTest, DelayIdentificationOnARigRefusesTheRigsOwnFields) {
  StartServer();
  EXPECT_NE(Refused(R"({"hil_delay_identification": {"rig": "emu", "transport_delay": 0.03}})")
                .find("hil_delay_identification.transport_delay is the rig's own"),
            std::string::npos);
  EXPECT_NE(Refused(R"({"hil_delay_identification": {"rig": "emu", "amplitude": 2000}})")
                .find("hil_delay_identification.amplitude must be at most half the rig's force_max (1500 N)"),
            std::string::npos);
  EXPECT_NE(Refused(R"({"hil_delay_identification": {"rig": "nope"}})")
                .find("hil_delay_identification.rig 'nope' is not a rig of this server"),
            std::string::npos);
  EXPECT_NE(Refused(R"({"hil_delay_identification": {"adapter_channel": 1}})").find("give hil_delay_identification.rig"),
            std::string::npos);
}

// T5: the emulator killed mid-run. The session faults adapter_timeout after
// meas_timeout_cycles (50 here, the rig's) without a MEAS, sends its zero
// CMD in that cycle, and keeps every record.
TEST_F(HilSessionTest, KilledEmulatorFaultsWithAdapterTimeoutAndKeepsTheRecords) {
  Emulator emulator(MakeTempDir("hil-emu"), {"--channels", "2", "--delay-cmd", "0.001", "--delay-meas", "0.001"},
                    "bogie-rig-slack");
  StartServer(emulator.port());
  auto connection = server_->Connect();
  const std::string id = SubmitJson(connection, Session("bogie-rig-slack", 30, "")).id();
  ASSERT_TRUE(WatchUntil(connection, id, [](const v1::JobEvent& e) {
    return e.has_hil_timing() && e.hil_timing().t() >= 1.0;
  }, 60s)) << "the session did not run for 1 s: " << client::GetJob(connection, id).message();
  emulator.Kill();
  std::vector<v1::JobEvent> events;
  ASSERT_EQ(WaitForTerminalState(connection, id, 60s, &events), v1::FAILED);
  const std::string message = events.back().state_change().message();
  EXPECT_EQ(message.rfind("adapter_timeout: no MEAS for 50 cycles (50.0 ms) after cycle ", 0), 0u) << message;
  EXPECT_TRUE(std::any_of(events.begin(), events.end(), [](const v1::JobEvent& e) { return e.has_hil_fault(); }));
  const auto records = Records(id);
  ASSERT_FALSE(records.empty());
  std::size_t last_fresh = 0, first_safe = records.size();
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].state == static_cast<std::uint8_t>(hil::CycleState::kSafe)) {
      first_safe = i;
      break;
    }
    if (records[i].rx_flags & hil::kRxFresh) last_fresh = i;
  }
  ASSERT_LT(first_safe, records.size());
  // The fault in the 50th cycle without a MEAS; its zero CMD within that
  // cycle: (50 + 2) P of the last MEAS, plus 5 ms for a loaded machine.
  EXPECT_EQ(records[first_safe].k - records[last_fresh].k, 50u);
  ASSERT_GT(records[first_safe].send_ns, 0);
  EXPECT_LE(records[first_safe].send_ns - records[last_fresh].wake_ns, 52'000'000 + 5'000'000);
  // Files complete: the summary, the time series to the last record.
  const auto summary = ReadJson(JobDir(id) / "summary.json");
  EXPECT_EQ(Text(summary, "stop_kind"), "FAULT");
  EXPECT_EQ(Number(summary, "cycles"), static_cast<double>(records.size()));
  EXPECT_TRUE(fs::exists(JobDir(id) / "timeseries.csv"));
}

// T6: the emulator stopped for 0.5 s: the watchdog faults; the stale burst
// that arrives after SIGCONT is never applied (the session is SAFE).
TEST_F(HilSessionTest, StoppedEmulatorFaultsAndItsStaleBurstIsNeverApplied) {
  Emulator emulator(MakeTempDir("hil-emu"), {"--channels", "2", "--delay-cmd", "0.001", "--delay-meas", "0.001"},
                    "bogie-rig-slack");
  StartServer(emulator.port());
  auto connection = server_->Connect();
  const std::string id = SubmitJson(connection, Session("bogie-rig-slack", 30, "")).id();
  ASSERT_TRUE(WatchUntil(connection, id, [](const v1::JobEvent& e) {
    return e.has_hil_timing() && e.hil_timing().t() >= 1.0;
  }, 60s));
  emulator.Signal(SIGSTOP);
  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(WatchUntil(connection, id, [](const v1::JobEvent& e) { return e.has_hil_fault(); }, 60s, &events));
  emulator.Signal(SIGCONT);
  ASSERT_EQ(WaitForTerminalState(connection, id, 60s, &events), v1::FAILED);
  EXPECT_NE(events.back().state_change().message().find("adapter_timeout"), std::string::npos);
  const auto records = Records(id);
  bool safe = false;
  for (const auto& r : records) {
    safe = safe || r.state == static_cast<std::uint8_t>(hil::CycleState::kSafe);
    if (!safe) continue;
    EXPECT_EQ(r.position[0].f_applied, 0.0) << "cycle " << r.k;
    EXPECT_EQ(r.position[1].f_applied, 0.0) << "cycle " << r.k;
  }
  EXPECT_TRUE(safe);
}

// T7: 1 % loss, 0.1 % duplicates and reorders, 2 ms jitter: the session
// completes and its receive counters equal what the emulator injected.
TEST_F(HilSessionTest, LossyLinkCompletesAndCountersEqualTheEmulatorsInjections) {
  Emulator emulator(MakeTempDir("hil-emu"), {"--channels", "2", "--delay-cmd", "0.005", "--delay-meas", "0.005",
                                             "--jitter", "0.002", "--loss", "0.01", "--dup", "0.001", "--reorder",
                                             "0.001", "--seed", "7"},
                    "bogie-rig-slack");
  StartServer(emulator.port());
  std::string id, message;
  // Neither the emulator nor the server is a real-time process on a shared
  // machine. The emulator can be descheduled for more than bogie-rig-1's
  // 20-cycle adapter watchdog (seen once in six runs); the server's loop can
  // wake tens of milliseconds late and then find MEAS older than a 50-cycle
  // max_meas_age in its socket (8 late ones, once in CI). Neither is what
  // this test is about, so the age bound is that of the overrun rule (200
  // periods): a wake late enough to make a MEAS late faults the session
  // instead, and rx_late == 0 checks that the injected jitter, duplicates
  // and reorders never make one. (The MEAS timeout stays the rig's 50: a job
  // may only tighten it.)
  ASSERT_EQ(Run(Session("bogie-rig-slack", 8, R"(, "watchdog": {"meas_timeout_cycles": 50, "max_meas_age": 200})"),
                &id, &message),
            v1::SUCCEEDED)
      << message;
  const auto s = ReadJson(JobDir(id) / "summary.json");
  EXPECT_GT(Number(s, "adapter_injected_drops"), 20);
  EXPECT_EQ(Number(s, "rx_lost"), Number(s, "adapter_injected_drops"));
  EXPECT_EQ(Number(s, "rx_duplicate"), Number(s, "adapter_injected_dups"));
  EXPECT_EQ(Number(s, "rx_reordered"), Number(s, "adapter_injected_reorders"));
  EXPECT_EQ(Number(s, "rx_late"), 0);
}

// T8: Cancel ramps out (the ramp-out cycles are recorded) and ends CANCELLED;
// an emergency stop skips the ramp: its zero CMD leaves in the first cycle
// after the flag (median under 5 ms of the RPC, every trial under 50 ms on a
// loaded machine), and the job is CANCELLED with stop_kind EMERGENCY.
TEST_F(HilSessionTest, CancelRampsOutAndEmergencyStopGoesSafeAtOnce) {
  StartServer();
  auto connection = server_->Connect();
  {
    const std::string id = SubmitJson(connection, Session("emu", 60, "")).id();
    ASSERT_TRUE(WatchUntil(connection, id, [](const v1::JobEvent& e) {
      return e.has_hil_timing() && e.hil_timing().t() >= 0.5;
    }, 60s));
    client::CancelJob(connection, id);
    ASSERT_EQ(WaitForTerminalState(connection, id, 60s), v1::CANCELLED);
    const auto records = Records(id);
    const auto ramp = std::count_if(records.begin(), records.end(), [](const hil::CycleRecord& r) {
      return r.state == static_cast<std::uint8_t>(hil::CycleState::kRampOut);
    });
    EXPECT_EQ(ramp, 200);  // ramp_out 0.2 s
    EXPECT_EQ(records.back().position[0].f_c, 0.0);
    const auto s = ReadJson(JobDir(id) / "summary.json");
    EXPECT_EQ(Text(s, "stop_kind"), "CANCEL");
  }
  std::vector<double> latency_ms;
  for (int trial = 0; trial < 20; ++trial) {
    const std::string id = SubmitJson(connection, Session("emu", 60, "")).id();
    ASSERT_TRUE(WatchUntil(connection, id, [](const v1::JobEvent& e) {
      return e.has_hil_state() && e.hil_state().state() == "RUNNING";
    }, 60s));
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const std::int64_t before = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    v1::EmergencyStopRequest request;
    request.set_job_id(id);
    request.set_reason("test");
    v1::Job job;
    auto context = connection.Context();
    ASSERT_TRUE(connection.stub().EmergencyStop(context.get(), request, &job).ok());
    ASSERT_EQ(WaitForTerminalState(connection, id, 60s), v1::CANCELLED);
    const auto records = Records(id);
    auto safe = std::find_if(records.begin(), records.end(), [](const hil::CycleRecord& r) {
      return r.state == static_cast<std::uint8_t>(hil::CycleState::kSafe);
    });
    ASSERT_NE(safe, records.end());
    ASSERT_GT(safe->send_ns, 0);
    latency_ms.push_back((safe->send_ns - before) * 1e-6);
    const auto s = ReadJson(JobDir(id) / "summary.json");
    EXPECT_EQ(Text(s, "stop_kind"), "EMERGENCY");
    EXPECT_EQ(std::count_if(records.begin(), records.end(), [](const hil::CycleRecord& r) {
      return r.state == static_cast<std::uint8_t>(hil::CycleState::kRampOut);
    }), 0);
  }
  std::sort(latency_ms.begin(), latency_ms.end());
  EXPECT_LT(latency_ms[latency_ms.size() / 2], 5.0);
  EXPECT_LT(latency_ms.back(), 50.0);
  std::printf("E-stop to zero CMD over %zu trials: median %.2f ms, max %.2f ms\n", latency_ms.size(),
              latency_ms[latency_ms.size() / 2], latency_ms.back());
}

// T9: demands over the job's force limit are clamped and counted; an
// injected stroke trip faults within 2 cycles of its MEAS.
TEST_F(HilSessionTest, LimitsClampDemandsAndAStrokeTripFaultsWithinTwoCycles) {
  StartServer();
  {
    std::string id, message;
    ASSERT_EQ(Run(Session("emu", 2, R"(, "limits": {"force_max": 150})"), &id, &message), v1::SUCCEEDED) << message;
    const auto s = ReadJson(JobDir(id) / "summary.json");
    EXPECT_GT(Number(s, "force_clamps"), 0);
    for (const auto& r : Records(id)) {
      EXPECT_LE(std::abs(r.position[0].f_c), 150.0);
      EXPECT_LE(std::abs(r.position[1].f_c), 150.0);
    }
  }
  {
    std::string id, message;
    ASSERT_EQ(Run(Session("emu", 30, R"(, "emulator": {"args": ["--fault-at", "0.5s:stroke-trip"]})"), &id,
                  &message),
              v1::FAILED);
    // The emulator trips, goes SAFE and sends ERROR 0x5001 in place of its
    // next MEAS: the session faults within 2 cycles of its last MEAS.
    EXPECT_NE(message.find("adapter ERROR 0x5001 LIMIT_TRIP"), std::string::npos) << message;
    const auto records = Records(id);
    std::size_t last_fresh = 0, safe = records.size();
    for (std::size_t i = 0; i < records.size() && safe == records.size(); ++i) {
      if (records[i].state == static_cast<std::uint8_t>(hil::CycleState::kSafe)) safe = i;
      else if (records[i].rx_flags & hil::kRxFresh) last_fresh = i;
    }
    ASSERT_LT(safe, records.size());
    EXPECT_GE(records[safe].t, 0.5);
    EXPECT_LE(records[safe].k - records[last_fresh].k, 2u);
  }
}

// T10: an adapter that cannot become ready: FAILED NOT_READY, and the
// emulator never saw a START.
TEST_F(HilSessionTest, NotReadyAdapterFailsTheSessionWithoutStart) {
  Emulator emulator(MakeTempDir("hil-emu"), {"--channels", "2", "--not-ready"});
  StartServer(emulator.port());
  std::string id, message;
  ASSERT_EQ(Run(Session("bogie-rig-1", 5, ""), &id, &message), v1::FAILED);
  EXPECT_NE(message.find("NOT_READY"), std::string::npos) << message;
  EXPECT_EQ(emulator.Log().find("START accepted"), std::string::npos);
}

// T12: a 3.5 ms stall in one cycle at 1 kHz: three consecutive overruns;
// limit 3 faults naming them, limit 5 lets the run end with every cycle. The
// ratio rule is relaxed: with other tests beside it a shared machine
// overruns more than 1 % of a second now and then, and that rule is not
// under test here.
//
// A shared 2-core machine also overruns on its own now and then, several
// cycles in a row. An attempt whose overrun or lag fault names a cycle
// outside the stall's window [500, 510] measured the machine, not the
// stall: it is void and run again, at most kAttempts times. An attempt that
// faults inside the window, or ends any other way, is judged.
constexpr int kAttempts = 4;
constexpr std::uint64_t kStallCycle = 500;  // stall_at 0.5 s at 1 kHz

// The cycle an overrun or lag fault names ("... in cycle N"), if any.
std::optional<std::uint64_t> FaultCycle(const std::string& message) {
  if (message.rfind("overrun:", 0) != 0 && message.rfind("lag:", 0) != 0) return std::nullopt;
  const auto at = message.find("in cycle ");
  if (at == std::string::npos) return std::nullopt;
  return std::stoull(message.substr(at + 9));
}

bool OutsideStallWindow(const std::string& message) {
  const auto k = FaultCycle(message);
  return k && (*k < kStallCycle || *k > kStallCycle + 10);
}

TEST_F(HilSessionTest, InjectedStallGivesThreeConsecutiveOverruns) {
  StartServer();
  const std::string stall = R"(, "fault_injection": {"stall_at": 0.5, "stall": 0.0035})";
  const auto rules = [](int limit) {
    return fmt::format(R"("overruns": {{"max_lag_periods": 10, "max_consecutive": {}, "max_ratio": 0.5}})", limit);
  };
  // Runs the stalled session until an attempt is not void.
  const auto run = [&](int limit, std::string* id, std::string* message) {
    v1::JobState state = v1::JOB_STATE_UNSPECIFIED;
    for (int attempt = 1; attempt <= kAttempts; ++attempt) {
      state = Run(Session("emu", 2, stall, rules(limit)), id, message);
      if (state != v1::FAILED || !OutsideStallWindow(*message)) return state;
      std::cerr << "attempt " << attempt << " void, the machine overran by itself: " << *message << "\n";
    }
    ADD_FAILURE() << kAttempts << " attempts all void: this machine overruns by itself too often for T12";
    return state;
  };
  {
    std::string id, message;
    ASSERT_EQ(run(3, &id, &message), v1::FAILED) << message;
    EXPECT_NE(message.find("3 consecutive overruns (limit 3)"), std::string::npos) << message;
    // The fault is the stall's: its third overrun, two cycles after it.
    const auto k = FaultCycle(message);
    ASSERT_TRUE(k.has_value()) << message;
    EXPECT_GE(*k, kStallCycle + 2) << message;
  }
  {
    std::string id, message;
    ASSERT_EQ(run(5, &id, &message), v1::SUCCEEDED) << message;
    const auto s = ReadJson(JobDir(id) / "summary.json");
    EXPECT_GE(Number(s, "max_consecutive_overruns"), 3);
    EXPECT_DOUBLE_EQ(Number(s, "model_time_s"), Number(s, "cycles") * 0.001);
    // Cycles never skipped: every k from 0 to the last; and the stall's
    // cycle starts a run of at least three overruns.
    const auto records = Records(id);
    for (std::size_t i = 0; i < records.size(); ++i) ASSERT_EQ(records[i].k, i);
    ASSERT_GT(records.size(), kStallCycle + 3);
    EXPECT_GE(records[kStallCycle + 2].consecutive_overruns, 3u);
  }
}

// T13: the server killed mid-session: after a restart the job is
// INTERRUPTED, cycles.bin is readable to its last flush, and the emulator
// went to SAFE on its own watchdog.
TEST_F(HilSessionTest, KilledServerLeavesTheJobInterruptedAndTheEmulatorSafe) {
  Emulator emulator(MakeTempDir("hil-emu"), {"--channels", "2", "--delay-cmd", "0.001", "--delay-meas", "0.001"},
                    "bogie-rig-slack");
  StartServer(emulator.port());
  std::string id;
  {
    auto connection = server_->Connect();
    id = SubmitJson(connection, Session("bogie-rig-slack", 60, "")).id();
    ASSERT_TRUE(WatchUntil(connection, id, [](const v1::JobEvent& e) {
      return e.has_hil_timing() && e.hil_timing().t() >= 1.0;
    }, 60s));
  }
  server_->Kill();
  ASSERT_TRUE(WaitUntil([&] { return emulator.Log().find("SAFE") != std::string::npos; }, 20s))
      << emulator.Log();
  std::size_t partial = 0;
  const auto records = Records(id, &partial);
  EXPECT_GE(records.size(), 900u);  // flushed every 100 ms: at least 1 s of cycles
  for (std::size_t i = 0; i < records.size(); ++i) ASSERT_EQ(records[i].k, i);
  server_.emplace(dir_ / "data", std::vector<std::string>{"--hil-rigs", (dir_ / "rigs.json").string()});
  auto connection = server_->Connect();
  EXPECT_EQ(client::GetJob(connection, id).state(), v1::INTERRUPTED);
}

// Bad input before any datagram: an unknown rig, limits beyond the rig's,
// an adaptive solver, a position mapped twice.
TEST_F(HilSessionTest, BadSessionSpecsAreRefusedNamingTheField) {
  StartServer();
  auto connection = server_->Connect();
  EXPECT_NE(Refused(Session("nope", 5, "")).find("hil_session.rig 'nope' is not a rig of this server"),
            std::string::npos);
  EXPECT_NE(Refused(Session("emu", 5, R"(, "limits": {"force_max": 5000})"))
                .find("hil_session.limits.force_max 5000 N exceeds the rig's 3000 N"),
            std::string::npos);
  EXPECT_NE(Refused(Session("emu", 5, R"(, "solver": "CVODE")")).find("hil_session.solver must be fixed-step"),
            std::string::npos);
  const std::string twice = R"({"hil_session": {"rig": "emu", "channels": [
      {"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0},
      {"position": "B1_FRONT", "mode": "IDEAL_DELAYED", "delay": 0.03}]}})";
  EXPECT_NE(Refused(twice).find("hil_session.channels[1].position B1_FRONT is mapped twice"), std::string::npos);
  // COUNT_ONLY: refused on a UDP rig, accepted on an emulator rig.
  EXPECT_NE(Refused(Session("bogie-rig-1", 5, "", R"("overruns": {"policy": "COUNT_ONLY"})"))
                .find("hil_session.overruns.policy COUNT_ONLY is for benchmarks and emulator rigs"),
            std::string::npos);
  EXPECT_FALSE(SubmitJson(connection, Session("emu", 0.5, "", R"("overruns": {"policy": "COUNT_ONLY"})")).id().empty());
  const std::string channel_twice = R"({"hil_session": {"rig": "emu", "channels": [
      {"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0},
      {"position": "B1_REAR", "mode": "HARDWARE", "adapter_channel": 0}]}})";
  EXPECT_NE(Refused(channel_twice).find("adapter_channel 0 is mapped twice"), std::string::npos);
  // The adapter's PID has no derivative filter, and needs a rig.
  const std::string filtered = R"({"hil_session": {"rig": "emu", "controller": {"location": "ADAPTER",
      "lateral": {"kp": 1}, "derivative_filter_time": 0.005},
      "channels": [{"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0}]}})";
  EXPECT_NE(Refused(filtered).find("hil_session.controller.derivative_filter_time must be 0 with "
                                   "controller.location ADAPTER"),
            std::string::npos);
  const std::string no_rig = R"({"hil_session": {"controller": {"location": "ADAPTER", "lateral": {"kp": 1}},
      "channels": [{"position": "B1_FRONT", "mode": "IDEAL_DELAYED", "delay": 0.03}]}})";
  EXPECT_NE(Refused(no_rig).find("hil_session.rig is required with controller.location ADAPTER"), std::string::npos);
}

}  // namespace
}  // namespace railstab::testing
