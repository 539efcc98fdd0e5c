#include "spec_file.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "adapter/spec_json.h"
#include "core/errors.h"

namespace railstab::client {
namespace {

std::string ReadText(const std::filesystem::path& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidArgument(fmt::format("cannot read {} {}", what, path.string()));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

double ParseNumber(std::string_view text, const std::filesystem::path& file, int line) {
  const std::string copy(text);
  char* end = nullptr;
  const double value = std::strtod(copy.c_str(), &end);
  if (copy.empty() || end == copy.c_str() || *end != '\0') {
    throw InvalidArgument(
        fmt::format("track file {} line {}: '{}' is not a number", file.string(), line, copy));
  }
  return value;
}

std::string Trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r");
  const auto last = s.find_last_not_of(" \t\r");
  return first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
}

}  // namespace

void ResolveTrackFile(v1::Track* track, const std::filesystem::path& base_dir) {
  if (track->file().empty()) return;
  const std::filesystem::path file = base_dir / track->file();
  std::istringstream in(ReadText(file, "track file"));
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "distance,alignment") {
        throw InvalidArgument(fmt::format(
            "track file {} must start with the header 'distance,alignment', got '{}'",
            file.string(), line));
      }
      header = true;
      continue;
    }
    const auto comma = line.find(',');
    if (comma == std::string::npos) {
      throw InvalidArgument(fmt::format("track file {} line {}: expected 'distance,alignment'",
                                        file.string(), number));
    }
    track->add_distance(ParseNumber(Trim(line.substr(0, comma)), file, number));
    track->add_alignment(ParseNumber(Trim(line.substr(comma + 1)), file, number));
  }
  track->clear_file();
}

v1::JobSpec LoadSpecFile(const std::filesystem::path& path) {
  v1::JobSpec spec;
  jobs::ParseJson(path.string(), ReadText(path, "spec file"), &spec);
  const std::filesystem::path base = path.parent_path();
  if (spec.has_linear_simulation()) {
    ResolveTrackFile(spec.mutable_linear_simulation()->mutable_track(), base);
  }
  if (spec.has_optimisation() && spec.optimisation().has_case_()) {
    ResolveTrackFile(spec.mutable_optimisation()->mutable_case_()->mutable_track(), base);
  }
  return spec;
}

}  // namespace railstab::client
