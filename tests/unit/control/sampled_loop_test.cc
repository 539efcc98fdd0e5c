// The one sampled loop on a toy plant, under each clock: the order of
// measure, command, record and advance; the delay seen by the plant; an
// outside party stepping the loop; cancellation at a block boundary; a paced
// clock that never wakes before a sample is due.
#include "control/sampled_loop.h"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "control/loop_clock.h"

namespace railstab {
namespace {

// x_{k+1} = x_k + T (F_front + F_rear): an integrator the loop can steer.
struct ToyPlant {
  double x = 0.001;
  std::vector<ActingCommands> seen;
  Eigen::Vector2d Measure() const { return {x, 0}; }
  void Advance(std::size_t, const ActingCommands& u) {
    seen.push_back(u);
    x += 1e-3 * (u.newer(0) + u.newer(1));
  }
};

ControllerConfig Proportional(double delay) {
  ControllerConfig c;
  c.lateral = {2, 0, 0};
  c.delay = delay;
  return c;
}

TEST(SampledLoopTest, CommandsReachThePlantAfterTheDelay) {
  const ControlPath path(Proportional(0.003), 1e-3, 1.8);
  ToyPlant plant;
  OfflineClock clock(nullptr, 11);
  std::vector<Eigen::Vector2d> computed;
  const std::size_t n = RunSampledLoop(plant, &path, clock, 10,
                                       [&](std::size_t, const ToyPlant&, const LoopCommands& u) {
                                         computed.push_back(u.computed);
                                       });
  EXPECT_EQ(n, 11u);
  ASSERT_EQ(plant.seen.size(), 10u);
  for (std::size_t k = 0; k < 10; ++k) {
    const Eigen::Vector2d expected = k >= 3 ? computed[k - 3] : Eigen::Vector2d::Zero();
    EXPECT_EQ(plant.seen[k].newer, expected) << k;
  }
  // u_0 from e = -1000 x_0 = -1 mm, kp 2 N/mm: F_y = -2 N split over two actuators.
  EXPECT_DOUBLE_EQ(computed[0](0), -1.0);
  EXPECT_DOUBLE_EQ(computed[0](1), -1.0);
}

TEST(SampledLoopTest, PassiveLoopGivesZeroCommands) {
  ToyPlant plant;
  OfflineClock clock(nullptr, 6);
  RunSampledLoop(plant, nullptr, clock, 5, [](std::size_t, const ToyPlant&, const LoopCommands&) {});
  ASSERT_EQ(plant.seen.size(), 5u);
  for (const auto& u : plant.seen) EXPECT_EQ(u.newer, Eigen::Vector2d::Zero());
  EXPECT_DOUBLE_EQ(plant.x, 0.001);
}

TEST(SampledLoopTest, CancelStopsAtTheNextBlockAndKeepsTheSamplesRun) {
  std::atomic<bool> cancel{false};
  RunControl control;
  control.cancel = &cancel;
  std::vector<std::size_t> blocks;
  OfflineClock clock(&control, 20001, [&](std::size_t k) {
    blocks.push_back(k);
    cancel = true;  // asked during the first block hook
  });
  ToyPlant plant;
  const std::size_t n = RunSampledLoop(plant, nullptr, clock, 20000,
                                       [](std::size_t, const ToyPlant&, const LoopCommands&) {});
  EXPECT_EQ(n, OfflineClock::kBlock);
  EXPECT_EQ(blocks, std::vector<std::size_t>{OfflineClock::kBlock});
}

TEST(SampledLoopTest, AnOutsidePartyStepsTheLoop) {
  const ControlPath path(Proportional(0), 1e-3, 1.8);
  ExternalClock clock;
  ToyPlant plant;
  std::mutex mutex;
  std::condition_variable recorded;
  std::size_t samples = 0;
  std::size_t result = 0;
  std::thread loop([&] {
    result = RunSampledLoop(plant, &path, clock, 1000,
                            [&](std::size_t, const ToyPlant&, const LoopCommands&) {
                              std::lock_guard lock(mutex);
                              ++samples;
                              recorded.notify_all();
                            });
  });
  for (const std::size_t grant : {3u, 1u, 4u}) {
    std::unique_lock lock(mutex);
    const std::size_t target = samples + grant;
    lock.unlock();
    clock.Grant(grant);
    lock.lock();
    recorded.wait(lock, [&] { return samples >= target; });
    EXPECT_EQ(samples, target);  // never a sample more than granted
  }
  clock.Close();
  loop.join();
  EXPECT_EQ(result, 8u);
  EXPECT_EQ(samples, 8u);
}

TEST(SampledLoopTest, PacedClockNeverWakesBeforeASampleIsDue) {
  WallClock clock(2e-4);
  ToyPlant plant;
  std::vector<double> lateness;
  RunSampledLoop(plant, nullptr, clock, 20, [&](std::size_t, const ToyPlant&, const LoopCommands&) {
    lateness.push_back(clock.last_lateness());
  });
  ASSERT_EQ(lateness.size(), 21u);
  for (const double l : lateness) EXPECT_GE(l, 0.0);
  clock.Stop();
  EXPECT_FALSE(clock.Tick(21));
}

}  // namespace
}  // namespace railstab
