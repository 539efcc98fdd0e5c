// The master state machine through the ActuatorLink interface: against an
// in-process slave (LocalEmulatorLink: the same bytes, a virtual clock) for
// the handshake, cycles, resends, refusals and the fault sequence; and once
// over loopback UDP against an adapter built on the SDK (UdpActuatorLink
// and AdapterRunner).
#include "hil/actuator_link.h"

#include <atomic>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "hil/sdk/adapter.h"

namespace railstab::hil {
namespace {

LocalEmulatorSetup Local() {
  LocalEmulatorSetup s;
  s.rig.rig_id = MakeRigId("local");
  s.rig.n_ch = 2;
  s.rig.caps = kCapDirect | kCapEmulator;
  s.rig.limits[0] = s.rig.limits[1] = {3000, 0.025};
  s.actuator.actuator.model = ActuatorModel::kInertial;
  s.actuator.inner_rate_hz = 5000;
  s.actuator.noise_N = 0;
  return s;
}

MasterSetup Job() {
  MasterSetup m;
  m.session_id = 0x77;
  m.expected_rig_id = MakeRigId("local");
  m.required_caps = kCapDirect;
  Config& c = m.config;
  c.period_us = 1000;
  c.adapter_watchdog_cycles = 20;
  c.n_ch = 2;
  c.ramp_out_s = 0.005;
  for (int i = 0; i < 2; ++i) {
    c.channels[i].adapter_channel = static_cast<std::uint8_t>(i);
    c.channels[i].inner_loop = InnerLoopCode::kDirect;
    c.channels[i].position = i == 0 ? Position::kB1Front : Position::kB2Front;
    c.channels[i].force_limit_N = 2000;
    c.channels[i].stroke_trip_m = 0.025;
    c.channels[i].gain = std::nan("");
  }
  return m;
}

Cmd Demand(double f0, double f1) {
  Cmd c;
  c.n_ch = 2;
  c.flags = kCmdForcesEnabled;
  c.demand[0] = f0;
  c.demand[1] = f1;
  return c;
}

TEST(LocalEmulatorLink, HandshakeCyclesAndClose) {
  LocalEmulatorLink link(Local());
  std::string error;
  ASSERT_TRUE(link.Open(Job(), &error)) << error;
  EXPECT_EQ(link.slave().state(), State::kReady);
  EXPECT_EQ(RigIdText(link.master().rig().rig_id), "local");
  ASSERT_TRUE(link.Start(0, &error)) << error;
  EXPECT_EQ(link.slave().state(), State::kRunning);

  for (std::uint64_t k = 0; k < 50; ++k) {
    // Channel 1 alternates past its limit (at 500 Hz the mass hardly moves).
    link.Send({k, Demand(100 * std::sin(0.1 * static_cast<double>(k)), k % 2 ? 5000 : -5000)});
    MeasFrame m;
    ASSERT_TRUE(link.PollNewest(&m)) << k;
    EXPECT_EQ(m.cycle, k);
    EXPECT_TRUE(std::isfinite(m.meas.channels[0].f_t));
    EXPECT_LE(std::abs(m.meas.channels[1].f_c), 2000);  // the adapter enforces CONFIG
    EXPECT_TRUE(m.meas.channels[1].status & kChForceClamped);
    EXPECT_FALSE(link.PollNewest(&m));  // one MEAS per CMD
  }
  ASSERT_TRUE(link.Close(StopMode::kRamp, StopReason::kEnd, &error)) << error;
  EXPECT_EQ(link.slave().state(), State::kAlive);
  EXPECT_EQ(link.master().phase(), MasterPhase::kDone);
  ASSERT_TRUE(link.master().has_stats());
  EXPECT_GE(link.master().stats().cmd_rx, 50u);
  const LinkCounters c = link.Counters();
  EXPECT_EQ(c.cmd_tx, 50u);
  EXPECT_EQ(c.meas_rx, 50u);
  EXPECT_EQ(c.meas_lost, 0u);
  EXPECT_EQ(c.rx_duplicate + c.rx_reordered + c.rx_malformed + c.rx_foreign, 0u);
}

TEST(LocalEmulatorLink, LostControlPdusAreResentWithTheirSeq) {
  LocalEmulatorLink link(Local());
  link.DropToSlave(3);  // HELLO and two of its resends
  std::string error;
  ASSERT_TRUE(link.Open(Job(), &error)) << error;
  EXPECT_EQ(link.Counters().resends, 3u);
  EXPECT_EQ(link.slave().counters().duplicate, 0u);
}

TEST(LocalEmulatorLink, AnAdapterThatNeverAnswersFailsTheSession) {
  LocalEmulatorLink link(Local());
  link.DropToSlave(1000);
  std::string error;
  EXPECT_FALSE(link.Open(Job(), &error));
  EXPECT_EQ(error, "adapter_unresponsive in ALIVE");
  EXPECT_EQ(link.Counters().resends, 10u);
}

TEST(LocalEmulatorLink, RefusalsNameTheirCode) {
  {
    LocalEmulatorLink link(Local());
    MasterSetup job = Job();
    job.expected_rig_id = MakeRigId("bogie-rig-1");
    std::string error;
    EXPECT_FALSE(link.Open(job, &error));
    EXPECT_EQ(error, "HELLO refused: NACK 0x5004");
  }
  {
    LocalEmulatorLink link(Local());
    MasterSetup job = Job();
    job.config.channels[0].force_limit_N = 4000;  // more than the rig's 3000
    std::string error;
    EXPECT_FALSE(link.Open(job, &error));
    EXPECT_EQ(error.rfind("channels[0] (adapter channel 0): the rig declares force_max 3000 N", 0), 0u) << error;
    EXPECT_NE(error.find("below the job's 4000 N"), std::string::npos) << error;
  }
  {
    LocalEmulatorLink link(Local());
    MasterSetup job = Job();
    job.config.period_us = 500;  // the rig's minimum is 1000
    std::string error;
    EXPECT_FALSE(link.Open(job, &error));
    EXPECT_EQ(error, "CONFIG refused: NACK 0x5006");
  }
}

TEST(LocalEmulatorLink, SafeStateSendsZeroCmdThenStopImmediate) {
  LocalEmulatorLink link(Local());
  std::string error;
  ASSERT_TRUE(link.Open(Job(), &error)) << error;
  ASSERT_TRUE(link.Start(0, &error)) << error;
  link.Send({0, Demand(500, 500)});
  MeasFrame m;
  ASSERT_TRUE(link.PollNewest(&m));
  link.SafeState(1);
  EXPECT_EQ(link.slave().cmd_cycle(), 1u);
  EXPECT_EQ(link.slave().cmd().flags & kCmdForcesEnabled, 0);
  EXPECT_EQ(link.slave().state(), State::kStopped);
  link.SafeState(2);  // the second and third are ACKed, nothing changes
  link.SafeState(3);
  EXPECT_EQ(link.slave().state(), State::kStopped);
  EXPECT_EQ(link.slave().counters().nacks, 0u);
}

// An SDK adapter: the demand comes back as F_t, halved.
class HalfRig : public RigDriver {
 public:
  bool Open(SlaveSetup* d, std::string*) override {
    d->rig_id = MakeRigId("half");
    d->n_ch = 1;
    d->caps = kCapDirect;
    d->limits[0] = {1000, 0.02};
    return true;
  }
  void ReadInputs(const Config&, Meas* meas) override {
    meas->channels[0] = {f_c_, f_c_ / 2, std::nan(""), 0, kChActive};
  }
  void WriteOutputs(const Config&, const Cmd& cmd, double scale) override {
    f_c_ = (cmd.flags & kCmdForcesEnabled) ? cmd.demand[0] * scale : 0;
  }
  void EnterSafeState() override { f_c_ = 0; }

