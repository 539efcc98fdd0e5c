// --fanout: the optimisation jobs of this server send their candidate
// batches (`batch` decisions each), and its sweeps their points, to the
// WorkerService of the servers behind one gRPC target, over one channel with client-side
// round_robin load balancing: `dns:///railstab-workers:50051` (a Kubernetes
// headless Service: one address per pod) or `ipv4:127.0.0.1:50052,...` (a
// static list). docs/deploy.md, "Workers".
//
// Batches run concurrently up to `in_flight` per job. A failed attempt
// (UNAVAILABLE: a worker that died or is unreachable, DEADLINE_EXCEEDED,
// ...) is sent again, so round_robin picks another worker; after `attempts`
// failed attempts, or at once on an answer that another worker would give
// too (INVALID_ARGUMENT, UNAUTHENTICATED, UNIMPLEMENTED, ...), the batch is
// evaluated here. The coordinator's own threads evaluate nothing else: list
// the coordinator itself in the target to have its cores work too.
// Cancelling the job cancels the batches in flight.
//
// A sweep's points (RunPoint) share the channel, the token, `in_flight`
// (points outstanding per sweep) and `attempts`; the sweep kind
// (kinds/sweep_job.cc) sends a point again when RetryOnAnotherWorker says
// so and runs it here after `attempts`. A point has no deadline (a point
// may run for hours): a worker that dies ends its calls at once, a worker
// that hangs holds its point until the sweep is cancelled.
#pragma once

#include <memory>
#include <string>

#include <grpcpp/channel.h>
#include <grpcpp/support/status.h>

#include "kinds/remote_points.h"
#include "optimise/batch_evaluation.h"
#include "railstab/v1/spec.pb.h"
#include "railstab/v1/worker.grpc.pb.h"

namespace railstab::server {

struct FanoutOptions {
  std::string target;       // empty: no fan-out
  double deadline_s = 30;   // per attempt of one batch
  int attempts = 3;         // attempts of one batch before it is evaluated here
  int in_flight = 16;       // batches outstanding per job
  int batch = 64;           // decisions per batch (the worker splits it over its cores)
  std::string ca_file;      // PEM roots: TLS to the workers; empty: plaintext
  std::string token;        // sent as 'authorization: Bearer' when non-empty
};

// Throws std::invalid_argument naming the flag for values out of range.
void CheckFanoutOptions(const FanoutOptions& options);

// An attempt that failed with `code` is worth sending to another worker.
bool RetryOnAnotherWorker(grpc::StatusCode code);

class WorkerFanout {
 public:
  explicit WorkerFanout(FanoutOptions options);
  // The batch evaluation of one job on `spec`.
  std::shared_ptr<BatchEvaluation> ForJob(const v1::Optimisation& spec) const;
  // Where the points of one sweep job run.
  std::shared_ptr<jobs::RemotePoints> ForSweep() const;
  const FanoutOptions& options() const { return options_; }

 private:
  FanoutOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::shared_ptr<v1::WorkerService::Stub> stub_;
};

}  // namespace railstab::server
