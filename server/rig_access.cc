#include "rig_access.h"

#include <fmt/format.h>

namespace railstab::server {
grpc::Status CheckRigAccess(const TokenAuth& auth,
                            const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                            const v1::JobSpec& spec, const v1::HilRigs& rigs) {
  if (!auth.enabled() || !spec.has_hil_session()) return grpc::Status::OK;
  const std::string& id = spec.hil_session().rig();
  const v1::HilRig* rig = nullptr;
  for (const v1::HilRig& r : rigs.rigs())
    if (r.id() == id) rig = &r;
  // An unknown rig is the spec's validation error; an emulator is for anyone.
  if (!rig || rig->kind() == v1::HilRig::EMULATOR) return grpc::Status::OK;
  const TokenEntry* caller = auth.Presented(metadata);
  if (caller) {
    if (caller->HasScope("hil:" + id)) return grpc::Status::OK;
    bool listed = false;
    for (const std::string& t : rig->allowed_tokens()) listed |= TokensEqual(caller->token, t);
    if (listed) return grpc::Status::OK;
  }
  return {grpc::StatusCode::PERMISSION_DENIED,
          fmt::format("hil_session.rig '{}' is a hardware rig: starting a session on it needs a token with the "
                      "scope hil:{} (or hil:*) in the server's --token-file, or one of the rig's allowed_tokens "
                      "(docs/hil.md, \"Rigs\")",
                      id, id)};
}

}  // namespace railstab::server
