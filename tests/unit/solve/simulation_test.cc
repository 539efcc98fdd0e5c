// Time-domain behaviour of the linear runs: passive stability on either side
// of the critical speed, the statistic of eq. (11), structural modes of an
// integrator driving inertial actuators, and rejected inputs.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "series_column.h"

#include "core/errors.h"
#include "solve/linear_simulation.h"

namespace railstab {
namespace {

using testing::Column;

double MaxRealPart(double speed) {
  const LinearBogie b(BogieParameters::Paper(), speed, InputModel::kContact);
  Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(b.StateMatrix()), false);
  return es.eigenvalues().real().maxCoeff();
}

// A short lateral bump, then straight track: a free response.
LinearSimulationConfig BumpThenStraight(double speed, double duration) {
  LinearSimulationConfig c;
  c.speed = speed;
  c.duration = duration;
  c.track.source = TrackConfig::Source::kTable;
  c.track.distance = {-10, 1, 3, 5, speed * duration + 10};
  c.track.alignment = {0, 0, 0.002, 0, 0};
  return c;
}

double PeakIn(const std::vector<double>& x, std::size_t from, std::size_t to) {
  double m = 0;
  for (std::size_t i = from; i < to; ++i) m = std::max(m, std::abs(x[i]));
  return m;
}

TEST(SimulationTest, FreeResponseDecaysBelowAndGrowsAboveCriticalSpeed) {
  // The eigenvalues say the paper preset is stable at 95 m/s and unstable at
  // 110 m/s (critical about 103 m/s); the time-domain runs must agree.
  ASSERT_LT(MaxRealPart(95), 0);
  ASSERT_GT(MaxRealPart(110), 0);
  for (double v : {95.0, 110.0}) {
    const auto r = SimulateLinear(BumpThenStraight(v, 12), true);
    const auto& y = Column(r.series, "y_w1");
    const double early = PeakIn(y, 1000, 3000), late = PeakIn(y, 10000, y.size());
    if (v < 100) {
      EXPECT_LT(late, 0.5 * early) << v;
      EXPECT_TRUE(r.summary.stability.stable);
    } else {
      EXPECT_GT(late, 2 * early) << v;
      EXPECT_FALSE(r.summary.stability.stable);
    }
  }
}

TEST(SimulationTest, SummaryStatisticIsMeanPlusThreeStd) {
  LinearSimulationConfig c;
  c.duration = 2;
  c.settle_time = 0.5;
  const auto r = SimulateLinear(c, true);
  const auto& y = Column(r.series, "y_f");
  const auto& t = Column(r.series, "t");
  double s = 0, s2 = 0, n = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (t[k] < 0.5 - 1e-12) continue;
    s += y[k];
    n += 1;
  }
  const double mean = s / n;
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (t[k] >= 0.5 - 1e-12) s2 += (y[k] - mean) * (y[k] - mean);
  }
  EXPECT_EQ(n, 1501);  // t = 0.5 .. 2.0 inclusive
  EXPECT_NEAR(r.summary.y_s, mean + 3 * std::sqrt(s2 / n), 1e-12);
  EXPECT_EQ(r.series.rows(), 2001u);
  EXPECT_EQ(r.summary.samples, 2001u);
  const LinearSimulationCase sim(c);
  const auto obj = sim.Objectives(ControllerConfig{});
  EXPECT_GT(obj[0], 0);
}

TEST(SimulationTest, ObjectivesEqualTheFullRunsStatistic) {
  LinearSimulationConfig c;
  c.duration = 2;
  ControllerConfig k;
  k.lateral = {150, 20, 0.5};
  c.controller = k;
  const LinearSimulationCase sim(c);
  const auto full = sim.Run(false);
  const auto obj = sim.Objectives(k);
  EXPECT_DOUBLE_EQ(obj[0], full.summary.y_s);
  EXPECT_DOUBLE_EQ(obj[1], full.summary.phi_s);
}

TEST(SimulationTest, IntegratorOnInertialActuatorsIsAStructuralMode) {
  LinearSimulationConfig c;
  c.duration = 4;
  ControllerConfig k;
  k.lateral = {188.627, 42.933, 0.730};
  c.controller = k;
  c.actuator.model = ActuatorModel::kInertial;
  const auto r = SimulateLinear(c, false);
  EXPECT_EQ(r.summary.stability.structural_modes, 2);  // lateral and yaw integrators
  EXPECT_TRUE(r.summary.stability.stable);
  EXPECT_GT(r.summary.limits.stroke_exceedances, 0u);  // the integrator winds the stroke
  // Without the integral gain there is no such mode.
  c.controller->lateral.ki = 0;
  const auto r0 = SimulateLinear(c, false);
  EXPECT_EQ(r0.summary.stability.structural_modes, 0);
  EXPECT_TRUE(r0.summary.stability.stable);
  EXPECT_LT(r0.summary.limits.max_stroke, r.summary.limits.max_stroke);
}

TEST(SimulationTest, HighGainWithDelayIsUnstable) {
  LinearSimulationConfig c;
  c.duration = 1;
  ControllerConfig k;
  k.lateral = {20000, 0, 0};  // 2e7 N/m against 30 ms delay
  c.controller = k;
  EXPECT_FALSE(SimulateLinear(c, false).summary.stability.stable);
}

std::string RejectionOf(const LinearSimulationConfig& c) {
  try {
    LinearSimulationCase sim(c);
  } catch (const InvalidArgument& e) {
    return e.what();
  } catch (const ResourceExhausted& e) {
    return std::string("RESOURCE: ") + e.what();
  }
  return "accepted";
}

