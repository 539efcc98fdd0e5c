// The one place where errors of the library and the job layer become gRPC
// status codes.
#pragma once

#include <exception>

#include <grpcpp/support/status.h>

namespace railstab::server {

grpc::Status ToStatus(std::exception_ptr error);

// Runs `work`; returns OK or the mapped status of what it threw.
template <class Work>
grpc::Status StatusOf(Work&& work) {
  try {
    work();
    return grpc::Status::OK;
  } catch (...) {
    return ToStatus(std::current_exception());
  }
}

}  // namespace railstab::server
