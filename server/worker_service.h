// The WorkerService (proto/railstab/v1/worker.proto) every server offers:
// evaluates a batch of PID candidates on an optimisation case, or runs one
// point of a sweep, for a coordinator started with --fanout
// (worker_fanout.h). The case's CandidateEvaluator is built once per
// distinct spec (the last kCachedCases are kept) under this server's
// limits; a point runs on the handler's thread through this server's own
// job kinds, without fan-out and without rigs, beside (not counted in) the
// runner's --workers. A call needs the token when auth is on, like the
// JobService.
#pragma once

#include <cstdint>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "core/service_limits.h"
#include "kinds/job_kinds.h"
#include "optimise/candidate_evaluator.h"
#include "railstab/v1/worker.grpc.pb.h"
#include "token_auth.h"

namespace railstab::server {

constexpr int kMaxWorkerBatch = 1024;  // decisions in one EvaluateBatch
constexpr std::size_t kPointChunkBytes = 1 << 20;  // bytes of a result file per RunPoint reply

// Checks a request against its case: 1..kMaxWorkerBatch decisions of
// `variables` finite values each. Returns the error (INVALID_ARGUMENT naming
// the field) or OK.
grpc::Status CheckWorkerRequest(const v1::EvaluateBatchRequest& request, int variables);
// A spec that is never a sweep's point (none, a sweep, a hil_session, a
// delay identification on a rig): INVALID_ARGUMENT naming the field; or OK.
grpc::Status CheckPointKind(const v1::JobSpec& spec);

class WorkerServiceImpl final : public v1::WorkerService::Service {
 public:
  // `kinds`: this server's kind options; the points run without its rigs
  // and its fan-out.
  WorkerServiceImpl(ServiceLimits limits, TokenAuth auth, const jobs::KindOptions& kinds = {});

  grpc::Status EvaluateBatch(grpc::ServerContext* context, const v1::EvaluateBatchRequest* request,
                             v1::EvaluateBatchResponse* response) override;
  grpc::Status RunPoint(grpc::ServerContext* context, const v1::RunPointRequest* request,
                        grpc::ServerWriter<v1::RunPointReply>* writer) override;

  std::uint64_t batches() const;  // evaluated so far
  std::uint64_t points() const;   // run to their end so far

 private:
  struct Case {
    std::shared_ptr<const CandidateEvaluator> evaluator;
    int variables = 3;
  };
  static constexpr std::size_t kCachedCases = 4;
  // The case of `spec`, built on first use (one build per spec even when
  // calls arrive together). Throws InvalidArgument/ResourceExhausted.
  std::shared_ptr<const Case> CaseFor(const v1::Optimisation& spec);

  const ServiceLimits limits_;
  const TokenAuth auth_;
  const jobs::JobKindRegistry point_kinds_;
  mutable std::mutex mutex_;
  // Most recently used first; key: the spec's deterministic serialisation.
  std::list<std::pair<std::string, std::shared_future<std::shared_ptr<const Case>>>> cases_;
  std::uint64_t batches_ = 0;
  std::uint64_t points_ = 0;
};

}  // namespace railstab::server
