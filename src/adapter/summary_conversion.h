// The library's result summaries as protobuf messages (result.proto); the
// JSON of summary.json is protobuf's mapping of these.
#pragma once

#include "analysis/linear_analysis.h"
#include "optimise/pid_optimisation.h"
#include "railstab/v1/job_service.pb.h"
#include "railstab/v1/result.pb.h"
#include "solve/linear_simulation.h"

namespace railstab::jobs {

v1::LinearSimulationSummary ToProto(const LinearSimulationSummary& summary);
v1::LinearAnalysisSummary ToProto(const LinearAnalysisResult& result);
// `generations` completed after the initial population, `complete` when all ran.
v1::OptimisationSummary ToProto(const FinalReport& report, ObjectiveMode mode, int generations,
                                bool complete);
// One generation's watch event.
v1::ParetoFront ToProto(const GenerationReport& report);

}  // namespace railstab::jobs
