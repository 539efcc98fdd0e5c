#include "solve/simulation_loop.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>

#include <fmt/format.h>

#include <Eigen/Dense>

#include "control/loop_clock.h"
#include "control/sampled_loop.h"
#include "core/errors.h"

namespace railstab {

namespace {

// Running mean and variance (Welford), variance with 1/n as eq. (11) prints.
struct MeanVariance {
  std::size_t n = 0;
  double mean = 0, m2 = 0;
  void Add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d * (x - mean);
  }
  double Statistic() const {  // mean + 3 std
    return n == 0 ? 0.0 : mean + 3 * std::sqrt(m2 / static_cast<double>(n));
  }
};

struct RmsMax {
  double sum_sq = 0, max_abs = 0;
  void Add(double x) {
    sum_sq += x * x;
    max_abs = std::max(max_abs, std::abs(x));
  }
};

// The bogie advanced by its exact discretisation: the fused step
// q_{k+1} = W [q; e_k; e_{k+1}; u_new; u_old], fixed size so that the
// product is unrolled (the optimisation's hot loop).
template <int N>
class LinearSampledPlant {
 public:
  using State = Eigen::Matrix<double, N, 1>;
  LinearSampledPlant(const DiscretePlant& d, const std::vector<double>& e1,
                     const std::vector<double>& e2)
      : e1_(e1), e2_(e2) {
    W_ << d.Phi, d.H0, d.H1, d.G_new, d.G_old;
  }
  Eigen::Vector2d Measure() const {
    return {q_(ContinuousPlant::kFrameLateral), q_(ContinuousPlant::kFrameYaw)};
  }
  void Advance(std::size_t k, const ActingCommands& u) {
    v_ << q_, e1_[k], e2_[k], e1_[k + 1], e2_[k + 1], u.newer, u.older;
    q_.noalias() = W_ * v_;
  }
  const State& state() const { return q_; }

 private:
  Eigen::Matrix<double, N, N + 8> W_;
  State q_ = State::Zero();
  Eigen::Matrix<double, N + 8, 1> v_;
  const std::vector<double>& e1_;
  const std::vector<double>& e2_;
};

// Runs the loop on the case's plant; `record(k, q, u_at_sample, u_computed)`.
template <int N, class Record>
std::size_t LoopOn(const LoopSetup& s, const RunControl* control, Record&& record,
                   std::function<void(std::size_t)> on_block) {
  LinearSampledPlant<N> plant(*s.discrete, *s.track1, *s.track2);
  std::optional<ControlPath> path;
  if (s.controller) path.emplace(*s.controller, s.sample_time, s.lever_arm);
  const DelaySplit& split = s.discrete->delay;
  OfflineClock clock(control, s.steps + 1, std::move(on_block));
  return RunSampledLoop(plant, path ? &*path : nullptr, clock, s.steps,
                        [&](std::size_t k, const LinearSampledPlant<N>& p, const LoopCommands& u) {
                          record(k, p.state(), u.acting.at_sample(split), u.computed);
                        });
}

template <class Record>
std::size_t Dispatch(const LoopSetup& s, const RunControl* control, Record&& record,
                     std::function<void(std::size_t)> on_block) {
  switch (s.plant->n) {
    case 12: return LoopOn<12>(s, control, record, std::move(on_block));
    case 16: return LoopOn<16>(s, control, record, std::move(on_block));
    case 18: return LoopOn<18>(s, control, record, std::move(on_block));
    default:
      throw NumericalError(fmt::format("no sampled loop for a plant of {} states", s.plant->n));
  }
}

const char* kStateNames[] = {"y_w1", "psi_w1", "y_w2", "psi_w2", "y_f", "psi_f"};
const char* kStateUnits[] = {"m", "rad", "m", "rad", "m", "rad"};

}  // namespace

