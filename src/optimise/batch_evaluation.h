// Where an optimisation evaluates its candidates. By default PidOptimisation
// evaluates them on the process-wide pool (parallel_for.h) in chunks of
// kEvaluationChunk through CandidateEvaluator::EvaluateBatch; a
// BatchEvaluation given to it (PidOptimisation::SetBatchEvaluation) takes
// over the whole list of a generation instead, e.g. to fan the chunks out to
// worker replicas (server/worker_fanout.h, docs/deploy.md "Workers").
//
// Whatever it does, out[i] must be bit for bit what `local.Evaluate(xs[i])`
// gives: a candidate's evaluation depends on its decision alone, so the
// optimisation's result stays a function of its seed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "core/run_control.h"
#include "optimise/candidate_evaluator.h"

namespace railstab {

// Candidates evaluated together (the time-domain objectives across SIMD
// lanes): the pool's task and the fan-out's batch.
constexpr std::size_t kEvaluationChunk = 16;

struct BatchEvaluationStats {
  std::uint64_t remote_batches = 0;  // batches a worker evaluated
  std::uint64_t resent_batches = 0;  // sent again after a failed attempt
  std::uint64_t local_batches = 0;   // evaluated here after the attempts failed
  std::uint64_t decisions = 0;       // candidates evaluated in all
};

class BatchEvaluation {
 public:
  virtual ~BatchEvaluation() = default;
  // Evaluates xs[i] into out[i] (same sizes). `local` is the case's own
  // evaluator, for whatever is evaluated here. Throws Cancelled when
  // `control` asks to stop (nothing of this call still runs by then).
  virtual void EvaluateAll(const CandidateEvaluator& local, std::span<const Decision> xs,
                           std::span<Evaluation> out, const RunControl& control) = 0;
  virtual BatchEvaluationStats stats() const = 0;
  // Where the batches go, for the job's log.
  virtual std::string description() const = 0;
};

}  // namespace railstab
