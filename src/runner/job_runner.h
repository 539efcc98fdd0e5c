// The job runner: validates and queues jobs, runs them on a bounded pool of
// worker threads, and records every change in the store and as events.
// Knows no transport; the server calls it from its RPC handlers, none of
// which waits for a job.
//
// Threads: Submit/Cancel from any thread; each job runs on one worker; its
// events go to the store on the hub's writer thread (event_hub.h). No
// exception leaves a worker: a store error fails the job (FAILED with the
// message when that can be recorded, logged otherwise) and the worker takes
// the next job. Submit and Cancel throw StoreError (UNAVAILABLE) when the
// store cannot record them.
//
// Lifecycle: Recover() (jobs left RUNNING by a crash become INTERRUPTED,
// or QUEUED again when they have a checkpoint; jobs left QUEUED are queued
// again), Start(), then Submit/Cancel from any
// thread, then Drain() on shutdown.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/service_limits.h"
#include "runner/active_job.h"
#include "runner/event_hub.h"
#include "runner/job_context.h"
#include "runner/job_kind.h"
#include "runner/job_store.h"

namespace railstab::jobs {

struct RunnerOptions {
  int workers = 0;               // 0: hardware threads
  std::size_t max_queued = 1000; // RESOURCE_EXHAUSTED beyond
  ServiceLimits limits;
  StreamOptions stream;
};

class JobRunner {
 public:
  JobRunner(JobStore& store, EventHub& hub, JobKindRegistry kinds, RunnerOptions options);
  ~JobRunner();  // Drain(0) if not done
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Returns how many jobs were marked INTERRUPTED and how many re-queued.
  std::pair<std::size_t, std::size_t> Recover();
  void Start();

  // Validates (InvalidArgument, ResourceExhausted, FailedPrecondition) and
  // queues; Unavailable while shutting down. `attachment` goes to the run
  // (JobContext::attachment); the kind must accept it.
  v1::Job Submit(const v1::JobSpec& spec, std::shared_ptr<JobAttachment> attachment = nullptr);
  // Cancels a queued job at once, asks a running one to stop (it reaches
  // CANCELLED within a second); a finished job is returned unchanged.
  v1::Job Cancel(const std::string& id);
  // As Cancel, with the run's emergency-stop flag set first (RunControl).
  v1::Job EmergencyStop(const std::string& id, const std::string& reason);

  // Deletes a finished job with its events and result files and returns it
  // as it was; FailedPrecondition (naming the state) for a queued or
  // running job, NotFound for an unknown id.
  v1::Job Delete(const std::string& id);

  // Stops taking jobs and starting queued ones; waits up to `grace` for
  // running jobs, then interrupts the rest (INTERRUPTED, or QUEUED to resume
  // at the next start when they have a checkpoint) and joins the
  // workers. Queued jobs stay QUEUED and run after the next start.
  void Drain(std::chrono::milliseconds grace);

  std::size_t queued() const;
  std::size_t running() const;
  const ServiceLimits& limits() const { return options_.limits; }

 private:
  void WorkerLoop();
  void RunJob(const std::shared_ptr<ActiveJob>& job);
  // Records the job FAILED; logs (and drops its unstored events) when even
  // that cannot be stored. Never throws.
  void RecordFailure(const std::shared_ptr<ActiveJob>& job, const std::string& message);
  std::string NewJobId();

  JobStore& store_;
  EventHub& hub_;
  const JobKindRegistry kinds_;
  RunnerOptions options_;

  mutable std::mutex mutex_;
  std::condition_variable work_available_;
  std::condition_variable job_finished_;
  std::deque<std::shared_ptr<ActiveJob>> queue_;
  std::map<std::string, std::shared_ptr<ActiveJob>> running_;
  std::map<std::string, std::shared_ptr<ActiveJob>> queued_;
  bool accepting_ = true;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
  std::mt19937_64 id_random_{std::random_device{}()};
};

}  // namespace railstab::jobs
