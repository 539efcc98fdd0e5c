// A whole file's bytes, for the readers of small files (specs, rig
// profiles, token tables, certificates, track CSVs, a job's own results);
// each caller turns a missing file into its own error naming the file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace railstab {

// The bytes of `path`, or nullopt when it cannot be opened or read.
std::optional<std::string> ReadFileBytes(const std::filesystem::path& path);

}  // namespace railstab
