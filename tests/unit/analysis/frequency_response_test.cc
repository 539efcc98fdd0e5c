// Frequency response from track alignment (docs/analysis.md). References: the
// second-order equations of motion solved here from M, C, K, E_d, E_v, B (not
// the state-space plant the analysis uses), and the steady state of a
// time-domain run on a tabulated sinusoidal track (references independent of the code under test).
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "analysis/linear_analysis.h"
#include "model/linear_bogie.h"
#include "solve/linear_simulation.h"

namespace railstab {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

ControllerConfig PaperController() {
  ControllerConfig c;
  c.lateral = {188.627, 42.933, 0.730};  // the paper's Table 1
  c.delay = 0.03;
  return c;
}

// value of `output` of `system` at frequency f, from the analysis' rows.
Complex Row(const LinearAnalysisResult& r, const std::string& system, const std::string& output,
            double f) {
  for (const FrequencyResponseRow& row : r.frequency_response) {
    if (row.system == system && row.output == output && row.frequency_hz == f) return row.value;
  }
  ADD_FAILURE() << "no row " << system << " " << output << " " << f;
  return {};
}

struct Response {
  Complex y_f, psi_f, f_front, f_rear;
};

// (-w^2 M + i w C + K) X = (E_d + i w E_v) [1, e^{-i w 2b/v}]^T + B F, with the
// actuator force F = Alloc diag(K_lat, K_yaw) e^{-i w tau} [-s_y y_f, -s_psi psi_f]
// when a controller is given: docs/model.md (error sign, allocation) with the PID's
// continuous limit K(s) = kp + ki/s + kd s/(T_f s + 1) (I: sum T e -> 1/s,
// D: (T_f D' + e - e_prev)/(T_f + T) -> s/(T_f s + 1) as T -> 0).
Response SecondOrderResponse(const LinearBogie& bogie, double f,
                             const ControllerConfig* controller) {
  const double w = 2 * kPi * f;
  const Complex iw(0, w);
  Eigen::Matrix<Complex, 6, 6> D =
      -w * w * bogie.M().cast<Complex>() + iw * bogie.C().cast<Complex>() +
      bogie.K().cast<Complex>();
  const Eigen::Vector2cd input(1.0, std::exp(-iw * bogie.TrailingLag()));
  const Eigen::Matrix<Complex, 6, 1> rhs =
      (bogie.E_d().cast<Complex>() + iw * bogie.E_v().cast<Complex>()) * input;
  Eigen::Matrix<Complex, 2, 6> gain = Eigen::Matrix<Complex, 2, 6>::Zero();  // F = gain X
  if (controller != nullptr) {
    const double lm = bogie.parameters().actuator_lever_arm;
    Eigen::Matrix2cd alloc;
    alloc << 0.5, 0.5 / lm, 0.5, -0.5 / lm;
    auto pid = [&](const PidGains& g) {
      return g.kp + g.ki / iw + g.kd * iw / (controller->derivative_filter_time * iw + 1.0);
    };
    const Complex delay = std::exp(-iw * controller->delay);
    Eigen::Matrix<Complex, 2, 6> error = Eigen::Matrix<Complex, 2, 6>::Zero();
    error(0, 4) = -controller->measurement_scale_y;
    error(1, 5) = -controller->measurement_scale_psi;
    const PidGains& yaw = controller->shared_gains ? controller->lateral : controller->yaw;
    gain = alloc * Eigen::Vector2cd(pid(controller->lateral), pid(yaw)).asDiagonal() * error *
           delay;
    D -= bogie.B().cast<Complex>() * gain;
  }
  const Eigen::Matrix<Complex, 6, 1> X = D.partialPivLu().solve(rhs);
  const Eigen::Vector2cd F = gain * X;
  return {X(4), X(5), F(0), F(1)};
}

void ExpectClose(Complex actual, Complex expected, double relative, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), relative * std::abs(expected))
      << what << ": " << actual << " vs " << expected;
}

