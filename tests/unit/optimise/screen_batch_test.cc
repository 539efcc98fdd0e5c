// StabilityScreen::CheckBatch (four candidates per SIMD lane set, portable
// and AVX2 builds) against the scalar Check, candidate by candidate: the same
// decided flag, verdict and count of roots outside the region, over many
// random candidates of the paper case in the configurations of the screen
// and margin tests (optimise/stability_screen_test.cc, constraints_test.cc);
// and, where decided, against the balanced exact eigenvalues.
#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "model/linear_bogie.h"
#include "optimise/exact_stability.h"
#include "optimise/stability_screen.h"
#include "solve/objective_batch.h"

namespace railstab {
namespace {

struct BatchCase {
  double delay;
  ActuatorModel actuator;
  double filter;
  ScreenRegion region;
};

std::ostream& operator<<(std::ostream& os, const BatchCase& c) {
  return os << "delay " << c.delay << (c.actuator == ActuatorModel::kIdeal ? " IDEAL" : " INERTIAL")
            << " filter " << c.filter << " region " << c.region.damping_ratio << ", "
            << c.region.radius;
}

struct ScreenSetup {
  explicit ScreenSetup(const BatchCase& p) : plant(Plant(p)), k(Controller(p)),
        d(Discretise(plant, 0.001, p.delay)),
        screen(plant, d, k, bp.actuator_lever_arm, p.region) {}
  static ContinuousPlant Plant(const BatchCase& p) {
    ActuatorConfig a;
    a.model = p.actuator;
    return MakePlant(LinearBogie(BogieParameters{}, 100, InputModel::kContact), a);
  }
  static ControllerConfig Controller(const BatchCase& p) {
    ControllerConfig c;
    c.delay = p.delay;
    c.derivative_filter_time = p.filter;
    c.shared_gains = false;
    return c;
  }
  BogieParameters bp;
  ContinuousPlant plant;
  ControllerConfig k;
  DiscretePlant d;
  StabilityScreen screen;
};

// Random candidates in the box [0, 200]^3 and beyond it, in every form of the
// determinant: shared and separate gains, integrators off in either channel,
// small derivative gains, and exact copies (equal lanes).
void RandomCandidates(std::uint32_t seed, std::size_t n, std::vector<PidGains>& lat,
                      std::vector<PidGains>& yaw) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 200);
  lat.clear();
  yaw.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const double scale = i % 7 == 3 ? 10.0 : 1.0;  // some far outside the box
    PidGains a{scale * u(rng), i % 4 == 0 ? 0.0 : (i % 3 ? 0.2 : 1.0) * u(rng),
               i % 5 == 0 ? 0.05 * u(rng) : scale * u(rng)};
    PidGains b{u(rng), i % 6 == 1 ? 0.0 : 0.2 * u(rng), u(rng)};
    if (i % 97 == 13) a.kp = b.kp = 1e6 * u(rng);  // gains no loop survives
    if (i % 2 == 0) b = a;  // shared
    if (i % 11 == 5) {      // a copy of the previous candidate
      a = lat.back();
      b = yaw.back();
    }
    lat.push_back(a);
    yaw.push_back(b);
  }
  // A NaN gain: every wound value NaN, undecided either way.
  lat[n / 2].kd = std::numeric_limits<double>::quiet_NaN();
}

void ExpectSame(const ScreenVerdict& batch, const ScreenVerdict& one, std::size_t i) {
  EXPECT_EQ(batch.decided, one.decided) << i;
  EXPECT_EQ(batch.stable, one.stable) << i;
  EXPECT_EQ(batch.unstable_poles, one.unstable_poles) << i;
}

class ScreenBatchTest : public ::testing::TestWithParam<BatchCase> {};

TEST_P(ScreenBatchTest, EqualsCheckOnEveryCandidate) {
  const ScreenSetup s(GetParam());
  std::vector<PidGains> lat, yaw;
  RandomCandidates(23, 1500, lat, yaw);
  std::vector<ScreenVerdict> one(lat.size());
  int decided = 0, unstable = 0;
  for (std::size_t i = 0; i < lat.size(); ++i) {
    one[i] = s.screen.Check(lat[i], yaw[i]);
    decided += one[i].decided;
    unstable += one[i].decided && one[i].unstable_poles > 0;
  }
  EXPECT_GE(decided, 1350);
  if (GetParam().delay > 0) {
    EXPECT_GT(unstable, 50);
  }
  for (const BatchIsa isa : {BatchIsa::kPortable, BatchIsa::kAvx2}) {
    if (!BatchIsaAvailable(isa)) continue;
    std::vector<ScreenVerdict> batch(lat.size());
    ScreenBatchStats stats;
    s.screen.CheckBatch(lat, yaw, batch, isa, &stats);
    for (std::size_t i = 0; i < lat.size(); ++i) ExpectSame(batch[i], one[i], i);
    // Both ways out of the lanes are taken: grid steps bisected, and whole
    // candidates handed to Check (at least the NaN one).
    EXPECT_GT(stats.bisected_steps, 0u);
    EXPECT_GE(stats.scalar_checks, 1u);
    EXPECT_LT(stats.scalar_checks, lat.size() / 20);
  }
}

