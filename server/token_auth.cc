#include "token_auth.h"

#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "core/read_file.h"

namespace railstab::server {
namespace {

std::vector<std::string_view> Words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

std::string ReadText(const std::string& path, const char* what) {
  auto bytes = ReadFileBytes(path);
  if (!bytes) throw std::runtime_error(fmt::format("cannot read {} {}", what, path));
  return std::move(*bytes);
}

}  // namespace

bool TokensEqual(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0;
}

bool TokenEntry::HasScope(std::string_view scope) const {
  for (const std::string& s : scopes) {
    if (s == scope) return true;
    if (s == "hil:*" && scope.substr(0, 4) == "hil:") return true;
  }
  return false;
}

std::vector<TokenEntry> ParseTokenTable(std::string_view text, std::string_view source) {
  std::vector<TokenEntry> entries;
  std::set<std::string> seen;
  std::size_t line_no = 0, start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto words = Words(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string where = fmt::format("{} line {}", source, line_no);
    TokenEntry e;
    e.token = std::string(words[0]);
    for (const char c : e.token) {
      if (c < 0x21 || c > 0x7e)
        throw std::invalid_argument(where + ": a token is printable ASCII without spaces");
    }
    if (!seen.insert(e.token).second) throw std::invalid_argument(where + ": this token is given twice");
    for (std::size_t i = 1; i < words.size(); ++i) {
      const std::string_view s = words[i];
      if (s.substr(0, 4) != "hil:" || s.size() == 4 || s.size() > 36)
        throw std::invalid_argument(fmt::format(
            "{}: unknown scope '{}' (scopes: hil:<rig id of 1..32 characters>, hil:*)", where, s));
      e.scopes.emplace_back(s);
    }
    entries.push_back(std::move(e));
    if (end == text.size()) break;
  }
  return entries;
}

TokenAuth::TokenAuth(const std::string& table) : entries_(ParseTokenTable(table, "the token table")) {}

const TokenEntry* TokenAuth::Find(std::string_view presented) const {
  // Every entry is compared, so the time does not say which one matched.
  const TokenEntry* found = nullptr;
  for (const TokenEntry& e : entries_)
    if (TokensEqual(presented, e.token)) found = &e;
  return found;
}

const TokenEntry* TokenAuth::Presented(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const {
  if (!enabled()) return nullptr;
  auto it = metadata.find("authorization");
  if (it == metadata.end()) return nullptr;
  const std::string_view value(it->second.data(), it->second.size());
  constexpr std::string_view kBearer = "Bearer ";
  if (value.substr(0, kBearer.size()) != kBearer) return nullptr;
  return Find(value.substr(kBearer.size()));
}

grpc::Status TokenAuth::Check(const grpc::CallbackServerContext& context) const {
  return CheckMetadata(context.client_metadata());
}

grpc::Status TokenAuth::CheckMetadata(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const {
  if (!enabled()) return grpc::Status::OK;
  if (metadata.find("authorization") == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "missing 'authorization: Bearer <token>' metadata (use --token-file)"};
  }
  if (!Presented(metadata)) return {grpc::StatusCode::UNAUTHENTICATED, "invalid bearer token"};
  return grpc::Status::OK;
}

bool TokenAuth::Matches(std::string_view presented) const { return !enabled() || Find(presented) != nullptr; }

namespace {

// A token file's text and its entries, at least one.
std::pair<std::string, std::vector<TokenEntry>> LoadTokenFile(const std::string& path) {
  std::string text = ReadText(path, "token file");
  std::vector<TokenEntry> entries;
  try {
    entries = ParseTokenTable(text, "token file " + path);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  if (entries.empty()) throw std::runtime_error("token file " + path + " is empty");
  return {std::move(text), std::move(entries)};
}

}  // namespace

std::string FirstToken(const std::string& table) {
  const auto entries = ParseTokenTable(table, "the token table");
  return entries.empty() ? std::string() : entries.front().token;
}

std::string ReadTokenFile(const std::string& path) { return LoadTokenFile(path).second.front().token; }

std::string ReadTokenTable(const std::string& path) { return LoadTokenFile(path).first; }

}  // namespace railstab::server
