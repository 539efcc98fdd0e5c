// Settings of a multi-objective PID optimisation (paper §4.2-4.3; issue 4):
// NSGA-II over the shared gains (kp, ki, kd) of the case's controller,
// minimising y_s (m) and phi_s (rad) of eq. (11), under constraints
// (stability; optionally damping and spectral-radius margins and actuator
// stroke and coil force) handled by constrained domination.
//
// The decision vector x = (kp, ki, kd) is in the controller's scaled units
// (N/mm, N/(mm s), N s/mm with the default measurement scales) and is applied
// to the lateral channel and, when the case's controller has shared_gains, to
// the yaw channel as well; with shared_gains false the yaw gains of the case
// stay fixed. With separate_gains, x = (kp, ki, kd, kp_yaw, ki_yaw, kd_yaw):
// six variables, lateral and yaw channels each their own. Everything else of
// the case's controller (scales, derivative filter, delay) is kept.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "solve/linear_simulation.h"

namespace railstab {

enum class ObjectiveMode {
  kTimeDomain,  // eq. (11) on the simulated run of the case (the paper)
  kSpectral,    // expectation of eq. (11) for the stationary response to the
                // track spectrum, from the continuous closed-loop frequency response
};
ObjectiveMode ParseObjectiveMode(std::string_view field, std::string_view name);
std::string_view ObjectiveModeName(ObjectiveMode mode);

struct GainRange {
  double lo = 0;
  double hi = 200;
};

// How the objectives over several track realisations combine.
enum class RobustAggregate { kMean, kWorst };
RobustAggregate ParseRobustAggregate(std::string_view field, std::string_view name);
std::string_view RobustAggregateName(RobustAggregate aggregate);

struct OptimisationLimits {
  std::uint64_t max_evaluations = 2'000'000;  // population * (generations + 1)
  int max_seeds = 64;                          // training_seeds, validation_seeds
  int max_population = 20'000;
};

struct OptimisationConfig {
  // Evaluated for every candidate; must have a controller block.
  LinearSimulationConfig case_config;
  int population = 100;
  int generations = 100;
  std::uint64_t seed = 1;
  GainRange kp_range, ki_range, kd_range;
  ObjectiveMode objective_mode = ObjectiveMode::kTimeDomain;

  // Six variables: the yaw channel's own gains in these ranges.
  bool separate_gains = false;
  GainRange kp_yaw_range, ki_yaw_range, kd_yaw_range;

  // Constraints (feasible = all met). Every closed-loop mode's damping ratio
  // >= min_damping_ratio (0: none) and spectral radius <= max_spectral_radius
  // (1: stability alone); peak actuator stroke (m) and coil force (N) over
  // the run(s), INERTIAL actuators and TIME_DOMAIN only.
  double min_damping_ratio = 0;
  double max_spectral_radius = 1;
  std::optional<double> max_stroke, max_coil_force;

  // Robust objectives: the case is run on each of these track seeds and the
  // objectives combined by `aggregate` (TIME_DOMAIN); empty: the case's own
  // track. validation_seeds: the selected design is run on each afterwards
  // (out of sample) and the spread reported.
  std::vector<std::uint64_t> training_seeds;
  RobustAggregate aggregate = RobustAggregate::kMean;
  std::vector<std::uint64_t> validation_seeds;

  // training_seeds, or the case's own seed.
  std::vector<std::uint64_t> TrainingSeeds() const;
  int variables() const { return separate_gains ? 6 : 3; }
  bool has_margin() const { return min_damping_ratio > 0 || max_spectral_radius < 1; }
  bool has_actuator_constraints() const { return max_stroke || max_coil_force; }

  // NSGA-II operators, defaults equal to pagmo::nsga2's (2.18): SBX crossover
  // probability cr and distribution index eta_c, polynomial mutation
  // probability m (per variable) and distribution index eta_m.
  double crossover_probability = 0.95;
  double crossover_distribution = 10;
  double mutation_probability = 0.01;
  double mutation_distribution = 50;

  // Hypervolume reference point (y_s m, phi_s rad). Absent: reference_factor
  // times the objectives of the case with all gains zero (the passive bogie for
  // IDEAL actuators), evaluated in the objective mode.
  std::optional<std::array<double, 2>> reference_point;
  double reference_factor = 2;

  // Evaluation: 1 = on the calling thread alone; 0 or more than 1 = on the
  // process-wide pool shared by all jobs (parallel_for.h), all cores. Never
  // changes a result.
  int threads = 0;

  // Throws InvalidArgument naming the field under `prefix` ("optimisation"),
  // ResourceExhausted beyond `limits`.
  void Validate(std::string_view prefix, const OptimisationLimits& limits = {}) const;
};

}  // namespace railstab
