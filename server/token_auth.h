// Bearer-token authentication: with tokens configured, a call must carry
// the metadata "authorization: Bearer <token>". Checked at the start of
// every JobService method and, through an interceptor, on the reflection
// service (reflection_auth.h): what the server offers is not shown to
// anyone without a token. Health stays open so that probes (kubelet,
// HEALTHCHECK) work without the secret.
//
// The server's token file is a table: one token per line, each optionally
// followed by its scopes; blank lines and lines starting with '#' are
// skipped (docs/deploy.md, "Authentication"):
//
//   s3cret-ops-token  hil:bogie-rig-1 hil:bogie-rig-2
//   s3cret-user-token
//
// Every token may use every call. A scope `hil:<rig>` (or `hil:*`) is what
// starting a session on a hardware (UDP) rig needs (rig_access.h); a
// file with one bare token works as before for everything else.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <grpcpp/server_context.h>

namespace railstab::server {

// Comparison time independent of where the strings differ.
bool TokensEqual(std::string_view a, std::string_view b);

struct TokenEntry {
  std::string token;
  std::vector<std::string> scopes;  // "hil:<rig>", "hil:*"
  bool HasScope(std::string_view scope) const;
};

// Parses a token table; throws std::invalid_argument naming `source` and the
// line (an unknown scope, a token with characters outside printable ASCII,
// the same token twice, no token at all).
std::vector<TokenEntry> ParseTokenTable(std::string_view text, std::string_view source);

class TokenAuth {
 public:
  // `table`: empty (auth off), one token, or a token file's text.
  explicit TokenAuth(const std::string& table);
  bool enabled() const { return !entries_.empty(); }
  grpc::Status Check(const grpc::CallbackServerContext& context) const;
  // The same check on a call's received metadata.
  grpc::Status CheckMetadata(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const;
  // True when auth is off or `presented` is one of the tokens (constant
  // time per token); the HTTP dashboard's check.
  bool Matches(std::string_view presented) const;
  // The entry of the token a call presents; nullptr when auth is off or the
  // call has no valid token.
  const TokenEntry* Presented(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const;

 private:
  const TokenEntry* Find(std::string_view presented) const;
  std::vector<TokenEntry> entries_;
};

// The first token of a table ("" for none): what this server presents
// when it calls other servers (the workers of --fanout).
std::string FirstToken(const std::string& table);
// A client's token file: its first token (a server's table works too: the
// first line's token).
std::string ReadTokenFile(const std::string& path);
// The server's token table, as text, after it parsed (errors name the file
// and line); throws if unreadable or without a token.
std::string ReadTokenTable(const std::string& path);

}  // namespace railstab::server
