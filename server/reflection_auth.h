// The token on the reflection service (grpc.reflection.*). Reflection is
// served by gRPC's own plugin, which has no hook for auth, so a server
// interceptor does it: a call without the right "authorization: Bearer"
// metadata gets, instead of each answer, a ServerReflectionResponse whose
// error_response is UNAUTHENTICATED, and ends with status UNAUTHENTICATED.
// Calls of every other service pass untouched (the JobService checks the
// token itself; health stays open).
#pragma once

#include <memory>
#include <vector>

#include <grpcpp/support/server_interceptor.h>

#include "token_auth.h"

namespace railstab::server {

// The factories to give ServerBuilder::experimental().SetInterceptorCreators;
// empty when auth is off.
std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>
ReflectionAuthInterceptors(const TokenAuth& auth);

}  // namespace railstab::server
