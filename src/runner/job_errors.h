// Errors of the job layer beyond the library's (core/errors.h), and the one
// classification of any exception into a transport-neutral error code. The
// server maps ErrorCode to gRPC status codes in a single switch.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

namespace railstab::jobs {

// No job with that id.
class NotFound : public std::runtime_error {
 public:
  explicit NotFound(const std::string& message) : std::runtime_error(message) {}
};

// The request is valid but cannot be served in the job's or server's current
// state (fetch before a job finished, a job kind not available yet).
class FailedPrecondition : public std::runtime_error {
 public:
  explicit FailedPrecondition(const std::string& message) : std::runtime_error(message) {}
};

// The server is shutting down and takes no new work.
class Unavailable : public std::runtime_error {
 public:
  explicit Unavailable(const std::string& message) : std::runtime_error(message) {}
};

enum class ErrorCode {
  kInvalidArgument,
  kResourceExhausted,
  kCancelled,
  kNotFound,
  kFailedPrecondition,
  kUnavailable,
  kInternal,
};

struct ClassifiedError {
  ErrorCode code;
  std::string message;
};

// Classifies the exception (which must not be null).
ClassifiedError Classify(std::exception_ptr error);

}  // namespace railstab::jobs
