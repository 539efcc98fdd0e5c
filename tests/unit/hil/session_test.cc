// The HIL session library (hil/session/): the histogram against exact
// quantiles, the record ring, the configuration checks, a session through
// the in-process link in LOCKSTEP against the offline run, IDEAL_DELAYED
// channels paced in real time against the offline run with that delay, and
// no allocation on the real-time thread while it runs cycles.
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "hil/actuator_link.h"
#include "hil/session/hil_session.h"
#include "model/bogie_parameters.h"
#include "solve/linear_simulation.h"

// Allocations made by the thread named railstab-rt (hil_session.h).
namespace {
std::atomic<long> g_rt_allocations{0};
bool OnRtThread() {
  char name[32] = "";
  pthread_getname_np(pthread_self(), name, sizeof name);
  return std::strcmp(name, railstab::hil::kRtThreadName) == 0;
}
}  // namespace

// The replaced global operators below pair malloc with free. GCC 12 still
// warns (-Wmismatched-new-delete) where it inlines one of them into a
// new-expression's cleanup, a false positive for a replacement that is
// consistent by construction.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  if (OnRtThread()) g_rt_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace railstab::hil {
namespace {

TEST(LogHistogram, QuantilesBoundTheExactOnesWithinABin) {
  std::mt19937_64 rng(3);
  std::lognormal_distribution<double> d(std::log(80e3), 1.2);  // ns, around 80 us, tail to ms
  LogHistogram h;
  std::vector<std::int64_t> x;
  for (int i = 0; i < 20000; ++i) {
    const auto v = static_cast<std::int64_t>(d(rng));
    x.push_back(v);
    h.Add(v);
  }
  std::sort(x.begin(), x.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const double exact_us = x[static_cast<std::size_t>(std::ceil(q * x.size())) - 1] * 1e-3;
    const double got = h.QuantileUs(q);
    EXPECT_GE(got, exact_us) << q;  // an upper bin edge
    if (exact_us < 1000) {
      EXPECT_LE(got - exact_us, 1.0 + 1e-9) << q;  // 1 us bins
    } else {
      EXPECT_LE(got / exact_us, 1.05 + 1e-9) << q;  // 5 % bins
    }
  }
  EXPECT_DOUBLE_EQ(h.QuantileUs(1), x.back() * 1e-3);
  EXPECT_EQ(h.count(), 20000u);
  EXPECT_DOUBLE_EQ(h.FractionBelowUs(1e9), 1.0);
}

TEST(RecordRing, KeepsOrderAcrossTheWrapAndCountsWhatItDrops) {
  RecordRing ring(5);  // capacity 8
  ASSERT_EQ(ring.capacity(), 8u);
  CycleRecord out[8];
  std::uint64_t next = 0, expect = 0;
  for (int round = 0; round < 5; ++round) {
    for (int i = 0; i < 6; ++i) {
      CycleRecord r;
      r.k = next++;
      ASSERT_TRUE(ring.Push(r));
    }
    const std::size_t n = ring.Pop(out, 8);
    ASSERT_EQ(n, 6u);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(out[i].k, expect++);
  }
  for (int i = 0; i < 10; ++i) ring.Push(CycleRecord{});
  EXPECT_EQ(ring.dropped(), 2u);
}

SessionConfig LinearSession() {
  SessionConfig c;
  c.plant = SessionPlant::kLinearBogie;
  c.linear.bogie = BogieParameters::FromPreset("bogie", "paper");
  c.linear.speed = 100;
  c.duration = 1;
  c.ramp_in = c.ramp_out = 0;
  c.dry_run = 0;
  ControllerConfig pid;
  pid.lateral = {188.627, 42.933, 0.730};
  pid.delay = 0;
  c.controller = pid;
  c.overruns.max_lag_periods = 1e6;  // a loaded test machine: never fault on timing here
  c.overruns.max_consecutive = 1000000;
  c.overruns.max_ratio = 1;
  c.realtime.fifo = false;
  c.realtime.lock_memory = false;
  return c;
}

TEST(SessionConfig, RefusesWhatCannotRunNamingTheField) {
  auto refused = [](SessionConfig c, const std::string& expected) {
    try {
      c.Validate("hil_session");
      ADD_FAILURE() << "accepted; expected " << expected;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  SessionConfig c = LinearSession();
  c.channels[0].mode = ChannelMode::kIdealDelayed;
  c.channels[0].delay = 0.0305;
  refused(c, "hil_session.channels[B1_FRONT].delay must be a whole number of exchange periods");
  c = LinearSession();
  c.channels[2].mode = ChannelMode::kIdealDelayed;
  refused(c, "hil_session.channels[B2_FRONT]: the linear bogie has only B1_FRONT and B1_REAR");
  c = LinearSession();
  c.channels[0].mode = c.channels[1].mode = ChannelMode::kHardware;
  c.channels[0].adapter_channel = c.channels[1].adapter_channel = 1;
  refused(c, "hil_session.channels[B1_REAR].adapter_channel 1 is mapped twice");
  c = LinearSession();
  c.controller->delay = 0.03;
  refused(c, "hil_session.controller.delay must be 0 in a session");
  c = LinearSession();
  c.channels[0].mode = ChannelMode::kHardware;
  c.overruns.policy = OverrunPolicy::kCountOnly;
  refused(c, "hil_session.overruns.policy COUNT_ONLY is for benchmarks and emulator rigs");
  c = LinearSession();
  c.pace = Pace::kLockstep;
  refused(c, "hil_session.pace LOCKSTEP needs at least one HARDWARE channel");
  c = LinearSession();
  c.exchange_steps = 11;
  refused(c, "hil_session.exchange_period");
}

double OfflineYs(double delay, double duration, double* phi_s) {
  LinearSimulationConfig lc;
  lc.bogie = BogieParameters::FromPreset("bogie", "paper");
  lc.speed = 100;
  lc.duration = duration;
  lc.sample_time = 1e-3;
  ControllerConfig pid;
  pid.lateral = {188.627, 42.933, 0.730};
  pid.delay = delay;
  lc.controller = pid;
  const LinearSimulationResult r = SimulateLinear(lc, false);
  *phi_s = r.summary.phi_s;
  return r.summary.y_s;
}

LocalEmulatorSetup IdealLocalRig() {
  LocalEmulatorSetup s;
  s.rig.rig_id = MakeRigId("local");
  s.rig.n_ch = 2;
  s.rig.caps = kCapDirect | kCapEmulator;
  s.rig.limits[0] = s.rig.limits[1] = {1e6, 0.025};
  s.actuator.actuator.model = ActuatorModel::kIdeal;
  s.actuator.noise_N = 0;
  return s;
}

// The in-process link answers each CMD at once: LOCKSTEP through it is the
// offline run without delay, and nothing is allocated on the RT thread.
TEST(HilSession, LockstepThroughTheLocalLinkIsTheOfflineRunWithoutDelay) {
  SessionConfig c = LinearSession();
  c.pace = Pace::kLockstep;
  c.limits.force_max = 1e6;
  c.limits.rate_max = 1e12;
  c.channels[0].mode = ChannelMode::kHardware;
  c.channels[0].adapter_channel = 0;
  c.channels[1].mode = ChannelMode::kHardware;
  c.channels[1].adapter_channel = 1;
  c.Validate("hil_session");
  LocalEmulatorLink link(IdealLocalRig());
  SessionIo io;
  io.link = &link;
  io.rig_id = "local";
  g_rt_allocations = 0;
  const SessionResult r = RunHilSession(c, io, {});
  EXPECT_EQ(g_rt_allocations.load(), 0) << "the real-time thread allocated while it ran cycles";
  ASSERT_EQ(r.stop, StopKind::kEnd) << r.reason;
  ASSERT_EQ(r.cycles, 1001u);
  const SessionIndices idx = ComputeSessionIndices(c, r.records, r.full_cycles);
  double phi = 0;
  const double ys = OfflineYs(0, 1, &phi);
  EXPECT_NEAR(idx.values.at("y_s"), ys, 1e-9 * ys);
  EXPECT_NEAR(idx.values.at("phi_s"), phi, 1e-9 * phi);
  EXPECT_EQ(r.counters.rx_missed, 0u);
}

// IDEAL_DELAYED at 30 ms, paced in real time, no link: the offline run
// with a 30 ms delay.
TEST(HilSession, IdealDelayedChannelsAreTheOfflineDelay) {
  SessionConfig c = LinearSession();
  for (int p : {0, 1}) {
    c.channels[p].mode = ChannelMode::kIdealDelayed;
    c.channels[p].delay = 0.030;
  }
  c.limits.force_max = 1e6;
  c.limits.rate_max = 1e12;
  c.Validate("hil_session");
  SessionIo io;
  g_rt_allocations = 0;
  const SessionResult r = RunHilSession(c, io, {});
  EXPECT_EQ(g_rt_allocations.load(), 0);
  ASSERT_EQ(r.stop, StopKind::kEnd) << r.reason;
  const SessionIndices idx = ComputeSessionIndices(c, r.records, r.full_cycles);
  double phi = 0;
  const double ys = OfflineYs(0.030, 1, &phi);
  EXPECT_NEAR(idx.values.at("y_s"), ys, 1e-9 * ys);
  EXPECT_NEAR(idx.values.at("phi_s"), phi, 1e-9 * phi);
  // Timing was recorded per cycle, on the monotonic clock.
  for (std::size_t i = 1; i < r.records.size(); ++i) {
    EXPECT_EQ(r.records[i].target_ns - r.records[i - 1].target_ns, 1'000'000);
    EXPECT_GE(r.records[i].wake_ns, r.records[i].target_ns);
  }
}

// An E-stop set before the first cycle: the first record is SAFE, the job
// reports EMERGENCY, and the force demands are zero from there.
TEST(HilSession, EmergencyStopGoesSafeInTheCycleItIsSeen) {
  SessionConfig c = LinearSession();
  c.channels[0].mode = ChannelMode::kIdealDelayed;
  c.Validate("hil_session");
  std::atomic<bool> estop{true};
  SessionIo io;
  io.estop = &estop;
  const SessionResult r = RunHilSession(c, io, {});
  EXPECT_EQ(r.stop, StopKind::kEmergency);
  ASSERT_FALSE(r.records.empty());
  EXPECT_EQ(r.records.front().state, static_cast<std::uint8_t>(CycleState::kSafe));
  EXPECT_NE(r.reason.find("emergency stop in cycle 0"), std::string::npos) << r.reason;
  for (const auto& rec : r.records) EXPECT_EQ(rec.position[0].f_applied, 0.0);
}

// The vehicle on RK4 runs cycles without allocating either.
TEST(HilSession, VehiclePlantRunsWithoutAllocatingOnTheRealTimeThread) {
  SessionConfig c;
  c.plant = SessionPlant::kVehicle;
  c.vehicle.speed = 100;
  c.duration = 0.3;
  c.substeps = 2;
  c.ramp_in = 0.1;
  c.ramp_out = 0;
  c.dry_run = 0;
  ControllerConfig pid;
  pid.lateral = {188.627, 42.933, 0.730};
  pid.delay = 0;
  c.controller = pid;
  for (int p = 0; p < 4; ++p) {
    c.channels[p].mode = ChannelMode::kIdealDelayed;
    c.channels[p].delay = 0.030;
  }
  c.overruns = LinearSession().overruns;
  c.realtime = LinearSession().realtime;
  c.Validate("hil_session");
  SessionIo io;
  g_rt_allocations = 0;
  const SessionResult r = RunHilSession(c, io, {});
  EXPECT_EQ(g_rt_allocations.load(), 0);
  ASSERT_EQ(r.stop, StopKind::kEnd) << r.reason;
  EXPECT_EQ(r.cycles, 301u);
  EXPECT_NE(r.plant.find("VEHICLE"), std::string::npos);
  EXPECT_TRUE(std::isfinite(r.records.back().carbody_acc));
}

}  // namespace
}  // namespace railstab::hil
