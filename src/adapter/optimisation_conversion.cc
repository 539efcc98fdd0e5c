// The optimisation part of spec_conversion.h. The checks are the library's
// (OptimisationConfig::Validate); this file adds only what the proto can get
// wrong that the struct cannot (a range that is not two numbers) and the
// server's limits.
#include <fmt/format.h>

#include "adapter/spec_conversion.h"
#include "core/errors.h"
#include "core/validate.h"

namespace railstab::jobs {
namespace {

GainRange ConvertRange(std::string_view field, const google::protobuf::RepeatedField<double>& r,
                       GainRange range) {
  if (r.empty()) return range;
  if (r.size() != 2) {
    throw InvalidArgument(fmt::format("{} must be [lo, hi], got {} value{}", field, r.size(),
                                      r.size() == 1 ? "" : "s"));
  }
  return {r[0], r[1]};
}

}  // namespace

OptimisationConfig ConvertOptimisation(std::string_view prefix, const v1::Optimisation& o) {
  auto f = [&](std::string_view name) { return JoinField(prefix, name); };
  OptimisationConfig config;
  config.case_config = ConvertLinearSimulation(f("case"), o.case_());
  if (!config.case_config.controller) config.case_config.controller = ControllerConfig{};
  if (o.has_population()) config.population = o.population();
  if (o.has_generations()) config.generations = o.generations();
  if (o.has_seed()) config.seed = o.seed();
  config.kp_range = ConvertRange(f("kp_range"), o.kp_range(), config.kp_range);
  config.ki_range = ConvertRange(f("ki_range"), o.ki_range(), config.ki_range);
  config.kd_range = ConvertRange(f("kd_range"), o.kd_range(), config.kd_range);
  config.objective_mode = o.objective_mode() == v1::SPECTRAL ? ObjectiveMode::kSpectral
                                                             : ObjectiveMode::kTimeDomain;
  if (o.has_crossover_probability()) config.crossover_probability = o.crossover_probability();
  if (o.has_crossover_distribution()) config.crossover_distribution = o.crossover_distribution();
  if (o.has_mutation_probability()) config.mutation_probability = o.mutation_probability();
  if (o.has_mutation_distribution()) config.mutation_distribution = o.mutation_distribution();
  if (!o.reference_point().empty()) {
    if (o.reference_point_size() != 2) {
      throw InvalidArgument(fmt::format("{} must be [y_s, phi_s], got {} values",
                                        f("reference_point"), o.reference_point_size()));
    }
    config.reference_point = std::array<double, 2>{o.reference_point(0), o.reference_point(1)};
  }
  if (o.has_reference_factor()) config.reference_factor = o.reference_factor();
  config.separate_gains = o.separate_gains();
  if (!config.separate_gains) {
    for (const auto* r : {&o.kp_yaw_range(), &o.ki_yaw_range(), &o.kd_yaw_range()}) {
      if (!r->empty()) {
        throw InvalidArgument(fmt::format("{} is set but {} is false: the yaw ranges are the "
                                          "bounds of the separate yaw gains",
                                          f(r == &o.kp_yaw_range()   ? "kp_yaw_range"
                                            : r == &o.ki_yaw_range() ? "ki_yaw_range"
                                                                     : "kd_yaw_range"),
                                          f("separate_gains")));
      }
    }
  }
  config.kp_yaw_range = ConvertRange(f("kp_yaw_range"), o.kp_yaw_range(), config.kp_yaw_range);
  config.ki_yaw_range = ConvertRange(f("ki_yaw_range"), o.ki_yaw_range(), config.ki_yaw_range);
  config.kd_yaw_range = ConvertRange(f("kd_yaw_range"), o.kd_yaw_range(), config.kd_yaw_range);
  if (o.has_min_damping_ratio()) config.min_damping_ratio = o.min_damping_ratio();
  if (o.has_max_spectral_radius()) config.max_spectral_radius = o.max_spectral_radius();
  if (o.has_max_stroke()) config.max_stroke = o.max_stroke();
  if (o.has_max_coil_force()) config.max_coil_force = o.max_coil_force();
  config.training_seeds.assign(o.training_seeds().begin(), o.training_seeds().end());
  config.aggregate =
      o.robust_aggregate() == v1::WORST ? RobustAggregate::kWorst : RobustAggregate::kMean;
  config.validation_seeds.assign(o.validation_seeds().begin(), o.validation_seeds().end());
  return config;
}

OptimisationLimits ToOptimisationLimits(const ServiceLimits& limits) {
  OptimisationLimits out;
  out.max_evaluations = limits.max_evaluations;
  out.max_population = limits.max_population;
  return out;
}

OptimisationConfig ValidatedOptimisation(std::string_view prefix, const v1::Optimisation& spec,
                                         const ServiceLimits& limits) {
  const std::string case_field = JoinField(prefix, "case");
  // The case's own limits (samples, duration, track rows and coverage).
  ValidatedLinearSimulation(case_field, spec.case_(), limits);
  OptimisationConfig config = ConvertOptimisation(prefix, spec);
  config.Validate(prefix, ToOptimisationLimits(limits));
  if (config.objective_mode == ObjectiveMode::kTimeDomain) {
    const double evaluations = static_cast<double>(config.population) *
                               (static_cast<double>(config.generations) + 1);
    const double seeds = static_cast<double>(config.TrainingSeeds().size());
    const double samples =
        evaluations * seeds * static_cast<double>(SampleCount(config.case_config));
    if (samples > limits.max_simulated_samples) {
      throw ResourceExhausted(fmt::format(
          "{} x ({} + 1) x {} ({}) x samples of {} = {:.3g} simulated samples; this server "
          "allows at most {:.3g} (use fewer candidates or seeds, a shorter case or "
          "objective_mode SPECTRAL)",
          JoinField(prefix, "population"), JoinField(prefix, "generations"),
          JoinField(prefix, "training_seeds"), seeds, case_field, samples,
          limits.max_simulated_samples));
    }
  }
  return config;
}

}  // namespace railstab::jobs