TEST(FrequencyResponseTest, PassiveMatchesSecondOrderForm) {
  for (const InputModel model : {InputModel::kContact, InputModel::kPaper}) {
    for (const double v : {60.0, 100.0}) {
      LinearAnalysisConfig c;
      c.input_model = model;
      c.speed = v;
      c.speed_min = c.speed_max = v;
      c.frequencies_hz = {0.3, 2.0, 7.05, 15.0};
      const LinearAnalysisResult r = AnalyseLinear(c);
      EXPECT_EQ(r.frequency_response.size(), 2 * c.frequencies_hz.size());  // no force rows
      const LinearBogie bogie(c.bogie, v, model);
      for (const double f : c.frequencies_hz) {
        const Response ref = SecondOrderResponse(bogie, f, nullptr);
        ExpectClose(Row(r, "passive", "y_f", f), ref.y_f, 1e-9, "y_f");
        ExpectClose(Row(r, "passive", "psi_f", f), ref.psi_f, 1e-9, "psi_f");
      }
    }
  }
}

// Separate yaw gains and a derivative filter exercise every term of K(s).
TEST(FrequencyResponseTest, ControlledIdealMatchesSecondOrderForm) {
  LinearAnalysisConfig c;
  c.speed_min = c.speed_max = 100;
  c.controller = PaperController();
  c.controller->shared_gains = false;
  c.controller->yaw = {300, 10, 2};
  c.controller->derivative_filter_time = 0.002;
  c.controller->delay = 0.0175;
  c.frequencies_hz = {0.5, 3.0, 7.0, 12.0};
  const LinearAnalysisResult r = AnalyseLinear(c);
  const LinearBogie bogie(c.bogie, 100, c.input_model);
  for (const double f : c.frequencies_hz) {
    const Response ref = SecondOrderResponse(bogie, f, &*c.controller);
    ExpectClose(Row(r, "controlled", "y_f", f), ref.y_f, 1e-9, "y_f");
    ExpectClose(Row(r, "controlled", "psi_f", f), ref.psi_f, 1e-9, "psi_f");
    ExpectClose(Row(r, "controlled", "F_front", f), ref.f_front, 1e-9, "F_front");
    ExpectClose(Row(r, "controlled", "F_rear", f), ref.f_rear, 1e-9, "F_rear");
  }
}

TEST(FrequencyResponseTest, ZeroGainsEqualPassiveWithZeroForce) {
  LinearAnalysisConfig c;
  c.speed_min = c.speed_max = 100;
  c.controller = ControllerConfig{};
  c.frequencies_hz = {1.0, 7.0};
  const LinearAnalysisResult r = AnalyseLinear(c);
  for (const double f : c.frequencies_hz) {
    EXPECT_EQ(Row(r, "controlled", "y_f", f), Row(r, "passive", "y_f", f));
    EXPECT_EQ(Row(r, "controlled", "psi_f", f), Row(r, "passive", "psi_f", f));
    EXPECT_EQ(std::abs(Row(r, "controlled", "F_front", f)), 0.0);
  }
}

// ---- Steady-state sinusoidal track response --------------------------------

