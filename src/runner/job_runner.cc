#include "runner/job_runner.h"

#include <algorithm>

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "runner/checkpointing_context.h"
#include "runner/job_errors.h"

namespace railstab::jobs {
namespace {

// summary.json is the kind's own summary message, so its fields sit at the
// top level ({"y_s": ..., "phi_s": ...}). Printed as the CLI prints results
// (adapter/spec_json.h, ToJson): proto field names, every primitive field (a
// `stable: false` must not vanish), indented. The runner does not depend on
// the conversion layer, so it calls protobuf's printer itself.
void WriteSummaryJson(const std::filesystem::path& folder, const v1::Summary& summary) {
  const auto* oneof = v1::Summary::descriptor()->FindOneofByName("kind");
  const auto* field = summary.GetReflection()->GetOneofFieldDescriptor(summary, oneof);
  if (!field) return;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(
      summary.GetReflection()->GetMessage(summary, field), &json, options);
  if (!status.ok()) throw std::runtime_error("JSON printing failed: " + std::string(status.message()));
  WriteFileAtomically(folder / "summary.json", [&](std::ostream& out) { out << json << '\n'; });
}

// A checkpoint's step is a generation of an optimisation, the points done
// of a sweep.
std::string ResumeMessage(std::string_view why, std::int64_t step, const v1::JobSpec& spec) {
  if (step < 0) return fmt::format("{}; it starts again from the beginning", why);
  if (spec.has_sweep()) {
    return fmt::format("{}; it resumes after its checkpoint of {} point(s) done", why, step);
  }
  return fmt::format("{}; it resumes after its checkpoint of generation {}", why, step);
}

}  // namespace

JobRunner::JobRunner(JobStore& store, EventHub& hub, JobKindRegistry kinds, RunnerOptions options)
    : store_(store), hub_(hub), kinds_(std::move(kinds)), options_(options) {
  if (options_.workers <= 0) {
    options_.workers = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }
}

JobRunner::~JobRunner() { Drain(std::chrono::milliseconds(0)); }

std::pair<std::size_t, std::size_t> JobRunner::Recover() {
  std::size_t interrupted = 0;
  std::vector<std::shared_ptr<ActiveJob>> resumed;
  // A job the store cannot read or update is left as it is (and logged);
  // the others are recovered.
  for (const std::string& id : store_.JobIdsInState(v1::RUNNING)) {
    try {
      auto record = store_.GetJob(id);
      if (!record) continue;
      auto checkpoint = store_.GetCheckpoint(id);
      auto spec = checkpoint ? store_.GetSpec(id) : std::nullopt;
      if (checkpoint && spec) {
        auto job = std::make_shared<ActiveJob>(store_, hub_, *record, *spec);
        job->ChangeState(v1::QUEUED,
                         ResumeMessage("the server stopped while the job ran", checkpoint->step, *spec));
        resumed.push_back(std::move(job));
        continue;
      }
      ActiveJob job(store_, hub_, *record, v1::JobSpec());
      job.ChangeState(v1::INTERRUPTED, "the server stopped while the job ran; resubmit it",
                      [](v1::Job& r) { *r.mutable_finished_at() = Now(); });
      ++interrupted;
    } catch (const std::exception& e) {
      spdlog::error("job {}: cannot recover it: {}", id, e.what());
    }
  }
  std::size_t requeued = 0;
  std::lock_guard lock(mutex_);
  for (auto& job : resumed) {
    queued_[job->id()] = job;
    queue_.push_back(std::move(job));
    ++requeued;
  }
  for (const std::string& id : store_.JobIdsInState(v1::QUEUED)) {
    if (queued_.count(id)) continue;
    try {
      auto record = store_.GetJob(id);
      auto spec = store_.GetSpec(id);
      if (!record || !spec) continue;
      auto job = std::make_shared<ActiveJob>(store_, hub_, *record, *spec);
      queue_.push_back(job);
      queued_[id] = job;
      ++requeued;
    } catch (const std::exception& e) {
      spdlog::error("job {}: cannot queue it again: {}", id, e.what());
    }
  }
  return {interrupted, requeued};
}

void JobRunner::Start() {
  std::lock_guard lock(mutex_);
  for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

std::string JobRunner::NewJobId() {
  return fmt::format("{:012x}", id_random_() & 0xffff'ffff'ffffULL);
}

v1::Job JobRunner::Submit(const v1::JobSpec& spec, std::shared_ptr<JobAttachment> attachment) {
  const JobKind& kind = kinds_.Find(spec);
  kind.ValidateAttached(spec, options_.limits, attachment.get());

  std::lock_guard lock(mutex_);
  if (!accepting_) throw Unavailable("the server is shutting down and takes no new jobs");
  if (queue_.size() >= options_.max_queued) {
    throw ResourceExhausted(fmt::format(
        "the job queue is full ({} jobs waiting); retry when some have finished", queue_.size()));
  }
  v1::Job record;
  record.set_id(NewJobId());
  record.set_name(spec.name());
  record.set_kind(std::string(kind.name()));
  *record.mutable_created_at() = Now();
  auto job = ActiveJob::Create(store_, hub_, record, spec);
  job->attachment = std::move(attachment);
  queue_.push_back(job);
  queued_[job->id()] = job;
  work_available_.notify_one();
  spdlog::info("job {} queued: {} '{}'", job->id(), kind.name(), spec.name());
  return job->record();
}

v1::Job JobRunner::Cancel(const std::string& id) {
  std::shared_ptr<ActiveJob> job;
  {
    std::lock_guard lock(mutex_);
    if (auto it = running_.find(id); it != running_.end()) {
      it->second->cancel = true;
      return it->second->record();
    }
    if (auto it = queued_.find(id); it != queued_.end()) {
      job = it->second;
      queued_.erase(it);
      std::erase(queue_, job);
    }
  }
  if (job) {
    spdlog::info("job {} cancelled while queued", id);
    return job->ChangeState(v1::CANCELLED, "cancelled before it started",
                            [](v1::Job& r) { *r.mutable_finished_at() = Now(); });
  }
  auto record = store_.GetJob(id);
  if (!record) throw NotFound(fmt::format("no job with id '{}'", id));
  return *record;
}

v1::Job JobRunner::Delete(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    for (const auto* jobs : {&running_, &queued_}) {
      if (jobs->contains(id)) {
        throw FailedPrecondition(fmt::format(
            "job {} is {}: only a finished job can be deleted (cancel it first)", id,
            jobs == &running_ ? "RUNNING" : "QUEUED"));
      }
    }
  }
  auto record = store_.DeleteJob(id);
  if (!record) throw NotFound(fmt::format("no job with id '{}'", id));
  spdlog::info("job {} ({}) deleted", id, v1::JobState_Name(record->state()));
  return *record;
}

v1::Job JobRunner::EmergencyStop(const std::string& id, const std::string& reason) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = running_.find(id); it != running_.end()) {
      spdlog::warn("job {}: emergency stop{}{}", id, reason.empty() ? "" : ": ", reason);
      it->second->emergency_stop = true;
      it->second->cancel = true;
      return it->second->record();
    }
  }
  return Cancel(id);
}