 private:
  double f_c_ = 0;
};

TEST(UdpActuatorLink, AgainstAnSdkAdapterOnLoopback) {
  HalfRig rig;
  AdapterOptions options;
  options.listen = "127.0.0.1:0";
  AdapterRunner runner(rig, options);
  std::atomic<bool> stop{false};
  std::thread adapter([&] { runner.Run(stop); });
  while (runner.port() == 0 && runner.error().empty()) std::this_thread::yield();
  ASSERT_NE(runner.port(), 0) << runner.error();

  UdpActuatorLink link("127.0.0.1:" + std::to_string(runner.port()));
  MasterSetup job = Job();
  job.expected_rig_id = MakeRigId("half");
  job.config.n_ch = 1;
  job.config.channels[0].force_limit_N = 1000;
  job.config.channels[0].stroke_trip_m = 0.02;
  std::string error;
  ASSERT_TRUE(link.Open(job, &error)) << error;
  ASSERT_TRUE(link.Start(0, &error)) << error;
  for (std::uint64_t k = 0; k < 20; ++k) {
    Cmd c = Demand(10.0 * static_cast<double>(k), 0);
    c.n_ch = 1;
    link.Send({k, c});
    MeasFrame m;
    while (!link.PollNewest(&m)) {
    }
    EXPECT_EQ(m.cycle, k);
    EXPECT_EQ(m.meas.channels[0].f_t, 5.0 * static_cast<double>(k));
  }
  EXPECT_GT(link.Counters().rtt_ns, 0);
  ASSERT_TRUE(link.Close(StopMode::kImmediate, StopReason::kEnd, &error)) << error;
  EXPECT_EQ(link.master().stats().cmd_rx, 20u);
  stop = true;
  adapter.join();
}

}  // namespace
}  // namespace railstab::hil
