#include "worker_service.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include "adapter/spec_conversion.h"
#include "core/errors.h"
#include "optimise/batch_evaluation.h"
#include "optimise/parallel_for.h"
#include "status_mapping.h"

namespace railstab::server {
namespace {

std::string DeterministicBytes(const v1::Optimisation& spec) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    spec.SerializeToCodedStream(&coded);
  }
  return bytes;
}

jobs::KindOptions PointKindOptions(const jobs::KindOptions& kinds) {
  jobs::KindOptions options;
  options.emulator_path = kinds.emulator_path;  // no rigs, no fan-out
  return options;
}

// A point's run on this worker: progress, log lines and result files go
// to the call as they come (one Write at a time), the summary is kept.
class PointRunContext final : public jobs::JobContext {
 public:
  PointRunContext(grpc::ServerWriter<v1::RunPointReply>& writer, std::atomic<bool>& cancel)
      : writer_(writer), cancel_(cancel) {
    control_.cancel = &cancel_;
    control_.on_series = [](const TimeSeries&, std::size_t) {};  // only the files
    control_.on_progress = [this](double fraction) {
      std::lock_guard lock(mutex_);
      // At most about a hundred progress replies per point.
      if (fraction < 1 && fraction - last_progress_ < 0.01) return;
      last_progress_ = fraction;
      v1::RunPointReply reply;
      reply.set_progress(fraction);
      WriteLocked(reply);
    };
  }

  const RunControl& control() const override { return control_; }
  void Log(std::string_view level, std::string_view text) override {
    v1::RunPointReply reply;
    reply.mutable_log()->set_level(std::string(level));
    reply.mutable_log()->set_text(std::string(text));
    std::lock_guard lock(mutex_);
    WriteLocked(reply);
  }
  void StreamTimeSeries(const TimeSeries&, std::size_t) override {}  // only the files
  void StreamParetoFront(const v1::ParetoFront&) override {}
  void WriteResultFile(std::string_view name, const jobs::FileWriter& write) override {
    std::ostringstream out(std::ios::binary);
    write(out);
    const std::string bytes = std::move(out).str();
    std::lock_guard lock(mutex_);
    std::size_t at = 0;
    do {
      const std::size_t count = std::min(kPointChunkBytes, bytes.size() - at);
      v1::RunPointReply reply;
      reply.mutable_file()->set_name(std::string(name));
      reply.mutable_file()->set_first(at == 0);
      reply.mutable_file()->set_data(bytes.substr(at, count));
      WriteLocked(reply);
      at += count;
    } while (at < bytes.size());
  }
  void SetSummary(const v1::Summary& summary) override { summary_ = summary; }

  const std::optional<v1::Summary>& summary() const { return summary_; }
  void Send(const v1::RunPointReply& reply) {
    std::lock_guard lock(mutex_);
    WriteLocked(reply);
  }
  bool broken() const {
    std::lock_guard lock(mutex_);
    return broken_;
  }

 private:
  // A stream the caller left: the run is cancelled.
  void WriteLocked(const v1::RunPointReply& reply) {
    if (broken_) return;
    if (!writer_.Write(reply)) {
      broken_ = true;
      cancel_ = true;
    }
  }

  grpc::ServerWriter<v1::RunPointReply>& writer_;
  std::atomic<bool>& cancel_;
  RunControl control_;
  mutable std::mutex mutex_;
  double last_progress_ = -1;
  bool broken_ = false;
  std::optional<v1::Summary> summary_;
};

}  // namespace

grpc::Status CheckPointKind(const v1::JobSpec& spec) {
  const std::string kind = jobs::KindName(spec);
  if (kind.empty()) return {grpc::StatusCode::INVALID_ARGUMENT, "spec: names no job kind"};
  if (kind == "sweep") {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "spec.sweep: a sweep is not a point (its points run on the workers one by one)"};
  }
  if (kind == "hil_session") {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "spec.hil_session: a hil_session runs on a rig in real time, not as a point"};
  }
  if (spec.has_hil_delay_identification() && !spec.hil_delay_identification().rig().empty()) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "spec.hil_delay_identification.rig: a delay identification on a rig runs in real time "
            "on its hardware, not as a point"};
  }
  return grpc::Status::OK;
}

