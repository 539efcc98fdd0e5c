// A selected optimisation design handed on as a ready spec of a verification
// kind (issue 12): optimise on the linear bogie, verify on the nonlinear
// vehicle in one step (`railstab export ID --as vehicle_simulation`).
#pragma once

#include <string_view>

#include "railstab/v1/job_service.pb.h"
#include "railstab/v1/spec.pb.h"

namespace railstab::jobs {

// The kinds a design can be exported as.
inline constexpr std::string_view kExportKinds = "vehicle_simulation";

// `job` must be a SUCCEEDED optimisation with its spec (GetJob with
// include_spec) and a selected design. The vehicle_simulation keeps the
// case's speed, track (spectrum, seed, band, scale), loop delay, derivative
// filter, measurement scales and sample time, the selected gains (separate
// yaw gains when the optimisation had them) and the actuator (IDEAL ->
// IDEAL_BODY_FRAME, INERTIAL -> INERTIAL with the same parameters); the rest
// is the vehicle's defaults (cheng_full, 9 s, settle 1 s, docs/vehicle.md).
// Throws InvalidArgument saying what is missing or which kinds exist.
v1::JobSpec ExportDesign(const v1::Job& job, std::string_view as);

}  // namespace railstab::jobs
