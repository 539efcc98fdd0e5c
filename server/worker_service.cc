#include "worker_service.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <fmt/format.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include "adapter/spec_conversion.h"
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

}  // namespace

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

WorkerServiceImpl::WorkerServiceImpl(ServiceLimits limits, TokenAuth auth)
    : limits_(limits), auth_(std::move(auth)) {}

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

}  // namespace railstab::server
