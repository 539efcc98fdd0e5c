// LinearAnalysisConfig at the door (every rejected field named), its speed
// and frequency grids, the result's rows, progress and cancellation.
#include "analysis/linear_analysis.h"

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"

namespace railstab {
namespace {

using ::testing::HasSubstr;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class Error>
std::string ErrorOf(const LinearAnalysisConfig& c) {
  try {
    c.Validate("linear_analysis");
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected a rejection";
  return {};
}

struct Rejection {
  std::function<void(LinearAnalysisConfig&)> change;
  std::string message;
};

TEST(LinearAnalysisConfigTest, DefaultsAreValid) {
  EXPECT_NO_THROW(LinearAnalysisConfig{}.Validate("linear_analysis"));
}

TEST(LinearAnalysisConfigTest, InvalidFieldsAreNamed) {
  const std::vector<Rejection> cases = {
      {[](auto& c) { c.bogie.frame_mass = -3; },
       "linear_analysis.bogie.frame_mass must be > 0, got -3"},
      {[](auto& c) { c.speed = 0; }, "linear_analysis.speed must be > 0, got 0"},
      {[](auto& c) { c.speed_min = -1; }, "linear_analysis.speed_min must be > 0, got -1"},
      {[](auto& c) { c.speed_max = kNaN; }, "linear_analysis.speed_max must be a finite number"},
      {[](auto& c) { c.speed_max = 50; },
       "linear_analysis.speed_max must be >= linear_analysis.speed_min"},
      {[](auto& c) { c.speed_step = 0; }, "linear_analysis.speed_step must be > 0, got 0"},
      {[](auto& c) { c.sample_time = 0; }, "linear_analysis.sample_time must be > 0, got 0"},
      {[](auto& c) { c.sample_time = 0.2; },
       "linear_analysis.sample_time must be in (0, 0.1] s, got 0.2"},
      {[](auto& c) { c.frequencies_hz = {1, -2}; },
       "linear_analysis.frequencies_hz[1] must be > 0, got -2"},
      {[](auto& c) { c.frequencies_hz = {kNaN}; },
       "linear_analysis.frequencies_hz[0] must be a finite number"},
      {[](auto& c) { c.frequency_min_hz = 0; },
       "linear_analysis.frequency_min_hz must be > 0, got 0"},
      {[](auto& c) { c.frequency_max_hz = INFINITY; },
       "linear_analysis.frequency_max_hz must be a finite number"},
      {[](auto& c) { c.frequency_max_hz = 0.1; },
       "linear_analysis.frequency_max_hz must be > linear_analysis.frequency_min_hz"},
      {[](auto& c) { c.frequency_points = 1; },
       "linear_analysis.frequency_points must be >= 2, got 1"},
      {[](auto& c) {
         c.actuator.model = ActuatorModel::kInertial;
         c.actuator.moving_mass = 0;
       },
       "linear_analysis.actuator.moving_mass must be > 0, got 0"},
      {[](auto& c) {
         c.controller = ControllerConfig{};
         c.controller->lateral.kp = kNaN;
       },
       "linear_analysis.controller.lateral.kp must be a finite number"},
      {[](auto& c) {
         c.controller = ControllerConfig{};
         c.controller->delay = -0.01;
       },
       "linear_analysis.controller.delay must be in [0, 10], got -0.01"},
  };
  for (const Rejection& r : cases) {
    LinearAnalysisConfig c;
    r.change(c);
    EXPECT_THAT(ErrorOf<InvalidArgument>(c), HasSubstr(r.message));
    EXPECT_THROW(AnalyseLinear(c), InvalidArgument) << r.message;
  }
}

TEST(LinearAnalysisConfigTest, LimitsAreResourceExhausted) {
  const std::vector<Rejection> cases = {
      {[](auto& c) { c.speed_step = 1e-3; },
       "linear_analysis.speed_min..linear_analysis.speed_max in steps of "
       "linear_analysis.speed_step (0.001 m/s) gives 69446 speeds; at most 2000"},
      {[](auto& c) { c.frequencies_hz.assign(10001, 1.0); },
       "linear_analysis.frequencies_hz has 10001 frequencies; at most 10000"},
      {[](auto& c) { c.frequency_points = 10001; },
       "linear_analysis.frequency_points is 10001; at most 10000"},
      {[](auto& c) {
         c.controller = ControllerConfig{};
         c.controller->delay = 0.3;
       },
       "linear_analysis.controller.delay (0.3 s) / linear_analysis.sample_time (0.001 s) puts "
       "300 commands in the delay line"},
  };
  for (const Rejection& r : cases) {
    LinearAnalysisConfig c;
    r.change(c);
    EXPECT_THAT(ErrorOf<ResourceExhausted>(c), HasSubstr(r.message));
  }
  LinearAnalysisConfig edge;  // exactly at the limits
  edge.speed_min = 10;
  edge.speed_step = 0.1;
  edge.speed_max = 10 + 1999 * 0.1;
  edge.frequency_points = 10000;
  edge.controller = ControllerConfig{};
  edge.controller->delay = 0.25;
  EXPECT_NO_THROW(edge.Validate("linear_analysis"));
  EXPECT_EQ(edge.Speeds().size(), 2000u);
}

TEST(LinearAnalysisConfigTest, SpeedGridIncludesBothEnds) {
  LinearAnalysisConfig c;  // 200..450 km/h in 10 km/h, not exact in binary
  const std::vector<double> v = c.Speeds();
  ASSERT_EQ(v.size(), 26u);
  EXPECT_EQ(v.front(), c.speed_min);
  EXPECT_EQ(v.back(), c.speed_max);
  EXPECT_NEAR(v[10], 300 / 3.6, 1e-12);

  c.speed_min = 50;
  c.speed_max = 61;
  c.speed_step = 5;
  EXPECT_EQ(c.Speeds(), (std::vector<double>{50, 55, 60, 61}));
  c.speed_max = 50;
  EXPECT_EQ(c.Speeds(), (std::vector<double>{50}));
}

TEST(LinearAnalysisConfigTest, FrequenciesAreListOrLogSpaced) {
  LinearAnalysisConfig c;
  c.frequency_min_hz = 0.1;
  c.frequency_max_hz = 10;
  c.frequency_points = 3;
  const std::vector<double> f = c.Frequencies();
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], 0.1);
  EXPECT_NEAR(f[1], 1.0, 1e-12);
  EXPECT_EQ(f[2], 10);
  c.frequencies_hz = {3, 1, 2};
  EXPECT_EQ(c.Frequencies(), (std::vector<double>{3, 1, 2}));
}

TEST(LinearAnalysisResultTest, RowsCoverGridAndPhaseIsInDegrees) {
  LinearAnalysisConfig c;
  c.speed_min = 80;
  c.speed_max = 100;
  c.speed_step = 10;
  c.frequency_points = 5;
  c.controller = ControllerConfig{};
  c.controller->lateral = {100, 0, 0};
  const LinearAnalysisResult r = AnalyseLinear(c);
  int passive = 0;
  for (const EigenvalueRow& e : r.eigenvalues) {
    if (e.system == "passive") ++passive;
    EXPECT_NEAR(e.frequency_hz, std::abs(e.s.imag()) / (2 * std::numbers::pi), 1e-12 * (1 + e.frequency_hz));
    EXPECT_NEAR(e.damping_ratio, -e.s.real() / std::abs(e.s), 1e-12);
  }
  EXPECT_EQ(passive, 3 * 12);
  EXPECT_EQ(r.frequency_response.size(), 5u * (2 + 4));

  FrequencyResponseRow row;
  row.value = {0, -2};
  EXPECT_DOUBLE_EQ(row.phase_deg(), -90);
  EXPECT_DOUBLE_EQ(row.magnitude(), 2);
}

TEST(LinearAnalysisResultTest, ReportsProgressAndHonoursCancel) {
  LinearAnalysisConfig c;
  c.controller = ControllerConfig{};
  c.controller->lateral = {188.627, 42.933, 0.730};
  std::vector<double> progress;
  RunControl control;
  control.on_progress = [&](double f) { progress.push_back(f); };
  AnalyseLinear(c, control);
  ASSERT_GT(progress.size(), 26u);
  for (std::size_t i = 1; i < progress.size(); ++i) EXPECT_GE(progress[i], progress[i - 1]);
  EXPECT_EQ(progress.back(), 1.0);

  std::atomic<bool> cancel{false};
  RunControl cancelling;
  cancelling.cancel = &cancel;
  cancelling.on_progress = [&](double f) {
    if (f > 0.3) cancel = true;
  };
  EXPECT_THROW(AnalyseLinear(c, cancelling), Cancelled);
}

}  // namespace
}  // namespace railstab
