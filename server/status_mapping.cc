#include "status_mapping.h"

#include <spdlog/spdlog.h>

#include "runner/job_errors.h"

namespace railstab::server {

grpc::Status ToStatus(std::exception_ptr error) {
  const jobs::ClassifiedError e = jobs::Classify(error);
  switch (e.code) {
    case jobs::ErrorCode::kInvalidArgument:
      return {grpc::StatusCode::INVALID_ARGUMENT, e.message};
    case jobs::ErrorCode::kResourceExhausted:
      return {grpc::StatusCode::RESOURCE_EXHAUSTED, e.message};
    case jobs::ErrorCode::kCancelled:
      return {grpc::StatusCode::CANCELLED, e.message};
    case jobs::ErrorCode::kNotFound:
      return {grpc::StatusCode::NOT_FOUND, e.message};
    case jobs::ErrorCode::kFailedPrecondition:
      return {grpc::StatusCode::FAILED_PRECONDITION, e.message};
    case jobs::ErrorCode::kUnavailable:
      return {grpc::StatusCode::UNAVAILABLE, e.message};
    case jobs::ErrorCode::kInternal:
      break;
  }
  spdlog::error("internal error: {}", e.message);
  return {grpc::StatusCode::INTERNAL, e.message};
}

}  // namespace railstab::server
