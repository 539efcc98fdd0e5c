#include "optimise/candidate_evaluator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "model/linear_bogie.h"
#include "solve/continuous_plant.h"
#include "solve/linear_simulation.h"
#include "solve/sampled_data.h"

namespace railstab {

namespace {

LinearSimulationConfig WithSeed(LinearSimulationConfig c, std::uint64_t seed) {
  c.track.spectrum.seed = seed;
  return c;
}

void Accumulate(const std::array<double, 2>& f, std::array<double, 2>& sum,
                std::array<double, 2>& worst) {
  for (int j = 0; j < 2; ++j) {
    sum[j] += f[j];
    // A NaN propagates: never the better of a comparison.
    worst[j] = std::isnan(f[j]) || std::isnan(worst[j]) ? NAN : std::max(worst[j], f[j]);
  }
}

}  // namespace

double ConstraintViolation(int unstable_poles, int margin_roots, double actuator_excess) {
  if (unstable_poles > 0) return 1e6 * unstable_poles;
  if (margin_roots > 0) return 1e3 * margin_roots;
  return std::min(actuator_excess, 999.0);
}

struct CandidateEvaluator::Parts {
  OptimisationConfig config;
  ControllerConfig base;
  LinearBogie bogie;
  ContinuousPlant plant;
  DiscretePlant discrete;
  ScreenRegion region;
  StabilityScreen screen;
  std::optional<StabilityScreen> margin_screen;
  // One case per training seed (TIME_DOMAIN).
  std::vector<std::unique_ptr<LinearSimulationCase>> simulations;
  std::optional<SpectralObjectives> spectral;

  explicit Parts(const OptimisationConfig& c)
      : config(c),
        base(*c.case_config.controller),
        bogie(c.case_config.bogie, c.case_config.speed, c.case_config.input_model,
              "optimisation.case.bogie"),
        plant(MakePlant(bogie, c.case_config.actuator)),
        discrete(Discretise(plant, c.case_config.sample_time, base.delay)),
        region{c.min_damping_ratio, c.max_spectral_radius},
        screen(plant, discrete, base, c.case_config.bogie.actuator_lever_arm) {
    if (c.separate_gains) base.shared_gains = false;
    if (c.has_margin()) {
      margin_screen.emplace(plant, discrete, base, c.case_config.bogie.actuator_lever_arm, region);
    }
    if (c.objective_mode == ObjectiveMode::kTimeDomain) {
      if (c.training_seeds.empty()) {
        simulations.push_back(std::make_unique<LinearSimulationCase>(c.case_config));
      } else {
        for (const std::uint64_t seed : c.training_seeds) {
          simulations.push_back(
              std::make_unique<LinearSimulationCase>(WithSeed(c.case_config, seed)));
        }
      }
    } else {
      const SpectralIrregularityConfig& t = c.case_config.track.spectrum;
      spectral.emplace(discrete, base, c.case_config.bogie.actuator_lever_arm, c.case_config.speed,
                       c.case_config.bogie.half_wheelbase,
                       SpectralBand{t.spectrum, t.min_wavelength, t.max_wavelength,
                                    t.amplitude_scale});
    }
  }

  double lever_arm() const { return config.case_config.bogie.actuator_lever_arm; }