void JobRunner::WorkerLoop() {
  for (;;) {
    std::shared_ptr<ActiveJob> job;
    {
      std::unique_lock lock(mutex_);
      work_available_.wait(lock, [&] { return stopping_ || (accepting_ && !queue_.empty()); });
      if (stopping_ || !accepting_) return;
      job = queue_.front();
      queue_.pop_front();
      queued_.erase(job->id());
      running_[job->id()] = job;
    }
    // Nothing escapes a worker: a job that cannot even be recorded is
    // logged, and the worker takes the next.
    try {
      RunJob(job);
    } catch (const std::exception& e) {
      RecordFailure(job, e.what());
    } catch (...) {
      RecordFailure(job, "unknown error");
    }
    {
      std::lock_guard lock(mutex_);
      running_.erase(job->id());
    }
    job_finished_.notify_all();
  }
}

void JobRunner::RecordFailure(const std::shared_ptr<ActiveJob>& job, const std::string& message) {
  try {
    job->ChangeState(v1::FAILED, message, [](v1::Job& r) {
      r.set_eta_s(0);
      *r.mutable_finished_at() = Now();
    });
    spdlog::warn("job {} FAILED: {}", job->id(), message);
  } catch (const std::exception& e) {
    const std::size_t lost = hub_.DiscardPending(job->id());
    spdlog::error("job {} failed ({}) and that cannot be stored: {}; {} event(s) not stored; "
                  "the store keeps its last stored state",
                  job->id(), message, e.what(), lost);
  }
}

