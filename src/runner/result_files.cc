#include "runner/result_files.h"

#include <algorithm>
#include <fstream>
#include <stdexcept>

namespace railstab::jobs {

void WriteFileAtomically(const std::filesystem::path& path, const FileWriter& write) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    write(out);
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  std::filesystem::rename(tmp, path);
}

std::vector<v1::ResultFile> ListResultFiles(const std::filesystem::path& folder) {
  std::vector<v1::ResultFile> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file() || entry.path().extension() == ".tmp") continue;
    v1::ResultFile file;
    file.set_name(entry.path().filename().string());
    file.set_size_bytes(entry.file_size());
    files.push_back(std::move(file));
  }
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.name() < b.name(); });
  return files;
}

}  // namespace railstab::jobs
