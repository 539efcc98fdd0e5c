#include "optimise/candidate_evaluator.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "model/linear_bogie.h"
#include "optimise/exact_stability.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"

namespace railstab {

struct CandidateEvaluator::Parts {
  OptimisationConfig config;
  ControllerConfig base;
  LinearBogie bogie;
  ContinuousPlant plant;
  DiscretePlant discrete;
  StabilityScreen screen;
  std::optional<LinearSimulationCase> simulation;
  std::optional<SpectralObjectives> spectral;

  explicit Parts(const OptimisationConfig& c)
      : config(c),
        base(*c.case_config.controller),
        bogie(c.case_config.bogie, c.case_config.speed, c.case_config.input_model,
              "optimisation.case.bogie"),
        plant(MakePlant(bogie, c.case_config.actuator)),
        discrete(Discretise(plant, c.case_config.sample_time, base.delay)),
        screen(plant, discrete, base, c.case_config.bogie.actuator_lever_arm) {
    if (c.objective_mode == ObjectiveMode::kTimeDomain) {
      simulation.emplace(c.case_config);
    } else {
      const SpectralIrregularityConfig& t = c.case_config.track.spectrum;
      spectral.emplace(discrete, base, c.case_config.bogie.actuator_lever_arm, c.case_config.speed,
                       c.case_config.bogie.half_wheelbase,
                       SpectralBand{t.spectrum, t.min_wavelength, t.max_wavelength,
                                    t.amplitude_scale});
    }
  }
};

CandidateEvaluator::CandidateEvaluator(const OptimisationConfig& config)
    : parts_(std::make_unique<Parts>(config)) {}

CandidateEvaluator::~CandidateEvaluator() = default;

const StabilityScreen& CandidateEvaluator::screen() const { return parts_->screen; }

ControllerConfig CandidateEvaluator::Controller(const Decision& x) const {
  ControllerConfig c = parts_->base;
  c.lateral = {x[0], x[1], x[2]};
  return c;
}

std::array<double, 2> CandidateEvaluator::Objectives(const Decision& x) const {
  const ControllerConfig c = Controller(x);
  if (parts_->spectral) return parts_->spectral->Evaluate(c.lateral, c.yaw_gains());
  // Through the batched kernel (a batch of one), so that Evaluate and
  // EvaluateBatch give the same bits (lanes never mix).
  std::array<double, 2> f;
  parts_->simulation->ObjectivesBatch(std::span<const ControllerConfig>(&c, 1),
                                      std::span<std::array<double, 2>>(&f, 1));
  return f;
}

bool CandidateEvaluator::ExactlyStable(const Decision& x) const {
  return ExactStability(parts_->plant, parts_->discrete, Controller(x),
                        parts_->config.case_config.bogie.actuator_lever_arm)
      .stable;
}

Evaluation CandidateEvaluator::Evaluate(const Decision& x) const {
  const ControllerConfig c = Controller(x);
  Evaluation e;
  const ScreenVerdict v = parts_->screen.Check(c.lateral, c.yaw_gains());
  if (v.decided) {
    e.feasible = v.stable;
    e.unstable_poles = v.unstable_poles;
  } else {
    const ExactVerdict exact = ExactStability(parts_->plant, parts_->discrete, c,
                                              parts_->config.case_config.bogie.actuator_lever_arm);
    e.exact = true;
    e.feasible = exact.stable;
    e.unstable_poles = exact.unstable_poles;
  }
  if (!e.feasible) return e;
  e.objectives = Objectives(x);
  if (!std::isfinite(e.objectives[0]) || !std::isfinite(e.objectives[1])) {
    e.feasible = false;
    e.unstable_poles = std::max(e.unstable_poles, 1);
  }
  return e;
}

// The screen step is Evaluate's; the objectives of the time-domain mode's
// feasible candidates are computed together.
void CandidateEvaluator::EvaluateBatch(std::span<const Decision> xs,
                                       std::span<Evaluation> out) const {
  if (xs.size() != out.size()) {
    throw std::invalid_argument("CandidateEvaluator::EvaluateBatch: one output per decision");
  }
  std::vector<ControllerConfig> feasible;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const ControllerConfig c = Controller(xs[i]);
    Evaluation& e = out[i];
    e = Evaluation{};
    const ScreenVerdict v = parts_->screen.Check(c.lateral, c.yaw_gains());
    if (v.decided) {
      e.feasible = v.stable;
      e.unstable_poles = v.unstable_poles;
    } else {
      const ExactVerdict exact = ExactStability(
          parts_->plant, parts_->discrete, c, parts_->config.case_config.bogie.actuator_lever_arm);
      e.exact = true;
      e.feasible = exact.stable;
      e.unstable_poles = exact.unstable_poles;
    }
    if (!e.feasible) continue;
    if (parts_->simulation) {
      feasible.push_back(c);
      where.push_back(i);
    } else {
      e.objectives = Objectives(xs[i]);
    }
  }
  if (!feasible.empty()) {
    std::vector<std::array<double, 2>> f(feasible.size());
    parts_->simulation->ObjectivesBatch(feasible, f);
    for (std::size_t j = 0; j < feasible.size(); ++j) out[where[j]].objectives = f[j];
  }
  for (Evaluation& e : out) {
    if (!e.feasible) continue;
    if (!std::isfinite(e.objectives[0]) || !std::isfinite(e.objectives[1])) {
      e.feasible = false;
      e.unstable_poles = std::max(e.unstable_poles, 1);
    }
  }
}

}  // namespace railstab
