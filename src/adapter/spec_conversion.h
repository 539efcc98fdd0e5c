// Conversion of the protobuf job spec (proto/railstab/v1/spec.proto) into the
// library's plain configs, once at the door. An omitted optional field takes
// the library's own default (the C++ struct's initialiser or the bogie
// preset), so there is one source of defaults. Errors are InvalidArgument
// with the full field path under `prefix` ("linear_simulation.track.file ...").
//
// Convert*() only translates and checks what the library cannot see (mixed
// track sources, an unresolved track file); Validated*() also runs the
// library's Validate() and the server's limits.
#pragma once

#include <string_view>

#include "analysis/linear_analysis.h"
#include "core/service_limits.h"
#include "optimise/optimisation_config.h"
#include "railstab/v1/spec.pb.h"
#include "solve/linear_simulation.h"

namespace railstab::jobs {

BogieParameters ConvertBogie(std::string_view prefix, const v1::BogieParameters& bogie);
TrackConfig ConvertTrack(std::string_view prefix, const v1::Track& track);
ControllerConfig ConvertController(std::string_view prefix, const v1::Controller& controller);
ActuatorConfig ConvertActuator(std::string_view prefix, const v1::Actuator& actuator);
InputModel ConvertInputModel(v1::InputModel model);

LinearSimulationConfig ConvertLinearSimulation(std::string_view prefix,
                                               const v1::LinearSimulation& spec);
LinearAnalysisConfig ConvertLinearAnalysis(std::string_view prefix,
                                           const v1::LinearAnalysis& spec);

// An absent case controller becomes the default ControllerConfig (its gains
// are the decision vector anyway); an empty range keeps the default [0, 200].
// Threads stay 0 (all cores).
OptimisationConfig ConvertOptimisation(std::string_view prefix, const v1::Optimisation& spec);
OptimisationLimits ToOptimisationLimits(const ServiceLimits& limits);

// Converted, validated (InvalidArgument) and within limits (ResourceExhausted).
LinearSimulationConfig ValidatedLinearSimulation(std::string_view prefix,
                                                 const v1::LinearSimulation& spec,
                                                 const ServiceLimits& limits);
LinearAnalysisConfig ValidatedLinearAnalysis(std::string_view prefix,
                                             const v1::LinearAnalysis& spec,
                                             const ServiceLimits& limits);
OptimisationConfig ValidatedOptimisation(std::string_view prefix, const v1::Optimisation& spec,
                                         const ServiceLimits& limits);

// Number of samples of a run, N + 1 with N = duration / sample_time.
std::size_t SampleCount(const LinearSimulationConfig& config);

}  // namespace railstab::jobs
