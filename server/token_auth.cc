#include "token_auth.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace railstab::server {
namespace {

// Comparison time independent of where the strings differ.
bool ConstantTimeEqual(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0;
}

}  // namespace

grpc::Status TokenAuth::Check(const grpc::CallbackServerContext& context) const {
  return CheckMetadata(context.client_metadata());
}

grpc::Status TokenAuth::CheckMetadata(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const {
  if (!enabled()) return grpc::Status::OK;
  auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "missing 'authorization: Bearer <token>' metadata (use --token-file)"};
  }
  const std::string_view value(it->second.data(), it->second.size());
  constexpr std::string_view kBearer = "Bearer ";
  if (value.substr(0, kBearer.size()) != kBearer ||
      !ConstantTimeEqual(value.substr(kBearer.size()), token_)) {
    return {grpc::StatusCode::UNAUTHENTICATED, "invalid bearer token"};
  }
  return grpc::Status::OK;
}

bool TokenAuth::Matches(std::string_view presented) const {
  return !enabled() || ConstantTimeEqual(presented, token_);
}

std::string ReadTokenFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read token file " + path);
  std::stringstream text;
  text << in.rdbuf();
  std::string token = text.str();
  const auto first = token.find_first_not_of(" \t\r\n");
  const auto last = token.find_last_not_of(" \t\r\n");
  if (first == std::string::npos) throw std::runtime_error("token file " + path + " is empty");
  return token.substr(first, last - first + 1);
}

}  // namespace railstab::server
