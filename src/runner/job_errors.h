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

// The server is shutting down and takes no new work, or its job store
// cannot be used right now.
class Unavailable : public std::runtime_error {
 public:
  explicit Unavailable(const std::string& message) : std::runtime_error(message) {}
};

// The job store failed (SQLite error such as SQLITE_BUSY or a full disk, or
// a row that does not parse). A request that meets one ends UNAVAILABLE; a
// job that meets one ends FAILED with the message when that can still be
// recorded.
class StoreError : public Unavailable {
 public:
  explicit StoreError(const std::string& message) : Unavailable(message) {}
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
