// JSON on stdout for `fetch --json` and `health --json` (the other
// commands' objects are in output.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "health_check.h"

namespace railstab::client {

// {"job_id":"...","files":["OUT/name", ...]}
std::string FetchJson(const std::string& job_id, const std::filesystem::path& out,
                      const std::vector<std::string>& names);
// {"server":"...","status":"SERVING"|"NOT_SERVING"|"UNREACHABLE"[,"detail":"..."]}
std::string HealthJson(const std::string& server, Health health, const std::string& detail);

}  // namespace railstab::client
