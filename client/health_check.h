// A client of the standard gRPC health checking protocol
// (grpc.health.v1.Health/Check), with hand-encoded messages so that no
// health .proto is needed: the request is an empty HealthCheckRequest (the
// whole server), the response field 1 is the serving status.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include <grpcpp/channel.h>

namespace railstab::client {

enum class Health { kServing, kNotServing, kUnreachable };

// `detail` gets the RPC error when unreachable.
Health CheckHealth(const std::shared_ptr<grpc::Channel>& channel,
                   std::chrono::milliseconds timeout, std::string* detail = nullptr);

}  // namespace railstab::client
