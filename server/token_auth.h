// Bearer-token authentication: with a token configured, a call must carry
// the metadata "authorization: Bearer <token>". Checked at the start of
// every JobService method and, through an interceptor, on the reflection
// service (reflection_auth.h): what the server offers is not shown to
// anyone without the token. Health stays open so that probes (kubelet,
// HEALTHCHECK) work without the secret.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include <grpcpp/server_context.h>

namespace railstab::server {

class TokenAuth {
 public:
  explicit TokenAuth(std::string token) : token_(std::move(token)) {}
  bool enabled() const { return !token_.empty(); }
  grpc::Status Check(const grpc::CallbackServerContext& context) const;
  // The same check on a call's received metadata.
  grpc::Status CheckMetadata(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const;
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