grpc::Status CheckWorkerRequest(const v1::EvaluateBatchRequest& request, int variables) {
  const int n = request.decisions_size();
  if (n < 1 || n > kMaxWorkerBatch) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            fmt::format("decisions: {} given, allowed 1 to {}", n, kMaxWorkerBatch)};
  }
  for (int i = 0; i < n; ++i) {
    const auto& x = request.decisions(i).x();
    if (x.size() != variables) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              fmt::format("decisions[{}].x: {} values, expected {} ({})", i, x.size(), variables,
                          variables == 6 ? "kp, ki, kd, kp_yaw, ki_yaw, kd_yaw" : "kp, ki, kd")};
    }
    for (int j = 0; j < x.size(); ++j) {
      if (!std::isfinite(x[j])) {
        return {grpc::StatusCode::INVALID_ARGUMENT,
                fmt::format("decisions[{}].x[{}]: must be finite", i, j)};
      }
    }
  }
  return grpc::Status::OK;
}

WorkerServiceImpl::WorkerServiceImpl(ServiceLimits limits, TokenAuth auth,
                                     const jobs::KindOptions& kinds)
    : limits_(limits), auth_(std::move(auth)),
      point_kinds_(jobs::DefaultJobKinds(PointKindOptions(kinds))) {}

std::uint64_t WorkerServiceImpl::batches() const {
  std::lock_guard lock(mutex_);
  return batches_;
}

std::shared_ptr<const WorkerServiceImpl::Case> WorkerServiceImpl::CaseFor(
    const v1::Optimisation& spec) {
  std::string key = DeterministicBytes(spec);
  std::promise<std::shared_ptr<const Case>> promise;
  std::shared_future<std::shared_ptr<const Case>> future;
  bool build = false;
  {
    std::lock_guard lock(mutex_);
    auto it = cases_.begin();
    while (it != cases_.end() && it->first != key) ++it;
    if (it != cases_.end()) {
      cases_.splice(cases_.begin(), cases_, it);  // most recently used first
      future = it->second;
    } else {
      future = promise.get_future().share();
      cases_.emplace_front(key, future);
      while (cases_.size() > kCachedCases) cases_.pop_back();
      build = true;
    }
  }
  if (build) {
    try {
      const OptimisationConfig config = jobs::ValidatedOptimisation("optimisation", spec, limits_);
      auto built = std::make_shared<Case>();
      built->variables = config.variables();
      built->evaluator = std::make_shared<const CandidateEvaluator>(config);
      promise.set_value(std::move(built));
    } catch (...) {
      {
        std::lock_guard lock(mutex_);
        cases_.remove_if([&](const auto& entry) { return entry.first == key; });
      }
      promise.set_exception(std::current_exception());
    }
  }
  return future.get();  // rethrows the build's error
}