// Runs the linear simulation on y_t(s) = 1 mm * env(s) * sin(k s), k = 2 pi f / v,
// env a raised-cosine ramp over the first 3 s (so the lightly damped hunting
// mode is hardly excited), for 30 s, and returns the complex amplitude of
// each output over the leading wheelset's input e_1 (column track_w1),
// both from the same DFT at f over the last 10 s (a whole number of periods,
// so a constant offset drops out).
Response MeasureSteadyState(LinearSimulationConfig sim, double f) {
  constexpr double kRamp = 3, kWindow = 10, kSpacing = 0.05;
  sim.duration = 30;
  const double v = sim.speed, b = sim.bogie.half_wheelbase;
  const double k = 2 * kPi * f / v, ramp = v * kRamp, start = -b - 1;
  const int rows = static_cast<int>((v * sim.duration + 2 * b + 2) / kSpacing) + 1;
  sim.track.source = TrackConfig::Source::kTable;
  for (int i = 0; i < rows; ++i) {
    const double s = start + i * kSpacing;
    const double x = std::clamp((s + b) / ramp, 0.0, 1.0);
    sim.track.distance.push_back(s);
    sim.track.alignment.push_back(1e-3 * 0.5 * (1 - std::cos(kPi * x)) * std::sin(k * s));
  }
  const LinearSimulationResult r = LinearSimulationCase(sim).Run(true);
  EXPECT_TRUE(r.summary.stability.stable);
  const TimeSeries& ts = r.series;
  auto column = [&](const std::string& name) -> const std::vector<double>& {
    for (std::size_t c = 0; c < ts.columns.size(); ++c) {
      if (ts.columns[c] == name) return ts.values[c];
    }
    ADD_FAILURE() << "no column " << name;
    return ts.values[0];
  };
  const std::vector<double>& t = column("t");
  // A whole number of periods in the window, or the e^{-i w t} image leaks in.
  EXPECT_NEAR(f * kWindow, std::round(f * kWindow), 1e-9);
  const std::size_t n = static_cast<std::size_t>(std::llround(kWindow / sim.sample_time));
  auto amplitude = [&](const std::string& name) {
    const std::vector<double>& y = column(name);
    Complex sum = 0;
    for (std::size_t i = ts.rows() - n; i < ts.rows(); ++i) {
      sum += y[i] * std::exp(Complex(0, -2 * kPi * f * t[i]));
    }
    return sum;
  };
  const Complex e1 = amplitude("track_w1");
  return {amplitude("y_f") / e1, amplitude("psi_f") / e1, amplitude("F_front") / e1,
          amplitude("F_rear") / e1};
}

LinearAnalysisResult ResponseAt(const LinearSimulationConfig& sim, double f) {
  LinearAnalysisConfig c;
  c.bogie = sim.bogie;
  c.controller = sim.controller;
  c.actuator = sim.actuator;
  c.sample_time = sim.sample_time;
  c.speed = c.speed_min = c.speed_max = sim.speed;
  c.frequencies_hz = {f};
  return AnalyseLinear(c);
}

// The run sees the track as the first-order hold of its samples (docs/analysis.md
// conventions); the fundamental of a linearly interpolated sinusoid is the
// sinusoid times sinc^2(wT/2) ~ 1 - (wT)^2 / 12 (the triangle kernel's
// transform), while e_1 is measured from the exact samples.
double HoldFactor(double f, double T) {
  const double x = kPi * f * T;  // wT / 2
  return std::pow(std::sin(x) / x, 2);
}

// Passive: nothing else differs, the discretisation being exact for that
// input. So measured = H sinc^2(wT/2), up to what is left of the start-up
// transient after 20 s (the hunting mode decays at 0.6 1/s: e^-12) and
// round-off: 1e-5 relative. Without the hold factor the gap would be
// (wT)^2 / 12 = 1.6e-4 at 7 Hz, T = 1 ms, well inside the 0.5 % asked for.
// 7.06 Hz is the hunting resonance at 100 m/s, where the phase turns
// fastest; 7.0 Hz is on its flank.
TEST(FrequencyResponseTest, PassiveSteadyStateSinusoidMatches) {
  LinearSimulationConfig sim;
  for (const double f : {1.0, 2.0, 7.0}) {
    const Response measured = MeasureSteadyState(sim, f);
    const LinearAnalysisResult r = ResponseAt(sim, f);
    const double hold = HoldFactor(f, sim.sample_time);
    ExpectClose(measured.y_f, hold * Row(r, "passive", "y_f", f), 1e-5, "y_f");
    ExpectClose(measured.psi_f, hold * Row(r, "passive", "psi_f", f), 1e-5, "psi_f");
    ExpectClose(measured.y_f, Row(r, "passive", "y_f", f), 5e-3, "y_f within 0.5 %");
  }
}

