// Where a sweep runs its points when the server fans out (--fanout,
// docs/deploy.md "Workers"): the server gives the sweep kind a RemotePoints
// (KindOptions::point_runner), whose attempts run one point's spec on a
// worker replica (the WorkerService's RunPoint, server/worker_fanout.h). The
// sweep (sweep_job.cc) decides what to send again and what to run here; the
// attempt only says how it ended.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "railstab/v1/result.pb.h"
#include "railstab/v1/spec.pb.h"

namespace railstab::jobs {

// How one attempt of a point on a worker ended.
struct PointAttemptResult {
  enum class Outcome {
    kRan,      // the worker ran the point to its end: files, summary, error
    kRetry,    // the attempt failed where another worker may not (a worker that died, ...)
    kRunHere,  // the attempt failed as it would on any worker (refused, no token, ...)
  };
  Outcome outcome = Outcome::kRan;
  // kRan: the files the run wrote, as the kind named them (no point prefix),
  // in the order written, each once (the last write of a name counts).
  std::vector<std::pair<std::string, std::string>> files;
  std::optional<v1::Summary> summary;  // kRan: what the kind set
  // kRan: non-empty when the run itself failed (the point's row says so);
  // otherwise: why the attempt failed.
  std::string error;
};

// What an attempt reports, on any thread but one call at a time; on_end is
// the last call.
struct PointAttemptEvents {
  std::function<void(const std::string& worker)> on_start;  // the worker runs it (its address)
  std::function<void(double fraction)> on_progress;
  std::function<void(const std::string& level, const std::string& text)> on_log;
  std::function<void(PointAttemptResult result)> on_end;
};

// A handle on an attempt: it may be destroyed at any time (the attempt goes
// on to its on_end, which must then find its receiver alive).
class PointAttempt {
 public:
  virtual ~PointAttempt() = default;
  // Asks the worker to stop; on_end follows soon (kRetry or kRunHere). Does
  // nothing once the attempt has ended.
  virtual void Cancel() = 0;
};

class RemotePoints {
 public:
  virtual ~RemotePoints() = default;
  virtual std::string target() const = 0;  // for the log: where the points go
  virtual int in_flight() const = 0;       // points outstanding at once per sweep
  virtual int attempts() const = 0;        // attempts of one point before it runs here
  // Starts one attempt of the point `spec` (already validated here).
  virtual std::unique_ptr<PointAttempt> Start(const v1::JobSpec& spec,
                                              PointAttemptEvents events) = 0;
};

}  // namespace railstab::jobs
