// Errors that the library raises for bad input and exceeded limits.
//
// Three tiers, as in Drake: internal invariants are asserts; bad input from a
// user is an InvalidArgument naming the field path (e.g.
// "linear_simulation.bogie.frame_mass must be > 0, got -3"); a request beyond
// the server's limits is a ResourceExhausted. The transport layer maps these
// two types to status codes in one place.
#pragma once

#include <stdexcept>
#include <string>

namespace railstab {

class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& message)
      : std::invalid_argument(message) {}
};

class ResourceExhausted : public std::runtime_error {
 public:
  explicit ResourceExhausted(const std::string& message)
      : std::runtime_error(message) {}
};

// A computation that cannot give a trustworthy answer: a non-finite matrix,
// an eigen solver that did not converge, a plant the code has no loop for.
// A job that meets one fails with its message; nothing is reported as a
// result.
class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& message) : std::runtime_error(message) {}
};

// Raised inside a run when its RunControl asks it to stop.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace railstab