TEST(SimulationTest, RejectsEachBadInputWithItsOwnMessage) {
  auto with = [](auto mutate) {
    LinearSimulationConfig c;
    mutate(c);
    return RejectionOf(c);
  };
  auto contains = [](const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
  };
  EXPECT_TRUE(contains(with([](auto& c) { c.bogie.wheelset_mass = 0; }),
                       "linear_simulation.bogie.wheelset_mass must be > 0, got 0"));
  EXPECT_TRUE(contains(with([](auto& c) { c.speed = std::nan(""); }),
                       "linear_simulation.speed must be a finite number"));
  EXPECT_TRUE(contains(with([](auto& c) { c.duration = -1; }),
                       "linear_simulation.duration must be > 0"));
  EXPECT_TRUE(contains(with([](auto& c) { c.sample_time = 0.003; }),
                       "must be a whole number of sample_time"));
  // A duration no run can hold (found by the job-spec fuzzer): refused, not
  // converted to a sample count out of range.
  EXPECT_TRUE(contains(with([](auto& c) { c.duration = 4.4e92; }),
                       "linear_simulation.duration (4.4e+92 s) must be less than 2^53 samples"));
  EXPECT_TRUE(contains(with([](auto& c) { c.settle_time = 9; }),
                       "linear_simulation.settle_time must be < duration"));
  EXPECT_TRUE(contains(with([](auto& c) {
                         c.controller = ControllerConfig{};
                         c.controller->delay = -0.01;
                       }),
                       "linear_simulation.controller.delay must be in [0, 10]"));
  EXPECT_TRUE(contains(with([](auto& c) {
                         c.controller = ControllerConfig{};
                         c.controller->lateral.kd = INFINITY;
                       }),
                       "linear_simulation.controller.lateral.kd must be a finite number"));
  EXPECT_TRUE(contains(with([](auto& c) {
                         c.actuator.model = ActuatorModel::kInertial;
                         c.actuator.moving_mass = -50;
                       }),
                       "linear_simulation.actuator.moving_mass must be > 0"));
  EXPECT_TRUE(contains(with([](auto& c) {
                         c.track.source = TrackConfig::Source::kTable;
                         c.track.distance = {0, 10};
                         c.track.alignment = {0, 0};
                       }),
                       "linear_simulation.track.file"));
  EXPECT_TRUE(contains(with([](auto& c) { c.track.spectrum.min_wavelength = -1; }),
                       "linear_simulation.track.min_wavelength"));
  EXPECT_TRUE(contains(with([](auto& c) { c.duration = 30000; }), "RESOURCE: "));
}

}  // namespace
}  // namespace railstab

namespace railstab {
namespace {

TEST(SimulationControlTest, SeriesShowsWhileItGrowsAndCancelKeepsTheRowsRun) {
  LinearSimulationConfig c;
  c.duration = 20;  // 20001 samples
  std::atomic<bool> cancel{false};
  std::vector<std::size_t> shown;
  RunControl control;
  control.cancel = &cancel;
  control.on_series = [&](const TimeSeries& series, std::size_t total) {
    EXPECT_EQ(total, 20001u);
    shown.push_back(series.rows());
    if (series.rows() >= 8192) cancel = true;
  };
  const auto r = SimulateLinear(c, true, control);
  EXPECT_FALSE(r.complete);
  ASSERT_GE(shown.size(), 2u);
  EXPECT_EQ(shown[0], 4096u);
  EXPECT_EQ(shown[1], 8192u);
  EXPECT_EQ(r.series.rows(), 8192u);
  EXPECT_EQ(r.summary.samples, 8192u);
  // The summary covers exactly the rows run: the same as a complete run of
  // that length (8191 steps of 1 ms).
  LinearSimulationConfig shorter = c;
  shorter.duration = 8.191;
  const auto full = SimulateLinear(shorter, false);
  EXPECT_TRUE(full.complete);
  EXPECT_NEAR(r.summary.y_s, full.summary.y_s, 1e-12 * full.summary.y_s);
}

TEST(SimulationControlTest, CancelDuringSetupThrows) {
  LinearSimulationConfig c;
  c.duration = 1000;  // a million samples: the track is sampled in blocks
  std::atomic<bool> cancel{true};
  RunControl control;
  control.cancel = &cancel;
  EXPECT_THROW(SimulateLinear(c, false, control), Cancelled);
}

}  // namespace
}  // namespace railstab

namespace railstab {
namespace {

// An integral or phase-lag inner loop gives each actuator a mode at s = 0
// (the mass at rest at any offset its integral balances), and with a PID
// integrator one more per integrating channel: all structural, excluded.
TEST(SimulationTest, IntegralInnerLoopModesAreStructural) {
  for (const InnerLoop loop : {InnerLoop::kIntegral, InnerLoop::kPhaseLag}) {
    LinearSimulationConfig c;
    c.duration = 1;
    ControllerConfig k;
    k.lateral = {188.627, 42.933, 0.730};
    k.delay = 0.03;
    c.controller = k;
    c.actuator.model = ActuatorModel::kInertial;
    c.actuator.inner_loop = loop;
    const LinearSimulationCase sim(c);
    const StabilityReport with_integrator = sim.Stability(c.controller);
    EXPECT_EQ(with_integrator.structural_modes, 4) << static_cast<int>(loop);
    k.lateral.ki = 0;
    const StabilityReport without = sim.Stability(k);
    EXPECT_EQ(without.structural_modes, 2) << static_cast<int>(loop);
  }
}

}  // namespace
}  // namespace railstab
