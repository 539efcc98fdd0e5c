#include "track/track_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

#include <fmt/format.h>

#include "core/errors.h"
#include "core/read_file.h"

namespace railstab {
namespace {

constexpr std::string_view kBlank = " \t";
constexpr std::string_view kNumberHint = "expected a decimal number such as 12.5 or -1e-3";
// A cell is quoted in a message up to this many bytes, so that a binary or
// run-away line does not make a run-away message.
constexpr std::size_t kQuoteLimit = 40;

std::string_view Trim(std::string_view text) {
  const std::size_t begin = text.find_first_not_of(kBlank);
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(kBlank);
  return text.substr(begin, end - begin + 1);
}

std::string Quote(std::string_view text) {
  std::string out = "'";
  for (const char c : text.substr(0, kQuoteLimit)) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      out += fmt::format("\\x{:02x}", byte);
    } else {
      out += c;
    }
  }
  out += text.size() > kQuoteLimit ? "'..." : "'";
  return out;
}

struct Parser {
  std::string_view name;
  std::size_t line = 0;

  [[noreturn]] void Fail(const std::string& what) const {
    throw InvalidArgument(fmt::format("{} line {}: {}", name, line, what));
  }

  double Number(std::string_view column, std::string_view raw) const {
    const std::string_view cell = Trim(raw);
    std::string_view digits = cell;
    // from_chars takes '-' but not '+'; one '+' is allowed, not "+-1".
    const bool plus = !digits.empty() && digits.front() == '+';
    if (plus) digits.remove_prefix(1);
    const bool second_sign =
        plus && !digits.empty() && (digits.front() == '+' || digits.front() == '-');
    double value = 0.0;
    const char* const last = digits.data() + digits.size();
    const auto [end, ec] = std::from_chars(digits.data(), last, value);
    if (digits.empty() || second_sign || ec == std::errc::invalid_argument || end != last) {
      Fail(fmt::format("column {}: cannot parse {} as a number; {}", column, Quote(cell),
                       kNumberHint));
    }
    if (ec == std::errc::result_out_of_range) {
      Fail(fmt::format("column {}: cannot parse {} as a number (out of range); {}", column,
                       Quote(cell), kNumberHint));
    }
    if (!std::isfinite(value)) {
      Fail(fmt::format("{} must be a finite number, got {}", column, value));
    }
    return value;
  }
};

}  // namespace

namespace {

// Splits a line at every comma; the cells keep their blanks.
std::vector<std::string_view> SplitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(begin));
      return cells;
    }
    cells.push_back(line.substr(begin, comma - begin));
    begin = comma + 1;
  }
}

// The value columns a header may name, and where each one's values go.
std::vector<double>* ColumnOf(TrackRows& rows, std::string_view name) {
  if (name == "alignment") return &rows.alignment;
  if (name == "vertical") return &rows.vertical;
  if (name == "cross_level") return &rows.cross_level;
  if (name == "gauge") return &rows.gauge;
  return nullptr;
}

constexpr std::string_view kHeaderRule =
    "'distance' then one or more of alignment, vertical, cross_level, gauge, each at most "
    "once (e.g. 'distance,alignment')";

}  // namespace

TrackRows ParseTrackCsv(std::string_view text, std::string_view name, std::size_t max_rows) {
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  if (text.substr(0, kBom.size()) == kBom) text.remove_prefix(kBom.size());

  Parser p{name};
  TrackRows rows;
  // Header cells after "distance", trimmed, and their destinations.
  std::vector<std::string_view> names;
  std::vector<std::vector<double>*> columns;
  std::string header_text;  // as written in messages: "distance,alignment"
  std::vector<double> values;  // of the current row, in header order
  bool header = false;
  std::size_t last_line = 0;  // of the previous row, for the ordering message
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view content = text.substr(begin, end - begin);
    begin = end + 1;
    ++p.line;
    if (!content.empty() && content.back() == '\r') content.remove_suffix(1);
    const std::string_view trimmed = Trim(content);
    if (trimmed.empty() || trimmed.front() == '#') continue;

    const std::vector<std::string_view> cells = SplitCells(content);
    if (!header) {
      bool valid = cells.size() >= 2 && Trim(cells[0]) == "distance";
      header_text = "distance";
      for (std::size_t i = 1; valid && i < cells.size(); ++i) {
        const std::string_view cell = Trim(cells[i]);
        std::vector<double>* column = ColumnOf(rows, cell);
        valid = column != nullptr &&
                std::find(columns.begin(), columns.end(), column) == columns.end();
        names.push_back(cell);
        columns.push_back(column);
        header_text += fmt::format(",{}", cell);
      }
      if (!valid) {
        p.Fail(fmt::format(
            "header must be {}, got {}; the first line that is not blank or a '#' comment is "
            "the header",
            kHeaderRule, Quote(trimmed)));
      }
      header = true;
      continue;
    }
    if (cells.size() != columns.size() + 1) {
      p.Fail(fmt::format("expected {} columns ({}), got {}", columns.size() + 1, header_text,
                         cells.size()));
    }
    if (rows.distance.size() >= max_rows) {
      throw ResourceExhausted(fmt::format("{} line {}: more than {} rows; at most {} are allowed",
                                          name, p.line, max_rows, max_rows));
    }
    const double distance = p.Number("distance", cells[0]);
    values.clear();
    for (std::size_t i = 0; i < columns.size(); ++i) {
      values.push_back(p.Number(names[i], cells[i + 1]));
    }
    if (!rows.distance.empty() && !(distance > rows.distance.back())) {
      p.Fail(fmt::format(
          "distance must be strictly increasing (got {} after {} on line {})", distance,
          rows.distance.back(), last_line));
    }
    rows.distance.push_back(distance);
    for (std::size_t i = 0; i < columns.size(); ++i) columns[i]->push_back(values[i]);
    last_line = p.line;
  }
  if (!header) {
    throw InvalidArgument(fmt::format(
        "{} is empty; expected the header 'distance,alignment' and at least 2 rows", name));
  }
  if (rows.distance.size() < 2) {
    throw InvalidArgument(fmt::format("{} must have at least 2 rows, got {}", name,
                                      rows.distance.size()));
  }
  return rows;
}

TrackRows ReadTrackCsvFile(const std::filesystem::path& path, std::size_t max_rows) {
  const auto text = ReadFileBytes(path);
  if (!text) throw InvalidArgument(fmt::format("cannot read track file {}", path.string()));
  return ParseTrackCsv(*text, fmt::format("track file {}", path.string()), max_rows);
}

}  // namespace railstab
