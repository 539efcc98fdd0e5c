#include "solve/simulation_loop.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "control/pid_channel.h"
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

// The commands of the PID (allocated to the actuators) and the delay line.
class CommandPath {
 public:
  explicit CommandPath(const LoopSetup& s)
      : delay_(s.discrete->delay.whole),
        ring_(static_cast<std::size_t>(delay_) + 2, Eigen::Vector2d::Zero()) {
    if (s.controller) {
      const auto& c = *s.controller;
      lateral_.emplace(c.lateral, s.sample_time, c.derivative_filter_time);
      yaw_.emplace(c.yaw_gains(), s.sample_time, c.derivative_filter_time);
      scale_y_ = c.measurement_scale_y;
      scale_psi_ = c.measurement_scale_psi;
      alloc_ = AllocationMatrix(s.lever_arm);
    }
  }

  struct Commands {
    Eigen::Vector2d computed;  // u_k, from the frame at t_k
    Eigen::Vector2d newer;     // u_{k-d}
    Eigen::Vector2d older;     // u_{k-d-1}
  };

  template <class Vec>
  Commands Step(std::size_t k, const Vec& q) {
    if (!lateral_) return {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    const double out_lat = lateral_->Update(-scale_y_ * q(ContinuousPlant::kFrameLateral));
    const double out_yaw = yaw_->Update(-scale_psi_ * q(ContinuousPlant::kFrameYaw));
    const std::size_t size = ring_.size();
    ring_[k % size] = alloc_ * Eigen::Vector2d(out_lat, out_yaw);
    auto at = [&](std::size_t lag) -> Eigen::Vector2d {
      return k >= lag ? ring_[(k - lag) % size] : Eigen::Vector2d::Zero();
    };
    return {ring_[k % size], at(delay_), at(delay_ + 1)};
  }

 private:
  std::size_t delay_;
  std::vector<Eigen::Vector2d> ring_;
  std::optional<PidChannel> lateral_, yaw_;
  double scale_y_ = 0, scale_psi_ = 0;
  Eigen::Matrix2d alloc_ = Eigen::Matrix2d::Zero();
};

// The fused step q_{k+1} = W [q; e_k; e_{k+1}; u_new; u_old], fixed size so
// the product is unrolled (the optimisation's hot loop).
template <int N>
struct Stepper {
  using State = Eigen::Matrix<double, N, 1>;
  using Input = Eigen::Matrix<double, N + 8, 1>;
  Eigen::Matrix<double, N, N + 8> W;

  explicit Stepper(const DiscretePlant& d) {
    W << d.Phi, d.H0, d.H1, d.G_new, d.G_old;
  }
};

// Returns the number of samples recorded: all N + 1, or fewer when a stop
// was requested. `checkpoint` runs every 4096 samples.
template <int N, class Record, class Checkpoint>
std::size_t Loop(const LoopSetup& s, const RunControl* control, Record&& record,
                 Checkpoint&& checkpoint) {
  const Stepper<N> stepper(*s.discrete);
  CommandPath commands(s);
  typename Stepper<N>::State q = Stepper<N>::State::Zero();
  typename Stepper<N>::Input v;
  const bool split = s.discrete->split();
  const auto& e1 = *s.track1;
  const auto& e2 = *s.track2;
  for (std::size_t k = 0; k <= s.steps; ++k) {
    const auto u = commands.Step(k, q);
    // The command acting just after t_k: the older one while the split
    // interval's first part runs.
    record(k, q, split ? u.older : u.newer, u.computed);
    if (k == s.steps) break;
    if (control != nullptr && (k & 4095) == 4095) {
      checkpoint(k + 1);
      if (control->CancelRequested()) return k + 1;
      control->ReportProgress(static_cast<double>(k + 1) / static_cast<double>(s.steps + 1));
    }
    v << q, e1[k], e2[k], e1[k + 1], e2[k + 1], u.newer, u.older;
    q.noalias() = stepper.W * v;
  }
  return s.steps + 1;
}

template <class Record, class Checkpoint>
std::size_t Dispatch(const LoopSetup& s, const RunControl* control, Record&& record,
                     Checkpoint&& checkpoint) {
  if (s.plant->n == 12) return Loop<12>(s, control, record, checkpoint);
  return Loop<16>(s, control, record, checkpoint);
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
  }, [](std::size_t) {});
  return {yf.Statistic(), psif.Statistic()};
}

}  // namespace railstab
