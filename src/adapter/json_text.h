// JSON text the result files and the HTTP API write by hand (a number with
// every digit, null where there is none; a string escaped), where a proto
// message would not fit the file's layout.
#pragma once

#include <cmath>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace railstab::jobs {

inline std::string JsonNumber(double v) {
  return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string("null");
}

inline std::string JsonString(std::string_view text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

}  // namespace railstab::jobs