grpc::Status WorkerServiceImpl::EvaluateBatch(grpc::ServerContext* context,
                                              const v1::EvaluateBatchRequest* request,
                                              v1::EvaluateBatchResponse* response) {
  if (grpc::Status status = auth_.CheckMetadata(context->client_metadata()); !status.ok()) {
    return status;
  }
  if (!request->has_optimisation()) {
    return {grpc::StatusCode::INVALID_ARGUMENT, "optimisation: required"};
  }
  std::shared_ptr<const Case> c;
  if (grpc::Status status = StatusOf([&] { c = CaseFor(request->optimisation()); });
      !status.ok()) {
    return status;
  }
  if (grpc::Status status = CheckWorkerRequest(*request, c->variables); !status.ok()) {
    return status;
  }
  const std::size_t n = static_cast<std::size_t>(request->decisions_size());
  std::vector<Decision> xs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& x = request->decisions(static_cast<int>(i)).x();
    xs[i] = {};
    for (int j = 0; j < x.size(); ++j) xs[i][static_cast<std::size_t>(j)] = x[j];
  }
  std::vector<Evaluation> out(n);
  // Chunks of kEvaluationChunk on the shared pool, as the optimiser's own
  // loop evaluates them (a candidate's result does not depend on its chunk).
  const std::size_t chunks = (n + kEvaluationChunk - 1) / kEvaluationChunk;
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (grpc::Status status = StatusOf([&] {
        ParallelFor(chunks, threads, [&](std::size_t chunk) {
          const std::size_t first = chunk * kEvaluationChunk;
          const std::size_t count = std::min(kEvaluationChunk, n - first);
          c->evaluator->EvaluateBatch(std::span<const Decision>(xs).subspan(first, count),
                                      std::span<Evaluation>(out).subspan(first, count));
        });
      });
      !status.ok()) {
    return status;
  }
  if (context->IsCancelled()) return {grpc::StatusCode::CANCELLED, "cancelled by the caller"};
  for (const Evaluation& e : out) {
    v1::WorkerEvaluation* w = response->add_evaluations();
    w->set_y_s(e.objectives[0]);
    w->set_phi_s(e.objectives[1]);
    w->set_feasible(e.feasible);
    w->set_violation(e.violation);
    w->set_unstable_poles(e.unstable_poles);
    w->set_margin_roots(e.margin_roots);
    w->set_max_stroke(e.max_stroke);
    w->set_max_coil_force(e.max_coil_force);
    w->set_exact(e.exact);
  }
  std::lock_guard lock(mutex_);
  ++batches_;
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::RunPoint(grpc::ServerContext* context,
                                         const v1::RunPointRequest* request,
                                         grpc::ServerWriter<v1::RunPointReply>* writer) {
  if (grpc::Status status = auth_.CheckMetadata(context->client_metadata()); !status.ok()) {
    return status;
  }
  if (!request->has_spec()) return {grpc::StatusCode::INVALID_ARGUMENT, "spec: required"};
  const v1::JobSpec& spec = request->spec();
  if (grpc::Status status = CheckPointKind(spec); !status.ok()) return status;
  const jobs::JobKind* kind = nullptr;
  if (grpc::Status status = StatusOf([&] {
        kind = &point_kinds_.Find(spec);
        kind->Validate(spec, limits_);
      });
      !status.ok()) {
    return status;
  }
  std::atomic<bool> cancel{false};
  // The caller's cancel (or a connection gone) cancels the run.
  std::mutex watch_mutex;
  std::condition_variable watch_wake;
  bool finished = false;
  std::thread watch([&] {
    std::unique_lock lock(watch_mutex);
    while (!watch_wake.wait_for(lock, std::chrono::milliseconds(10), [&] { return finished; })) {
      if (context->IsCancelled()) cancel = true;
    }
  });
  PointRunContext point(*writer, cancel);
  std::string error;
  bool cancelled = false;
  {
    v1::RunPointReply started;
    started.set_progress(0);
    point.Send(started);  // the point runs: the coordinator sees where
  }
  try {
    kind->Run(spec, limits_, point);
  } catch (const Cancelled&) {
    cancelled = true;
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "unknown error";
  }
  {
    std::lock_guard lock(watch_mutex);
    finished = true;
  }
  watch_wake.notify_all();
  watch.join();
  if (cancelled || cancel || point.broken()) {
    return {grpc::StatusCode::CANCELLED, "the point's run was cancelled"};
  }
  v1::RunPointReply end;
  if (point.summary()) *end.mutable_end()->mutable_summary() = *point.summary();
  end.mutable_end()->set_error(error);
  point.Send(end);
  if (point.broken()) return {grpc::StatusCode::CANCELLED, "the caller left"};
  std::lock_guard lock(mutex_);
  ++points_;
  return grpc::Status::OK;
}

std::uint64_t WorkerServiceImpl::points() const {
  std::lock_guard lock(mutex_);
  return points_;
}

}  // namespace railstab::server
