// Who may start a HIL session on which rig (docs/hil.md, "Rigs"): easy to
// stop, hard to start. With auth on, a session on a hardware (UDP) rig
// needs a token with the scope hil:<rig> (or hil:*), or one listed in the
// rig's allowed_tokens; an EMULATOR rig takes any authenticated user. With
// auth off nothing is checked (a loopback development server).
#pragma once

#include "railstab/v1/spec.pb.h"
#include "token_auth.h"

namespace railstab::server {

// OK, or PERMISSION_DENIED naming the rig and the scope it needs.
grpc::Status CheckRigAccess(const TokenAuth& auth,
                            const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                            const v1::JobSpec& spec, const v1::HilRigs& rigs);

}  // namespace railstab::server