void JobRunner::RunJob(const std::shared_ptr<ActiveJob>& job) {
  job->ChangeState(v1::RUNNING, "", [](v1::Job& r) { *r.mutable_started_at() = Now(); });
  RunnerJobContext runner_context(*job, store_.JobFolder(job->id()), options_.stream);
  CheckpointingJobContext context(runner_context, *job, store_);
  v1::JobState final_state = v1::SUCCEEDED;
  std::string message;
  try {
    kinds_.Find(job->spec()).Run(job->spec(), options_.limits, context);
    if (runner_context.summary()) {
      WriteSummaryJson(runner_context.folder(), *runner_context.summary());
    }
  } catch (...) {
    const ClassifiedError error = Classify(std::current_exception());
    if (error.code == ErrorCode::kCancelled) {
      final_state = job->interrupt ? v1::INTERRUPTED : v1::CANCELLED;
      message = job->interrupt ? "the server shut down while the job ran; resubmit it"
                               : "cancelled while running";
      // A job with a checkpoint is not lost by a shutdown: it waits QUEUED
      // (not terminal, so watchers and the event log stay consistent).
      if (job->interrupt) {
        if (auto checkpoint = store_.GetCheckpoint(job->id())) {
          final_state = v1::QUEUED;
          message = ResumeMessage("the server shut down while the job ran", checkpoint->step,
                                  job->spec());
        }
      }
      // Partial results (an optimisation's last complete generation).
      if (final_state == v1::CANCELLED && runner_context.summary()) {
        try {
          WriteSummaryJson(runner_context.folder(), *runner_context.summary());
        } catch (const std::exception& e) {
          spdlog::warn("job {}: cannot write summary.json: {}", job->id(), e.what());
        }
      }
    } else {
      final_state = v1::FAILED;
      message = error.message;
      // A run that failed physically keeps what it found up to then.
      if (runner_context.summary()) {
        try {
          WriteSummaryJson(runner_context.folder(), *runner_context.summary());
        } catch (const std::exception& e) {
          spdlog::warn("job {}: cannot write summary.json: {}", job->id(), e.what());
        }
      }
    }
  }
  // A store failure stops the job (through its cancel flag) and is the
  // reason it ends.
  if (const std::string store_error = job->store_error(); !store_error.empty()) {
    final_state = v1::FAILED;
    message = "the job store failed: " + store_error;
  }
  const bool keep_summary =
      runner_context.summary() && (final_state == v1::SUCCEEDED || final_state == v1::CANCELLED);
  std::vector<v1::JobEvent> events;
  if (keep_summary) *events.emplace_back().mutable_summary() = *runner_context.summary();
  v1::JobEvent& state_event = events.emplace_back();
  state_event.mutable_state_change()->set_state(final_state);
  state_event.mutable_state_change()->set_message(message);
  std::vector<v1::ResultFile> files;
  try {
    files = ListResultFiles(runner_context.folder());
  } catch (const std::exception& e) {
    spdlog::warn("job {}: cannot list its result files: {}", job->id(), e.what());
  }
  job->Commit(
      [&](v1::Job& r) {
        r.set_state(final_state);
        r.set_message(message);
        if (final_state == v1::SUCCEEDED) r.set_progress(1);
        if (keep_summary) *r.mutable_summary() = *runner_context.summary();
        r.set_eta_s(0);
        if (final_state != v1::QUEUED) *r.mutable_finished_at() = Now();
        r.mutable_result_files()->Assign(files.begin(), files.end());
      },
      std::move(events), nullptr, /*durable=*/true);
  spdlog::log(final_state == v1::FAILED ? spdlog::level::warn : spdlog::level::info,
              "job {} {}{}{}", job->id(), v1::JobState_Name(final_state),
              message.empty() ? "" : ": ", message);
}

void JobRunner::Drain(std::chrono::milliseconds grace) {
  std::vector<std::thread> workers;
  {
    std::unique_lock lock(mutex_);
    accepting_ = false;
    work_available_.notify_all();
    job_finished_.wait_for(lock, grace, [&] { return running_.empty(); });
    for (auto& [id, job] : running_) {
      job->interrupt = true;
      job->cancel = true;
    }
    stopping_ = true;
    work_available_.notify_all();
    workers.swap(workers_);
  }
  for (std::thread& worker : workers) worker.join();
}

std::size_t JobRunner::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

std::size_t JobRunner::running() const {
  std::lock_guard lock(mutex_);
  // A worker that has published its job's end but not yet returned does not
  // count: the figure agrees with the job states a client can already see.
  return static_cast<std::size_t>(std::count_if(running_.begin(), running_.end(), [](const auto& entry) {
    return entry.second->record().state() == v1::RUNNING;
  }));
}

}  // namespace railstab::jobs