LinearSimulationResult RunSimulationLoop(const LoopSetup& s, bool keep_series,
                                         const RunControl& control) {
  const ContinuousPlant& p = *s.plant;
  std::vector<std::string> names, units;
  for (int i = 0; i < 6; ++i) {
    names.emplace_back(kStateNames[i]);
    units.emplace_back(kStateUnits[i]);
  }
  for (const char* n : {"F_front", "F_rear", "F_cmd_front", "F_cmd_rear"}) {
    names.emplace_back(n);
    units.emplace_back("N");
  }
  for (const char* n : {"track_w1", "track_w2"}) {
    names.emplace_back(n);
    units.emplace_back("m");
  }
  if (p.inertial) {
    for (const char* n : {"z_front", "z_rear"}) {
      names.emplace_back(n);
      units.emplace_back("m");
    }
    for (const char* n : {"F_a_front", "F_a_rear"}) {
      names.emplace_back(n);
      units.emplace_back("N");
    }
  }
  const std::size_t channels = names.size();
  std::vector<RmsMax> stats(channels);
  MeanVariance yf, psif;
  LimitReport limits;
  RmsMax force;  // both actuators together
  std::size_t window = 0;

  LinearSimulationResult result;
  TimeSeries& series = result.series;
  if (keep_series) {
    series.columns.push_back("t");
    for (const auto& n : names) series.columns.push_back(n);
    series.values.assign(channels + 1, {});
    for (auto& col : series.values) col.reserve(s.steps + 1);
  }
  std::vector<double> row(channels);
  const std::size_t total = s.steps + 1;
  auto show_series = [&](std::size_t) {
    if (keep_series && control.on_series) control.on_series(series, total);
  };
  const std::size_t recorded = Dispatch(s, &control, [&](std::size_t k, const auto& q, const Eigen::Vector2d& u,
                            const Eigen::Vector2d& computed) {
    for (int i = 0; i < 6; ++i) row[i] = q(i);
    const Eigen::Vector2d ft = p.C_f * q + p.D_f * u;
    row[6] = ft(0);
    row[7] = ft(1);
    row[8] = computed(0);
    row[9] = computed(1);
    row[10] = (*s.track1)[k];
    row[11] = (*s.track2)[k];
    if (p.inertial) {
      const Eigen::Vector2d z = p.C_z * q;
      const Eigen::Vector2d fa = p.C_a * q + p.D_a * u;
      row[12] = z(0);
      row[13] = z(1);
      row[14] = fa(0);
      row[15] = fa(1);
      const double zmax = z.cwiseAbs().maxCoeff();
      const double famax = fa.cwiseAbs().maxCoeff();
      limits.max_stroke = std::max(limits.max_stroke, zmax);
      limits.max_coil_force = std::max(limits.max_coil_force, famax);
      if (zmax > s.actuator.stroke_limit) ++limits.stroke_exceedances;
      if (famax > s.actuator.coil_force_limit) ++limits.coil_force_exceedances;
    }
    if (keep_series) {
      series.values[0].push_back(static_cast<double>(k) * s.sample_time);
      for (std::size_t c = 0; c < channels; ++c) series.values[c + 1].push_back(row[c]);
    }
    if (k < s.settle_index) return;
    ++window;
    for (std::size_t c = 0; c < channels; ++c) stats[c].Add(row[c]);
    yf.Add(row[4]);
    psif.Add(row[5]);
    force.Add(ft(0));
    force.Add(ft(1));
  }, show_series);
  show_series(recorded);
  result.complete = recorded == total;
  if (result.complete) control.ReportProgress(1.0);

  LinearSimulationSummary& sum = result.summary;
  sum.samples = recorded;
  sum.y_s = yf.Statistic();
  sum.phi_s = psif.Statistic();
  const double n = static_cast<double>(std::max<std::size_t>(window, 1));
  for (std::size_t c = 0; c < channels; ++c) {
    sum.channels.push_back({names[c], units[c], std::sqrt(stats[c].sum_sq / n), stats[c].max_abs});
  }
  sum.actuator_force_rms = std::sqrt(force.sum_sq / (2 * n));
  sum.actuator_force_peak = force.max_abs;
  sum.limits = limits;
  return result;
}

std::array<double, 2> RunObjectiveLoop(const LoopSetup& s) {
  MeanVariance yf, psif;
  Dispatch(s, nullptr, [&](std::size_t k, const auto& q, const Eigen::Vector2d&,
                           const Eigen::Vector2d&) {
    if (k < s.settle_index) return;
    yf.Add(q(ContinuousPlant::kFrameLateral));
    psif.Add(q(ContinuousPlant::kFrameYaw));
  }, {});
  return {yf.Statistic(), psif.Statistic()};
}

}  // namespace railstab
