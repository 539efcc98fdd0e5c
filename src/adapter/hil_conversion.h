// The hil_session spec and the server's rig profiles (proto) to the
// library's session configuration (hil/session/), with the spec's field
// paths in every message (docs/hil.md, "Sessions" and "Rigs").
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/service_limits.h"
#include "hil/session/session_config.h"
#include "railstab/v1/spec.pb.h"

namespace railstab::jobs {

struct HilSessionJobConfig {
  hil::SessionConfig session;
  std::string rig;                              // "" with no HARDWARE channel
  std::vector<std::string> emulator_args;       // the spec's emulator.args
  std::array<std::string, 4> delay_from_job{};  // per position: a hil_delay_identification job id
  double stall_at = -1, stall = 0;              // fault_injection
};

// Converts and validates everything that needs no rig (the plant and the
// track are built once here). Throws InvalidArgument / ResourceExhausted
// naming the field under `prefix`.
HilSessionJobConfig ValidatedHilSession(std::string_view prefix, const v1::HilSession& spec,
                                        const ServiceLimits& limits);

// The rig the session names, its limits and watchdogs applied: a job may
// only tighten them (InvalidArgument naming the field otherwise). Throws
// InvalidArgument when the rig is unknown or a HARDWARE channel has no rig.
const v1::HilRig* ApplyRig(std::string_view prefix, const v1::HilRigs& rigs, const v1::HilSession& spec,
                           HilSessionJobConfig& config);

// Reads and checks a rig file (JSON, protobuf's mapping); throws
// InvalidArgument naming the file and the field.
v1::HilRigs LoadHilRigs(const std::filesystem::path& path);

}  // namespace railstab::jobs
