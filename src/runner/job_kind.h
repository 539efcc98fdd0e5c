// The interface of a job kind and the registry the runner finds kinds in, by
// the JobSpec's oneof case. The kinds themselves live in kinds/ (the list is
// kinds/job_kinds.h): a new kind (a vehicle simulation) is one more JobKind
// registered in DefaultJobKinds(); nothing else in the runner or the server
// changes.
#pragma once

#include <map>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/run_control.h"
#include "core/service_limits.h"
#include "core/time_series.h"
#include "railstab/v1/job_service.pb.h"
#include "railstab/v1/spec.pb.h"
#include "runner/result_files.h"

namespace railstab::jobs {

// Something a job needs besides its spec that only the submitter can give,
// e.g. the co-simulation peer of a REMOTE vehicle run (kinds/cosim_session.h).
// The runner only carries it to the job; the kind casts it to its own type.
class JobAttachment {
 public:
  virtual ~JobAttachment() = default;
};

// What a running job can do besides computing. Called on the job's thread.
class JobContext {
 public:
  virtual ~JobContext() = default;
  // Progress and cancellation, wired to the job's events and Cancel.
  virtual const RunControl& control() const = 0;
  virtual void Log(std::string_view level, std::string_view text) = 0;
  // Streams a decimated copy of the rows of `series` not streamed yet, as
  // time-history events; `total_rows` is the length the series will reach
  // (it sets the decimation). control().on_series calls this during a run.
  virtual void StreamTimeSeries(const TimeSeries& series, std::size_t total_rows) = 0;
  virtual void StreamParetoFront(const v1::ParetoFront& front) = 0;
  // Writes DATA/jobs/<id>/<name> atomically.
  virtual void WriteResultFile(std::string_view name, const FileWriter& write) = 0;
  // The job's summary; the runner writes it as summary.json (also when the
  // job is cancelled after setting it).
  virtual void SetSummary(const v1::Summary& summary) = 0;
  // What the job was submitted with (JobRunner::Submit); null when nothing,
  // or after a restart (an attachment is never stored).
  virtual JobAttachment* attachment() { return nullptr; }
  // The job's id ("" outside a runner).
  virtual std::string job_id() const { return {}; }
  // Where a result file the job writes itself, while it runs, goes
  // (DATA/jobs/<id>/<name>); empty when the context keeps no folder.
  virtual std::filesystem::path ResultPath(std::string_view /*name*/) { return {}; }
  // Publishes a job event (a HIL session's telemetry); the runner numbers
  // and stores it. May be called from any one thread at a time.
  virtual void Publish(v1::JobEvent event) { (void)event; }

  // Resumable jobs (see checkpointing_context.h). The checkpoint this job
  // saved last, when it runs again after a server restart.
  virtual std::optional<std::string> LoadCheckpoint() { return std::nullopt; }
  // Ends step `step`: stores `checkpoint` durably in one transaction with
  // `events` (payloads; a Progress payload also updates the record). The
  // default streams the Pareto fronts and keeps nothing.
  virtual void SaveCheckpoint(std::int64_t step, std::string checkpoint,
                              std::vector<v1::JobEvent> events) {
    (void)step;
    (void)checkpoint;
    for (const v1::JobEvent& event : events) {
      if (event.has_pareto_front()) StreamParetoFront(event.pareto_front());
    }
  }
};

class JobKind {
 public:
  virtual ~JobKind() = default;
  // The JobSpec oneof field it serves, e.g. "linear_simulation".
  virtual std::string_view name() const = 0;
  // Checks the whole spec without doing the work: InvalidArgument naming
  // the field, ResourceExhausted for limits, FailedPrecondition if the kind
  // cannot run here.
  virtual void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const = 0;
  // The same for a submission with an attachment; a kind that takes none
  // refuses one (FailedPrecondition).
  virtual void ValidateAttached(const v1::JobSpec& spec, const ServiceLimits& limits,
                                const JobAttachment* attachment) const;
  // Does the work. Throws Cancelled when control().cancel is set.
  virtual void Run(const v1::JobSpec& spec, const ServiceLimits& limits,
                   JobContext& context) const = 0;
};

class JobKindRegistry {
 public:
  void Add(std::unique_ptr<JobKind> kind);
  // The kind of the spec's oneof; InvalidArgument when the spec has none,
  // FailedPrecondition when no runner is registered for it.
  const JobKind& Find(const v1::JobSpec& spec) const;

 private:
  std::map<std::string, std::unique_ptr<JobKind>, std::less<>> kinds_;
};

// The oneof field name of the spec's kind ("" when unset).
std::string KindName(const v1::JobSpec& spec);

}  // namespace railstab::jobs