// A candidate's verdict does not depend on its batch: batches of every size
// from 1 to 9, the candidates shuffled.
TEST_P(ScreenBatchTest, VerdictDoesNotDependOnTheBatch) {
  const ScreenSetup s(GetParam());
  std::vector<PidGains> lat, yaw;
  RandomCandidates(29, 300, lat, yaw);
  std::vector<ScreenVerdict> one(lat.size());
  for (std::size_t i = 0; i < lat.size(); ++i) one[i] = s.screen.Check(lat[i], yaw[i]);
  std::vector<std::size_t> order(lat.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(3));
  std::vector<PidGains> sl, sy;
  for (const std::size_t i : order) {
    sl.push_back(lat[i]);
    sy.push_back(yaw[i]);
  }
  std::size_t first = 0, size = 1;
  while (first < sl.size()) {
    const std::size_t n = std::min(size, sl.size() - first);
    std::vector<ScreenVerdict> batch(n);
    s.screen.CheckBatch(std::span<const PidGains>(sl.data() + first, n),
                        std::span<const PidGains>(sy.data() + first, n), batch);
    for (std::size_t j = 0; j < n; ++j) ExpectSame(batch[j], one[order[first + j]], order[first + j]);
    first += n;
    size = size % 9 + 1;
  }
}

// Where the batch decides, its count is the exact eigenvalues' count of
// roots outside the region (unstable poles on the unit circle).
TEST_P(ScreenBatchTest, CountsAsTheExactEigenvalues) {
  const BatchCase p = GetParam();
  const ScreenSetup s(p);
  std::vector<PidGains> lat, yaw;
  RandomCandidates(31, 100, lat, yaw);
  std::vector<ScreenVerdict> batch(lat.size());
  s.screen.CheckBatch(lat, yaw, batch);
  int decided = 0;
  for (std::size_t i = 0; i < lat.size(); ++i) {
    if (!batch[i].decided) continue;
    ++decided;
    ControllerConfig c = s.k;
    c.lateral = lat[i];
    c.yaw = yaw[i];
    const ExactVerdict e = ExactStability(s.plant, s.d, c, s.bp.actuator_lever_arm, p.region);
    EXPECT_EQ(batch[i].unstable_poles, p.region.unit_circle() ? e.unstable_poles : e.outside_region)
        << i << ": kp " << lat[i].kp << " ki " << lat[i].ki << " kd " << lat[i].kd;
  }
  EXPECT_GE(decided, 90);
}

TEST(ScreenBatch, RefusesMismatchedSizes) {
  const ScreenSetup s(BatchCase{0.03, ActuatorModel::kIdeal, 0, {}});
  std::vector<PidGains> lat(3), yaw(2);
  std::vector<ScreenVerdict> out(3);
  EXPECT_THROW(s.screen.CheckBatch(lat, yaw, out), std::invalid_argument);
}

// The unit-circle cases of stability_screen_test.cc and the margin regions of
// constraints_test.cc (30 ms delay).
INSTANTIATE_TEST_SUITE_P(
    PaperCase, ScreenBatchTest,
    ::testing::Values(BatchCase{0.03, ActuatorModel::kIdeal, 0, {}},
                      BatchCase{0.0305, ActuatorModel::kIdeal, 0.002, {}},
                      BatchCase{0.03, ActuatorModel::kInertial, 0, {}},
                      BatchCase{0.0, ActuatorModel::kIdeal, 0, {}},
                      BatchCase{0.03, ActuatorModel::kIdeal, 0, {0.05, 1}},
                      BatchCase{0.03, ActuatorModel::kIdeal, 0, {0.02, 0.9995}},
                      BatchCase{0.03, ActuatorModel::kIdeal, 0, {0, 0.999}},
                      BatchCase{0.03, ActuatorModel::kInertial, 0, {0.05, 1}}));

}  // namespace
}  // namespace railstab
