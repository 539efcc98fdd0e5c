// Bearer-token authentication: with a token configured, a call must carry
// the metadata "authorization: Bearer <token>". Checked at the start of
// every JobService method; the health and reflection services stay open so
// that probes and tools work without the secret.
#pragma once

#include <string>
#include <string_view>

#include <grpcpp/server_context.h>

namespace railstab::server {

class TokenAuth {
 public:
  explicit TokenAuth(std::string token) : token_(std::move(token)) {}
  bool enabled() const { return !token_.empty(); }
  grpc::Status Check(const grpc::CallbackServerContext& context) const;
  // True when auth is off or `presented` is the token (constant time);
  // the HTTP dashboard's check.
  bool Matches(std::string_view presented) const;

 private:
  std::string token_;
};

// Reads a token file (surrounding whitespace dropped); throws if unreadable
// or empty.
std::string ReadTokenFile(const std::string& path);

}  // namespace railstab::server
