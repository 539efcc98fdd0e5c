// A hil_session spec run on a rig of the server (docs/hil.md, "Sessions"):
// the rig's lock, an EMULATOR rig's emulator, the link, the session's
// events, cycles.bin and events.jsonl. Shared by the hil_session kind and
// the hil_delay_identification kind on a rig.
#pragma once

#include <string_view>
#include <vector>

#include "hil/session/hil_session.h"
#include "kinds/job_kinds.h"
#include "runner/job_kind.h"

namespace railstab::jobs {

struct RigSession {
  hil::SessionConfig config;
  hil::SessionResult result;
  const v1::HilRig* rig = nullptr;  // into the options' rigs
};

// Validates `spec` (errors under `prefix`) against the rig's profile and
// runs it. `inject`: a test signal at position `inject_position`
// (SessionIo::inject). Throws FailedPrecondition for a refused start; a
// session that started returns, however it ended.
RigSession RunRigSession(std::string_view prefix, const v1::HilSession& spec, const ServiceLimits& limits,
                         const KindOptions& options, JobContext& context, const std::vector<double>* inject = nullptr,
                         int inject_position = 0);

}  // namespace railstab::jobs
