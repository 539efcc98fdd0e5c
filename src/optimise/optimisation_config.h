// Settings of a multi-objective PID optimisation (paper §4.2-4.3; issue 4):
// NSGA-II over the shared gains (kp, ki, kd) of the case's controller,
// minimising y_s (m) and phi_s (rad) of eq. (11).
//
// The decision vector x = (kp, ki, kd) is in the controller's scaled units
// (N/mm, N/(mm s), N s/mm with the default measurement scales) and is applied
// to the lateral channel and, when the case's controller has shared_gains, to
// the yaw channel as well; with shared_gains false the yaw gains of the case
// stay fixed. Everything else of the case's controller (scales, derivative
// filter, delay) is kept.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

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

struct OptimisationLimits {
  std::uint64_t max_evaluations = 2'000'000;  // population * (generations + 1)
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
