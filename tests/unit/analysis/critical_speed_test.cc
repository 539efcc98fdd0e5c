// Linear critical speed and the controlled (sampled-data) eigenvalues.
// References: the presets' critical speeds stated in docs/deviations.md (an
// independent computation), eigenvalues the test computes itself
// from LinearBogie::StateMatrix, and the exact map z = e^{sT} of a loop whose
// controller does nothing.
#include "analysis/critical_speed.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "analysis/linear_analysis.h"
#include "model/linear_bogie.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"

namespace railstab {
namespace {

double MaxRealPart(const BogieParameters& p, double v) {
  const LinearBogie bogie(p, v, InputModel::kContact);
  const Eigen::MatrixXd A = bogie.StateMatrix();
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

ControllerConfig PaperController(double delay) {
  ControllerConfig c;
  c.lateral = {188.627, 42.933, 0.730};  // the paper's Table 1
  c.delay = delay;
  return c;
}

bool HasNote(const LinearAnalysisResult& r, const std::string& text) {
  return std::any_of(r.notes.begin(), r.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

// The search itself on a known threshold: the answer is the upper end of a
// bracket at most 0.1 wide around it.
TEST(CriticalSpeedSearchTest, BisectsToToleranceAndReportsUpperEnd) {
  const double threshold = 4.2371;
  std::vector<double> grid;
  std::vector<bool> unstable;
  for (int i = 0; i <= 10; ++i) {
    grid.push_back(i);
    unstable.push_back(i > threshold);
  }
  const CriticalSpeed c = SearchCriticalSpeed(
      grid, unstable, [&](double v) { return v > threshold; }, 0.1, RunControl{});
  ASSERT_TRUE(c.speed.has_value());
  EXPECT_GT(*c.speed, threshold);
  EXPECT_LE(*c.speed - 0.1, threshold);
  EXPECT_FALSE(c.unstable_at_start);
  EXPECT_EQ(c.bisection_steps, 4);  // 1 -> 0.5 -> 0.25 -> 0.125 -> 0.0625

  const std::vector<bool> stable(grid.size(), false);
  EXPECT_FALSE(SearchCriticalSpeed(grid, stable, [](double) { return false; }, 0.1, {})
                   .speed.has_value());
}

// Spec §7: with f11 = f22 = 2e7 N the passive critical speed is about
// 372 km/h; with the Hertz-Kalker coefficients at 70 kN about 262 km/h. The
// stated figures carry three digits, so 1 % is their resolution. The
// bisection must land within 0.1 m/s above the true crossing, checked on
// eigenvalues computed here.
TEST(CriticalSpeedTest, PassivePresetsMatchSpecAndBracketTheCrossing) {
  struct Case {
    BogieParameters bogie;
    double spec_kmh;
  };
  for (const Case& k : {Case{BogieParameters::Paper(), 372}, Case{BogieParameters::Kalker70kN(), 262}}) {
    LinearAnalysisConfig c;
    c.bogie = k.bogie;
    const LinearAnalysisResult r = AnalyseLinear(c);
    ASSERT_TRUE(r.critical_speed_passive.has_value()) << k.spec_kmh;
    const double vc = *r.critical_speed_passive;
    EXPECT_NEAR(vc, k.spec_kmh / 3.6, 0.01 * k.spec_kmh / 3.6);
    EXPECT_GT(MaxRealPart(k.bogie, vc), 0);
    EXPECT_LT(MaxRealPart(k.bogie, vc - 0.1), 0);
    EXPECT_FALSE(r.critical_speed_controlled.has_value());  // no controller
  }
}

// Spec §7: the paper preset at 360 km/h is lightly damped, "least damping
// ratio about 1.4 %" (two digits: +-0.05 %).
TEST(CriticalSpeedTest, PaperPresetLeastDampingAt360Kmh) {
  LinearAnalysisConfig c;
  c.speed = 100;
  c.speed_min = c.speed_max = 100;
  EXPECT_NEAR(AnalyseLinear(c).least_damping_passive, 0.014, 0.0005);
}

TEST(CriticalSpeedTest, StableRangeGivesNoneAndUnstableStartIsNoted) {
  LinearAnalysisConfig c;
  c.speed_min = 50;
  c.speed_max = 90;
  const LinearAnalysisResult stable = AnalyseLinear(c);
  EXPECT_FALSE(stable.critical_speed_passive.has_value());
  EXPECT_TRUE(stable.notes.empty());

  c.bogie = BogieParameters::Kalker70kN();  // unstable above ~72.7 m/s
  c.speed_min = 80;
  c.speed_max = 120;
  const LinearAnalysisResult start = AnalyseLinear(c);
  ASSERT_TRUE(start.critical_speed_passive.has_value());
  EXPECT_EQ(*start.critical_speed_passive, 80);
  EXPECT_TRUE(HasNote(start, "passive bogie already unstable at speed_min"));
}

// With zero gains, IDEAL actuators and no delay the sampled-data loop is the
// bare bogie sampled at T, whose eigenvalues are exactly z = e^{sT}; so
// s = ln(z)/T must give back the continuous eigenvalues (all |Im s| here are
// far below pi/T, no aliasing), and the critical speeds agree to the search
// resolution.
TEST(CriticalSpeedTest, ZeroGainLoopMapsBackToPassiveEigenvalues) {
  LinearAnalysisConfig c;
  c.controller = ControllerConfig{};
  c.controller->delay = 0;
  c.speed_min = 90;
  c.speed_max = 110;
  c.speed_step = 10;
  const LinearAnalysisResult r = AnalyseLinear(c);
  std::vector<std::complex<double>> passive_at_100, controlled_at_100;
  for (const EigenvalueRow& row : r.eigenvalues) {
    if (std::abs(row.speed - 100) > 1e-12) continue;
    EXPECT_FALSE(row.structural);
    (row.system == "passive" ? passive_at_100 : controlled_at_100).push_back(row.s);
  }
  const Eigen::VectorXcd reference =
      Eigen::EigenSolver<Eigen::MatrixXd>(
          Eigen::MatrixXd(LinearBogie(c.bogie, 100, InputModel::kContact).StateMatrix()), false)
          .eigenvalues();
  ASSERT_EQ(controlled_at_100.size(), 12u);
  ASSERT_EQ(passive_at_100.size(), 12u);
  for (const auto& s : reference) {
    auto near = [&](const std::complex<double>& x) {
      return std::abs(x - s) < 1e-6 * (1 + std::abs(s));
    };
    EXPECT_TRUE(std::any_of(controlled_at_100.begin(), controlled_at_100.end(), near)) << s;
    EXPECT_TRUE(std::any_of(passive_at_100.begin(), passive_at_100.end(), near)) << s;
  }
  ASSERT_TRUE(r.critical_speed_passive && r.critical_speed_controlled);
  EXPECT_NEAR(*r.critical_speed_controlled, *r.critical_speed_passive, 0.1);
}

// A delay with nothing to delay leaves 2 x 30 delay-line states at z = 0:
// left out of the rows (no finite s) and said so; the rest is unchanged.
TEST(CriticalSpeedTest, DelayLineZerosAreLeftOutAndNoted) {
  LinearAnalysisConfig c;
  c.controller = ControllerConfig{};
  c.controller->delay = 0.03;
  c.speed_min = c.speed_max = 100;
  const LinearAnalysisResult r = AnalyseLinear(c);
  const auto controlled = std::count_if(r.eigenvalues.begin(), r.eigenvalues.end(),
                                        [](const EigenvalueRow& e) { return e.system == "controlled"; });
  EXPECT_EQ(controlled, 12);
  EXPECT_TRUE(HasNote(r, "60 controlled eigenvalue(s) with |z| < 1e-12"));
}

// INERTIAL actuators pass no steady force, so each PID integrator forms a mode
// at z = 1 the bogie never feels (docs/analysis.md): listed as structural, excluded
// from the verdict, so 100 m/s (stable with IDEAL actuators) stays stable.
TEST(CriticalSpeedTest, StructuralModesAreFlaggedAndExcluded) {
  LinearAnalysisConfig c;
  c.controller = PaperController(0.03);
  c.actuator.model = ActuatorModel::kInertial;
  c.speed_min = c.speed_max = 100;
  const LinearAnalysisResult r = AnalyseLinear(c);
  int structural = 0;
  for (const EigenvalueRow& row : r.eigenvalues) {
    if (!row.structural) continue;
    ++structural;
    EXPECT_EQ(row.system, "controlled");
    EXPECT_LT(std::abs(row.s), 1e-6 / c.sample_time * 1.01);  // |z - 1| < 1e-6
  }
  EXPECT_EQ(structural, 2);  // shared gains: both channels integrate
  EXPECT_FALSE(r.critical_speed_controlled.has_value());
  EXPECT_TRUE(HasNote(r, "structural mode(s)"));
}

// The controlled critical speed of the paper's gains at 30 ms delay lies
// within 0.1 m/s above the crossing of the sampled loop's spectral radius,
// judged here on the loop built from the solve/ building blocks.
TEST(CriticalSpeedTest, ControlledCrossingIsBracketed) {
  LinearAnalysisConfig c;
  c.controller = PaperController(0.03);
  const LinearAnalysisResult r = AnalyseLinear(c);
  ASSERT_TRUE(r.critical_speed_controlled.has_value());
  const double vc = *r.critical_speed_controlled;
  auto radius_at = [&](double v) {
    const ContinuousPlant plant = MakePlant(LinearBogie(c.bogie, v, c.input_model), c.actuator);
    const DiscretePlant d = Discretise(plant, c.sample_time, c.controller->delay);
    const ClosedLoop loop = MakeClosedLoop(plant, d, *c.controller, c.bogie.actuator_lever_arm);
    return JudgeStability(loop.A, 0).spectral_radius;
  };
  EXPECT_GE(radius_at(vc), 1.0);
  EXPECT_LT(radius_at(vc - 0.1), 1.0);
  EXPECT_GT(vc, c.speed_min);
}

}  // namespace
}  // namespace railstab
