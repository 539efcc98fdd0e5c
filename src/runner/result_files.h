// Result files of a job, written into its folder DATA/jobs/<id>/. Files are
// written to a temporary name and renamed, so a crash never leaves half a
// file under the final name (and a failed write removes the temporary). What
// goes into them is the job kind's business (the CSV formats are in
// adapter/result_csv.h and adapter/time_series_csv.h).
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <vector>

#include "railstab/v1/result.pb.h"

namespace railstab::jobs {

using FileWriter = std::function<void(std::ostream&)>;

void WriteFileAtomically(const std::filesystem::path& path, const FileWriter& write);

// Regular files of a folder, by name (temporaries excluded).
std::vector<v1::ResultFile> ListResultFiles(const std::filesystem::path& folder);

}  // namespace railstab::jobs