  // Combines per-seed objectives: the mean, or the worst of each.
  std::array<double, 2> Combine(std::array<double, 2> sum, std::array<double, 2> worst,
                                std::size_t n) const {
    if (config.aggregate == RobustAggregate::kWorst) return worst;
    return {sum[0] / static_cast<double>(n), sum[1] / static_cast<double>(n)};
  }
};

CandidateEvaluator::CandidateEvaluator(const OptimisationConfig& config)
    : parts_(std::make_unique<Parts>(config)) {}

CandidateEvaluator::~CandidateEvaluator() = default;

const StabilityScreen& CandidateEvaluator::screen() const { return parts_->screen; }
const ScreenRegion& CandidateEvaluator::region() const { return parts_->region; }

ControllerConfig CandidateEvaluator::Controller(const Decision& x) const {
  ControllerConfig c = parts_->base;
  c.lateral = {x[0], x[1], x[2]};
  if (parts_->config.separate_gains) c.yaw = {x[3], x[4], x[5]};
  return c;
}

std::array<double, 2> CandidateEvaluator::Objectives(const Decision& x) const {
  const ControllerConfig c = Controller(x);
  if (parts_->spectral) return parts_->spectral->Evaluate(c.lateral, c.yaw_gains());
  // Through the batched kernel (a batch of one), as Evaluate: the same bits.
  std::array<double, 2> sum{0, 0}, worst{0, 0}, f{0, 0};
  for (const auto& sim : parts_->simulations) {
    sim->ObjectivesBatch(std::span<const ControllerConfig>(&c, 1),
                         std::span<std::array<double, 2>>(&f, 1));
    Accumulate(f, sum, worst);
  }
  return parts_->Combine(sum, worst, parts_->simulations.size());
}

ExactVerdict CandidateEvaluator::Exact(const Decision& x) const {
  return ExactStability(parts_->plant, parts_->discrete, Controller(x), parts_->lever_arm(),
                        parts_->region);
}

bool CandidateEvaluator::ExactlyFeasible(const ExactVerdict& v) const {
  return v.stable && (!parts_->config.has_margin() || v.outside_region == 0);
}

Evaluation CandidateEvaluator::Evaluate(const Decision& x) const {
  Evaluation e;
  EvaluateBatch(std::span<const Decision>(&x, 1), std::span<Evaluation>(&e, 1));
  return e;
}

void CandidateEvaluator::EvaluateBatch(std::span<const Decision> xs,
                                       std::span<Evaluation> out) const {
  if (xs.size() != out.size()) {
    throw std::invalid_argument("CandidateEvaluator::EvaluateBatch: one output per decision");
  }
  const Parts& p = *parts_;
  // 1. The stability and margin screens, each over the whole batch
  // (StabilityScreen::CheckBatch: Check's verdicts), exact where they cannot
  // decide.
  const std::size_t n = xs.size();
  std::vector<ControllerConfig> cs(n);
  std::vector<PidGains> lat(n), yaw(n);
  for (std::size_t i = 0; i < n; ++i) {
    cs[i] = Controller(xs[i]);
    lat[i] = cs[i].lateral;
    yaw[i] = cs[i].yaw_gains();
    out[i] = Evaluation{};
  }
  std::vector<std::optional<ExactVerdict>> exact(n);
  auto exact_verdict = [&](std::size_t i) -> const ExactVerdict& {
    if (!exact[i]) exact[i] = Exact(xs[i]);
    out[i].exact = true;
    return *exact[i];
  };
  std::vector<ScreenVerdict> v(n);
  p.screen.CheckBatch(lat, yaw, v);
  std::vector<std::size_t> stable;  // candidates with no unstable pole
  for (std::size_t i = 0; i < n; ++i) {
    Evaluation& e = out[i];
    e.unstable_poles = v[i].decided ? v[i].unstable_poles : exact_verdict(i).unstable_poles;
    if (e.unstable_poles > 0) {
      e.violation = ConstraintViolation(e.unstable_poles, 0, 0);
      continue;
    }
    stable.push_back(i);
  }
  std::vector<ControllerConfig> run;
  std::vector<std::size_t> where;
  if (p.margin_screen) {
    std::vector<PidGains> mlat, myaw;
    for (const std::size_t i : stable) {
      mlat.push_back(lat[i]);
      myaw.push_back(yaw[i]);
    }
    std::vector<ScreenVerdict> m(stable.size());
    p.margin_screen->CheckBatch(mlat, myaw, m);
    for (std::size_t k = 0; k < stable.size(); ++k) {
      const std::size_t i = stable[k];
      Evaluation& e = out[i];
      e.margin_roots = m[k].decided ? m[k].unstable_poles : exact_verdict(i).outside_region;
      if (e.margin_roots > 0) {
        e.violation = ConstraintViolation(0, e.margin_roots, 0);
        continue;
      }
      run.push_back(cs[i]);
      where.push_back(i);
    }
  } else {
    for (const std::size_t i : stable) {
      run.push_back(cs[i]);
      where.push_back(i);
    }
  }
  // 2. The objectives of those that passed.
  if (p.spectral) {
    for (std::size_t k = 0; k < run.size(); ++k) {
      out[where[k]].objectives = p.spectral->Evaluate(run[k].lateral, run[k].yaw_gains());
    }
  } else if (!p.config.has_actuator_constraints()) {
    std::vector<std::array<double, 2>> sum(run.size(), {0, 0}), worst(run.size(), {0, 0});
    std::vector<std::array<double, 2>> f(run.size());
    for (const auto& sim : p.simulations) {
      if (run.empty()) break;
      sim->ObjectivesBatch(run, f);
      for (std::size_t k = 0; k < run.size(); ++k) Accumulate(f[k], sum[k], worst[k]);
    }
    for (std::size_t k = 0; k < run.size(); ++k) {
      out[where[k]].objectives = p.Combine(sum[k], worst[k], p.simulations.size());
    }
  } else {
    // Peaks need the full loop (one candidate at a time).
    for (std::size_t k = 0; k < run.size(); ++k) {
      Evaluation& e = out[where[k]];
      std::array<double, 2> sum{0, 0}, worst{0, 0};
      for (const auto& sim : p.simulations) {
        const LinearSimulationSummary s = sim->Summarise(run[k]);
        Accumulate({s.y_s, s.phi_s}, sum, worst);
        e.max_stroke = std::max(e.max_stroke, s.limits.max_stroke);
        e.max_coil_force = std::max(e.max_coil_force, s.limits.max_coil_force);
      }
      e.objectives = p.Combine(sum, worst, p.simulations.size());
    }
  }
  // 3. Non-finite objectives count as unstable; then the actuator limits.
  for (const std::size_t i : where) {
    Evaluation& e = out[i];
    if (!std::isfinite(e.objectives[0]) || !std::isfinite(e.objectives[1])) {
      e.unstable_poles = std::max(e.unstable_poles, 1);
      e.violation = ConstraintViolation(e.unstable_poles, 0, 0);
      continue;
    }
    double excess = 0;
    if (p.config.max_stroke) excess += std::max(0.0, e.max_stroke / *p.config.max_stroke - 1);
    if (p.config.max_coil_force) {
      excess += std::max(0.0, e.max_coil_force / *p.config.max_coil_force - 1);
    }
    if (excess > 0 || !std::isfinite(excess)) {
      e.violation = std::isfinite(excess) ? ConstraintViolation(0, 0, excess) : 999.0;
      if (e.violation <= 0) e.violation = 1e-12;  // an excess too small to print still counts
      continue;
    }
    e.feasible = true;
  }
}

std::vector<SeedRun> RunOnSeeds(const OptimisationConfig& config, const ControllerConfig& design,
                                const std::vector<std::uint64_t>& seeds) {
  std::vector<SeedRun> out;
  for (const std::uint64_t seed : seeds) {
    const LinearSimulationCase sim(WithSeed(config.case_config, seed));
    const LinearSimulationSummary s = sim.Summarise(design);
    out.push_back({seed, s.y_s, s.phi_s, s.limits.max_stroke, s.limits.max_coil_force,
                   s.actuator_force_rms});
  }
  return out;
}

}  // namespace railstab
