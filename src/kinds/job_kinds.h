// The job kinds of railstab, one class each (runner/job_kind.h is their
// interface): they convert the spec (adapter/), run the library and write
// the results.
#pragma once

#include <functional>
#include <memory>

#include "kinds/remote_points.h"
#include "optimise/batch_evaluation.h"
#include "railstab/v1/spec.pb.h"
#include "runner/job_kind.h"

namespace railstab::jobs {

// What the server gives the kinds besides the spec.
struct KindOptions {
  v1::HilRigs hil_rigs;        // --hil-rigs
  std::string emulator_path;   // railstab-actuator-emulator for EMULATOR rigs; empty: found next to the server
  // --fanout: where an optimisation on `spec` evaluates its candidates
  // (server/worker_fanout.h); empty: on this server's pool.
  std::function<std::shared_ptr<BatchEvaluation>(const v1::Optimisation& spec)> fanout;
  // --fanout: where a sweep runs its points (server/worker_fanout.h), one
  // RemotePoints per sweep job; empty: one after the other on this server.
  std::function<std::shared_ptr<RemotePoints>()> point_runner;
};

std::unique_ptr<JobKind> MakeLinearSimulationJob();
std::unique_ptr<JobKind> MakeLinearAnalysisJob();
std::unique_ptr<JobKind> MakeOptimisationJob(const KindOptions& options = {});
std::unique_ptr<JobKind> MakeVehicleSimulationJob();
std::unique_ptr<JobKind> MakeVehicleAnalysisJob();
std::unique_ptr<JobKind> MakeActuatorStudyJob();
std::unique_ptr<JobKind> MakeDelayIdentificationJob(const KindOptions& options);
std::unique_ptr<JobKind> MakeHilSessionJob(const KindOptions& options);
// The base spec (any kind above but hil_session) once per point.
std::unique_ptr<JobKind> MakeSweepJob(const KindOptions& options);

// Every kind above, for the server's runner.
JobKindRegistry DefaultJobKinds(const KindOptions& options = {});

}  // namespace railstab::jobs
