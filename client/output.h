// What the CLI prints on stdout: key figures for people, one JSON object
// (job_id, kind, state, summary, message) for scripts, made with protobuf's
// JSON mapping so the names are those of result.proto.
#pragma once

#include <string>

#include "railstab/v1/job_service.pb.h"

namespace railstab::client {

// "y_s = 1.234 mm, phi_s = ..." per kind; empty when there is no summary.
std::string HumanSummary(const v1::Job& job);
std::string OutcomeJson(const v1::Job& job);
std::string JobLine(const v1::Job& job);  // one row of `list`

}  // namespace railstab::client
