// The WorkerService (proto/railstab/v1/worker.proto) every server offers:
// evaluates a batch of PID candidates on an optimisation case for a
// coordinator started with --fanout (worker_fanout.h). The case's
// CandidateEvaluator is built once per distinct spec (the last
// kCachedCases are kept) under this server's limits; a call needs the token
// when auth is on, like the JobService.
#pragma once

#include <cstdint>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "core/service_limits.h"
#include "optimise/candidate_evaluator.h"
#include "railstab/v1/worker.grpc.pb.h"
#include "token_auth.h"

namespace railstab::server {

constexpr int kMaxWorkerBatch = 1024;  // decisions in one EvaluateBatch

// Checks a request against its case: 1..kMaxWorkerBatch decisions of
// `variables` finite values each. Returns the error (INVALID_ARGUMENT naming
// the field) or OK.
grpc::Status CheckWorkerRequest(const v1::EvaluateBatchRequest& request, int variables);

class WorkerServiceImpl final : public v1::WorkerService::Service {
 public:
  WorkerServiceImpl(ServiceLimits limits, TokenAuth auth);

  grpc::Status EvaluateBatch(grpc::ServerContext* context, const v1::EvaluateBatchRequest* request,
                             v1::EvaluateBatchResponse* response) override;

  std::uint64_t batches() const;  // evaluated so far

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
  mutable std::mutex mutex_;
  // Most recently used first; key: the spec's deterministic serialisation.
  std::list<std::pair<std::string, std::shared_future<std::shared_ptr<const Case>>>> cases_;
  std::uint64_t batches_ = 0;
};

}  // namespace railstab::server
