// A selected optimisation design handed on as a ready spec of a verification
// kind (issue 12): optimise on the linear bogie, verify on the nonlinear
// vehicle in one step (`railstab export ID --as vehicle_simulation`).
#pragma once

#include <string_view>

#include "railstab/v1/job_service.pb.h"
#include "railstab/v1/spec.pb.h"

namespace railstab::jobs {

// The kinds a design can be exported as.
inline constexpr std::string_view kExportKinds = "vehicle_simulation, hil_session";

// `job` must be a SUCCEEDED optimisation with its spec (GetJob with
// include_spec) and a selected design. The vehicle_simulation keeps the
// case's speed, track (spectrum, seed, band, scale), loop delay, derivative
// filter, measurement scales and sample time, the selected gains (separate
// yaw gains when the optimisation had them) and the actuator (IDEAL ->
// IDEAL_BODY_FRAME, INERTIAL -> INERTIAL with the same parameters); the rest
// is the vehicle's defaults (cheng_full, 9 s, settle 1 s, docs/vehicle.md).
//
// As a hil_session on `rig` (required): the same vehicle, speed, track and
// gains in the paper's topology (docs/hil.md, "The PID in the adapter"):
// B1_FRONT and B2_FRONT HARDWARE on adapter channels 0 and 1 (DIRECT,
// h_f 10), B1_REAR and B2_REAR IDEAL_DELAYED at the case's delay, 11 s with
// 2 s ramps, indices from 2 s; the PID in the adapter, or in the simulator
// when the case has a derivative filter (the adapter's PID has none).
// Throws InvalidArgument saying what is missing or which kinds exist.
v1::JobSpec ExportDesign(const v1::Job& job, std::string_view as, std::string_view rig = {});

}  // namespace railstab::jobs