// Controlled: the run uses the sampled PID (held output, backward-difference
// derivative, rectangle-rule integral); the analysis its continuous limit.
// Each of these shifts the controller's response by a phase of about wT/2
// (the hold delays by T/2, the difference by T/2, the integral advances by
// T/2), so the effective K differs from K(iw) by a relative |delta| <~ wT.
// For a loop H_c = H_p / (1 - L) a change delta in L moves H_c by about
// (H_c - H_p) delta H_c / H_p: the error scales with what control changes,
// not with H_c. Tolerance: 2 wT |H_c - H_p| (factor 2 for the two coupled
// channels) plus the track's hold, 2 (wT)^2 / 12, and the passive 1e-5 floor;
// forces are control alone: 2 wT |F| plus the same. The check must also be
// able to fail: the controller's effect on psi_f has to exceed the tolerance
// many times over.
void ExpectControlledSteadyState(const LinearSimulationConfig& sim, double f) {
  const Response measured = MeasureSteadyState(sim, f);
  const LinearAnalysisResult r = ResponseAt(sim, f);
  const double wT = 2 * kPi * f * sim.sample_time;
  const double floor = wT * wT / 6 + 1e-5;
  for (const char* output : {"y_f", "psi_f"}) {
    const Complex hc = Row(r, "controlled", output, f);
    const Complex hp = Row(r, "passive", output, f);
    const Complex got = std::string(output) == "y_f" ? measured.y_f : measured.psi_f;
    const double tolerance = 2 * wT * std::abs(hc - hp) + floor * std::abs(hc);
    EXPECT_LE(std::abs(got - hc), tolerance) << output << " at " << f << " Hz: " << got
                                             << " vs " << hc << " (passive " << hp << ")";
    if (std::string(output) == "psi_f") {
      EXPECT_GT(std::abs(hc - hp), 5 * tolerance);
    }
  }
  for (const char* output : {"F_front", "F_rear"}) {
    const Complex fc = Row(r, "controlled", output, f);
    const Complex got = std::string(output) == "F_front" ? measured.f_front : measured.f_rear;
    EXPECT_LE(std::abs(got - fc), (2 * wT + floor) * std::abs(fc))
        << output << " at " << f << " Hz: " << got << " vs " << fc;
  }
}

TEST(FrequencyResponseTest, ControlledIdealSteadyStateSinusoidMatches) {
  LinearSimulationConfig sim;
  sim.controller = PaperController();
  for (const double f : {1.0, 2.0, 7.0}) ExpectControlledSteadyState(sim, f);
}

TEST(FrequencyResponseTest, ControlledInertialSteadyStateSinusoidMatches) {
  LinearSimulationConfig sim;
  sim.controller = PaperController();
  sim.actuator.model = ActuatorModel::kInertial;
  for (const double f : {1.0, 2.0}) ExpectControlledSteadyState(sim, f);
}

// The sampled loop converges to the continuous one at first order in T: four
// times shorter samples should cut the gap about four times (at least 2.5).
TEST(FrequencyResponseTest, SampledLoopConvergesToContinuousResponse) {
  const double f = 2;
  double gap[2];
  for (int i = 0; i < 2; ++i) {
    LinearSimulationConfig sim;
    sim.controller = PaperController();
    sim.sample_time = i == 0 ? 1e-3 : 0.25e-3;
    const Response measured = MeasureSteadyState(sim, f);
    gap[i] = std::abs(measured.f_front - Row(ResponseAt(sim, f), "controlled", "F_front", f));
  }
  EXPECT_GT(gap[0], 2.5 * gap[1]) << gap[0] << " vs " << gap[1];
}

}  // namespace
}  // namespace railstab
