#include "rig_access.h"

#include <fmt/format.h>

namespace railstab::server {
grpc::Status CheckRigAccess(const TokenAuth& auth,
                            const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                            const v1::JobSpec& spec, const v1::HilRigs& rigs) {
  if (!auth.enabled()) return grpc::Status::OK;
  // The kinds that drive a rig: a session, and a delay identification on one.
  std::string field, id;
  if (spec.has_hil_session()) {
    field = "hil_session.rig";
    id = spec.hil_session().rig();
  } else if (spec.has_hil_delay_identification() && !spec.hil_delay_identification().rig().empty()) {
    field = "hil_delay_identification.rig";
    id = spec.hil_delay_identification().rig();
  } else {
    return grpc::Status::OK;
  }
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
          fmt::format("{} '{}' is a hardware rig: starting a session on it needs a token with the "
                      "scope hil:{} (or hil:*) in the server's --token-file, or one of the rig's allowed_tokens "
                      "(docs/hil.md, \"Rigs\")",
                      field, id, id)};
}

}  // namespace railstab::server
