#include "optimise/optimisation_config.h"

#include <algorithm>

#include <fmt/format.h>

#include "core/errors.h"
#include "core/validate.h"

namespace railstab {

ObjectiveMode ParseObjectiveMode(std::string_view field, std::string_view name) {
  if (name == "TIME_DOMAIN") return ObjectiveMode::kTimeDomain;
  if (name == "SPECTRAL") return ObjectiveMode::kSpectral;
  throw InvalidArgument(
      fmt::format("{} must be TIME_DOMAIN or SPECTRAL, got \"{}\"", field, name));
}

std::string_view ObjectiveModeName(ObjectiveMode mode) {
  return mode == ObjectiveMode::kSpectral ? "SPECTRAL" : "TIME_DOMAIN";
}

std::vector<std::uint64_t> OptimisationConfig::TrainingSeeds() const {
  if (!training_seeds.empty()) return training_seeds;
  return {case_config.track.spectrum.seed};
}

RobustAggregate ParseRobustAggregate(std::string_view field, std::string_view name) {
  if (name == "MEAN") return RobustAggregate::kMean;
  if (name == "WORST") return RobustAggregate::kWorst;
  throw InvalidArgument(fmt::format("{} must be MEAN or WORST, got \"{}\"", field, name));
}

std::string_view RobustAggregateName(RobustAggregate aggregate) {
  return aggregate == RobustAggregate::kWorst ? "WORST" : "MEAN";
}

namespace {

void ValidateRange(std::string_view field, const GainRange& r) {
  RequireFinite(JoinField(field, "lo"), r.lo);
  RequireFinite(JoinField(field, "hi"), r.hi);
  if (!(r.lo <= r.hi)) {
    throw InvalidArgument(
        fmt::format("{} must be [lo, hi] with lo <= hi, got [{}, {}]", field, r.lo, r.hi));
  }
}

}  // namespace

void OptimisationConfig::Validate(std::string_view prefix,
                                  const OptimisationLimits& limits) const {
  auto f = [&](std::string_view name) { return JoinField(prefix, name); };
  case_config.Validate(f("case"));
  if (!case_config.controller) {
    throw InvalidArgument(fmt::format(
        "{} is required: its scales, derivative filter and delay are kept, its gains are "
        "the decision vector",
        f("case.controller")));
  }
  if (objective_mode == ObjectiveMode::kSpectral &&
      case_config.track.source != TrackConfig::Source::kSpectrum) {
    throw InvalidArgument(fmt::format(
        "{} SPECTRAL needs {} to be a spectrum (GERMAN_LOW or GERMAN_HIGH), not a file",
        f("objective_mode"), f("case.track")));
  }
  // pagmo::nsga2 takes populations that are a multiple of 4 (two pairs of
  // parents per step); at least 8 so that a tournament has a choice.
  if (population < 8 || population % 4 != 0) {
    throw InvalidArgument(fmt::format(
        "{} must be a multiple of 4 and at least 8 (NSGA-II), got {}", f("population"),
        population));
  }
  if (population > limits.max_population) {
    throw ResourceExhausted(fmt::format("{} is {}; this server allows at most {}",
                                        f("population"), population, limits.max_population));
  }
  if (generations < 1) {
    throw InvalidArgument(fmt::format("{} must be >= 1, got {}", f("generations"), generations));
  }
  const std::uint64_t evaluations = static_cast<std::uint64_t>(population) *
                                    (static_cast<std::uint64_t>(generations) + 1);
  if (evaluations > limits.max_evaluations) {
    throw ResourceExhausted(fmt::format(
        "{} x ({} + 1) = {} evaluations; this server allows at most {}", f("population"),
        f("generations"), evaluations, limits.max_evaluations));
  }
  ValidateRange(f("kp_range"), kp_range);
  ValidateRange(f("ki_range"), ki_range);
  ValidateRange(f("kd_range"), kd_range);
  if (separate_gains) {
    ValidateRange(f("kp_yaw_range"), kp_yaw_range);
    ValidateRange(f("ki_yaw_range"), ki_yaw_range);
    ValidateRange(f("kd_yaw_range"), kd_yaw_range);
  }
  RequireInRange(f("min_damping_ratio"), min_damping_ratio, 0, 0.9);
  if (!(max_spectral_radius > 0 && max_spectral_radius <= 1)) {
    throw InvalidArgument(fmt::format("{} must be in (0, 1], got {}", f("max_spectral_radius"),
                                      max_spectral_radius));
  }
  if (has_actuator_constraints()) {
    if (case_config.actuator.model != ActuatorModel::kInertial) {
      throw InvalidArgument(fmt::format(
          "{} and {} constrain INERTIAL actuators; {} is not INERTIAL", f("max_stroke"),
          f("max_coil_force"), f("case.actuator.model")));
    }
    if (objective_mode != ObjectiveMode::kTimeDomain) {
      throw InvalidArgument(fmt::format(
          "{} and {} are peaks of the time-domain run: {} must be TIME_DOMAIN",
          f("max_stroke"), f("max_coil_force"), f("objective_mode")));
    }
    if (max_stroke) RequireInRange(f("max_stroke"), *max_stroke, 1e-6, 10);
    if (max_coil_force) RequireInRange(f("max_coil_force"), *max_coil_force, 1e-3, 1e7);
  }
  if (!training_seeds.empty()) {
    if (objective_mode != ObjectiveMode::kTimeDomain) {
      throw InvalidArgument(fmt::format(
          "{} needs {} TIME_DOMAIN: SPECTRAL objectives are already expectations over all "
          "track realisations",
          f("training_seeds"), f("objective_mode")));
    }
    if (case_config.track.source != TrackConfig::Source::kSpectrum) {
      throw InvalidArgument(fmt::format("{} needs {} to be a spectrum, not a file",
                                        f("training_seeds"), f("case.track")));
    }
  }
  if (!validation_seeds.empty() && case_config.track.source != TrackConfig::Source::kSpectrum) {
    throw InvalidArgument(fmt::format("{} needs {} to be a spectrum, not a file",
                                      f("validation_seeds"), f("case.track")));
  }
  for (const auto* seeds : {&training_seeds, &validation_seeds}) {
    const std::string_view name = seeds == &training_seeds ? "training_seeds" : "validation_seeds";
    if (seeds->size() > static_cast<std::size_t>(limits.max_seeds)) {
      throw ResourceExhausted(fmt::format("{} has {} seeds; this server allows at most {}",
                                          f(name), seeds->size(), limits.max_seeds));
    }
  }
  const std::vector<std::uint64_t> trained = TrainingSeeds();
  for (const std::uint64_t v : validation_seeds) {
    if (std::find(trained.begin(), trained.end(), v) != trained.end()) {
      throw InvalidArgument(fmt::format(
          "{} must differ from the training seeds ({}, out of sample); both hold {}",
          f("validation_seeds"),
          training_seeds.empty() ? f("case.track.spectrum.seed") : f("training_seeds"), v));
    }
  }
  RequireInRange(f("crossover_probability"), crossover_probability, 0, 1);
  RequireInRange(f("crossover_distribution"), crossover_distribution, 1, 100);
  RequireInRange(f("mutation_probability"), mutation_probability, 0, 1);
  RequireInRange(f("mutation_distribution"), mutation_distribution, 1, 100);
  if (reference_point) {
    RequirePositive(f("reference_point[0]"), (*reference_point)[0]);
    RequirePositive(f("reference_point[1]"), (*reference_point)[1]);
  }
  RequireInRange(f("reference_factor"), reference_factor, 1, 1e6);
  RequireInRange(f("threads"), threads, 0, 1024);
}

}  // namespace railstab
