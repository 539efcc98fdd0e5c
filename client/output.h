// What the CLI prints on stdout: key figures for people, one JSON object
// (job_id, kind, state, summary, message) for scripts, made with protobuf's
// JSON mapping so the names are those of result.proto. Units on screen: y_s
// in mm, phi_s in mrad (summaries carry m and rad), speeds in m/s and km/h,
// an optimisation's hypervolume and reference point in m and rad.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "railstab/v1/job_service.pb.h"

namespace railstab::client {

// "y_s = 1.234 mm, phi_s = ..." per kind; empty when there is no summary.
// An optimisation's requested generations come from job.spec() when the job
// carries it; `results`, when given, is the folder its result files were
// fetched into.
std::string HumanSummary(const v1::Job& job, const std::filesystem::path& results = {});
std::string OutcomeJson(const v1::Job& job);
std::string JobLine(const v1::Job& job);  // one row of `list`

// Generations an optimisation spec asks for after the initial population (the
// library's default when omitted); nullopt for other kinds.
std::optional<int> RequestedGenerations(const v1::JobSpec& spec);

// One generation of an optimisation in a line: "generation 37/100, 76000
// evaluations, front 412, hv 1.940e-04, 12.3 s" ("generation 37" when the
// requested count is unknown).
std::string GenerationLine(const v1::ParetoFront& front, std::optional<int> requested);

}  // namespace railstab::client
