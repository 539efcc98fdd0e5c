#include "worker_fanout.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <list>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <grpcpp/client_context.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>
#include <spdlog/spdlog.h>

#include "core/read_file.h"
#include "optimise/parallel_for.h"

namespace railstab::server {
namespace {

constexpr int kMaxMessageBytes = 64 << 20;

std::string ReadPem(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  if (!bytes) throw std::invalid_argument("--fanout-ca: cannot read " + path);
  return std::move(*bytes);
}

class FanoutBatches final : public BatchEvaluation {
 public:
  FanoutBatches(const FanoutOptions& options, std::shared_ptr<v1::WorkerService::Stub> stub,
                const v1::Optimisation& spec)
      : options_(options), stub_(std::move(stub)), spec_(spec) {}

  void EvaluateAll(const CandidateEvaluator& local, std::span<const Decision> xs,
                   std::span<Evaluation> out, const RunControl& control) override;

  BatchEvaluationStats stats() const override {
    BatchEvaluationStats s;
    s.remote_batches = remote_.load();
    s.resent_batches = resent_.load();
    s.local_batches = local_.load();
    s.decisions = decisions_.load();
    return s;
  }

  std::string description() const override {
    std::lock_guard lock(error_mutex_);
    return fmt::format("fan-out to {}: {} batches evaluated by workers, {} re-sent, {} evaluated "
                       "locally{}",
                       options_.target, remote_.load(), resent_.load(), local_.load(),
                       first_error_.empty() ? "" : "; first failure: " + first_error_);
  }

 private:
  struct Call {
    std::size_t chunk = 0;
    int attempt = 0;
    grpc::ClientContext context;
    v1::EvaluateBatchRequest request;
    v1::EvaluateBatchResponse response;
    grpc::Status status;
  };

  void NoteError(const grpc::Status& status) {
    std::lock_guard lock(error_mutex_);
    if (first_error_.empty()) {
      first_error_ = fmt::format("{} ({})", status.error_message(),
                                 static_cast<int>(status.error_code()));
    }
  }

  const FanoutOptions options_;
  const std::shared_ptr<v1::WorkerService::Stub> stub_;
  const v1::Optimisation spec_;
  std::atomic<std::uint64_t> remote_{0}, resent_{0}, local_{0}, decisions_{0};
  mutable std::mutex error_mutex_;
  std::string first_error_;
};

void FanoutBatches::EvaluateAll(const CandidateEvaluator& local, std::span<const Decision> xs,
                                std::span<Evaluation> out, const RunControl& control) {
  const std::size_t n = xs.size();
  const std::size_t size = static_cast<std::size_t>(options_.batch);
  const std::size_t chunks = (n + size - 1) / size;
  auto first_of = [size](std::size_t chunk) { return chunk * size; };
  auto count_of = [&](std::size_t chunk) { return std::min(size, n - first_of(chunk)); };

  std::mutex mutex;
  std::condition_variable wake;
  std::deque<Call*> finished;   // guarded by mutex
  std::list<std::unique_ptr<Call>> live;  // this thread only
  std::deque<std::pair<std::size_t, int>> pending;  // chunk, attempts made
  std::deque<std::size_t> here;  // chunks to evaluate locally
  for (std::size_t c = 0; c < chunks; ++c) pending.emplace_back(c, 0);
  std::size_t remaining = chunks;

  auto start = [&](std::size_t chunk, int attempt) {
    auto call = std::make_unique<Call>();
    call->chunk = chunk;
    call->attempt = attempt;
    *call->request.mutable_optimisation() = spec_;
    for (std::size_t i = first_of(chunk); i < first_of(chunk) + count_of(chunk); ++i) {
      auto* d = call->request.add_decisions()->mutable_x();
      for (int j = 0; j < (spec_.separate_gains() ? 6 : 3); ++j) d->Add(xs[i][j]);
    }
    call->context.set_deadline(std::chrono::system_clock::now() +
                               std::chrono::microseconds(
                                   static_cast<std::int64_t>(options_.deadline_s * 1e6)));
    if (!options_.token.empty()) {
      call->context.AddMetadata("authorization", "Bearer " + options_.token);
    }
    Call* raw = call.get();
    live.push_back(std::move(call));
    stub_->async()->EvaluateBatch(&raw->context, &raw->request, &raw->response,
                                  [&mutex, &wake, &finished, raw](grpc::Status status) {
                                    std::lock_guard lock(mutex);
                                    raw->status = std::move(status);
                                    finished.push_back(raw);
                                    wake.notify_one();
                                  });
  };
  auto retire = [&](Call* call) {
    live.remove_if([call](const std::unique_ptr<Call>& c) { return c.get() == call; });
  };
  // Every call started has finished (its callback ran) before this returns.
  auto drain = [&] {
    for (auto& call : live) call->context.TryCancel();
    std::unique_lock lock(mutex);
    while (!live.empty()) {
      wake.wait(lock, [&] { return !finished.empty(); });
      while (!finished.empty()) {
        Call* call = finished.front();
        finished.pop_front();
        retire(call);
      }
    }
  };

  try {
    while (remaining > 0) {
      control.ThrowIfCancelled();
      while (live.size() < static_cast<std::size_t>(options_.in_flight) && !pending.empty()) {
        start(pending.front().first, pending.front().second);
        pending.pop_front();
      }
      if (!here.empty()) {
        const std::size_t chunk = here.front();
        here.pop_front();
        // Here: in chunks of kEvaluationChunk on this server's pool.
        const std::size_t first = first_of(chunk), count = count_of(chunk);
        const std::size_t parts = (count + kEvaluationChunk - 1) / kEvaluationChunk;
        ParallelFor(parts, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
                    [&](std::size_t part) {
                      control.ThrowIfCancelled();
                      const std::size_t at = first + part * kEvaluationChunk;
                      const std::size_t m = std::min(kEvaluationChunk, first + count - at);
                      local.EvaluateBatch(xs.subspan(at, m), out.subspan(at, m));
                    });
        ++local_;
        --remaining;
        continue;
      }
      std::deque<Call*> done;
      {
        std::unique_lock lock(mutex);
        wake.wait_for(lock, std::chrono::milliseconds(20), [&] { return !finished.empty(); });
        done.swap(finished);
      }
      for (Call* call : done) {
        const std::size_t chunk = call->chunk;
        const std::size_t count = count_of(chunk);
        grpc::Status status = call->status;
        if (status.ok() && call->response.evaluations_size() != static_cast<int>(count)) {
          status = {grpc::StatusCode::INTERNAL,
                    fmt::format("{} evaluations for {} decisions",
                                call->response.evaluations_size(), count)};
        }
        if (status.ok()) {
          for (std::size_t j = 0; j < count; ++j) {
            const v1::WorkerEvaluation& w = call->response.evaluations(static_cast<int>(j));
            Evaluation& e = out[first_of(chunk) + j];
            e.objectives = {w.y_s(), w.phi_s()};
            e.feasible = w.feasible();
            e.violation = w.violation();
            e.unstable_poles = w.unstable_poles();
            e.margin_roots = w.margin_roots();
            e.max_stroke = w.max_stroke();
            e.max_coil_force = w.max_coil_force();
            e.exact = w.exact();
          }
          ++remote_;
          --remaining;
        } else {
          NoteError(status);
          if (RetryOnAnotherWorker(status.error_code()) && call->attempt + 1 < options_.attempts) {
            pending.emplace_front(chunk, call->attempt + 1);
            ++resent_;
          } else {
            here.push_back(chunk);
          }
          spdlog::debug("fan-out batch {} attempt {}: {}", chunk, call->attempt + 1,
                        status.error_message());
        }
        retire(call);
      }
    }
  } catch (...) {
    drain();
    throw;
  }
  decisions_ += n;
}

// One attempt of a sweep point: a RunPoint call, its replies gathered until
// RunPointEnd. Held by its handle and, until OnDone has called on_end, by
// itself; ClientContext::TryCancel does nothing once the call is done.
class PointCall final : public grpc::ClientReadReactor<v1::RunPointReply> {
 public:
  PointCall(const std::string& token, const v1::JobSpec& spec, jobs::PointAttemptEvents events)
      : events_(std::move(events)) {
    *request_.mutable_spec() = spec;
    if (!token.empty()) context_.AddMetadata("authorization", "Bearer " + token);
  }

  static std::shared_ptr<PointCall> Start(v1::WorkerService::Stub& stub, const std::string& token,
                                          const v1::JobSpec& spec,
                                          jobs::PointAttemptEvents events) {
    auto call = std::make_shared<PointCall>(token, spec, std::move(events));
    call->self_ = call;
    stub.async()->RunPoint(&call->context_, &call->request_, call.get());
    call->StartRead(&call->reply_);
    call->StartCall();
    return call;
  }

  void Cancel() { context_.TryCancel(); }

  void OnReadDone(bool ok) override {
    if (!ok) return;  // OnDone follows
    if (!started_) {
      started_ = true;
      if (events_.on_start) events_.on_start(context_.peer());
    }
    switch (reply_.reply_case()) {
      case v1::RunPointReply::kProgress:
        if (events_.on_progress) events_.on_progress(reply_.progress());
        break;
      case v1::RunPointReply::kLog:
        if (events_.on_log) events_.on_log(reply_.log().level(), reply_.log().text());
        break;
      case v1::RunPointReply::kFile: {
        const v1::RunPointFileChunk& chunk = reply_.file();
        if (chunk.first()) {
          std::erase_if(files_, [&](const auto& f) { return f.first == chunk.name(); });
          files_.emplace_back(chunk.name(), chunk.data());
        } else if (!files_.empty() && files_.back().first == chunk.name()) {
          files_.back().second += chunk.data();
        } else if (protocol_error_.empty()) {
          protocol_error_ = "a chunk of " + chunk.name() + " before its first";
        }
        break;
      }
      case v1::RunPointReply::kEnd:
        ended_ = true;
        if (reply_.end().has_summary()) summary_ = reply_.end().summary();
        error_ = reply_.end().error();
        break;
      default:
        break;
    }
    StartRead(&reply_);
  }

  void OnDone(const grpc::Status& status) override {
    jobs::PointAttemptResult result;
    using Outcome = jobs::PointAttemptResult::Outcome;
    if (status.ok() && ended_ && protocol_error_.empty()) {
      result.outcome = Outcome::kRan;
      result.files = std::move(files_);
      result.summary = std::move(summary_);
      result.error = std::move(error_);
    } else if (status.ok()) {
      result.outcome = Outcome::kRetry;  // as INTERNAL
      result.error = protocol_error_.empty() ? "the worker's replies ended before RunPointEnd"
                                             : protocol_error_;
    } else {
      result.outcome =
          RetryOnAnotherWorker(status.error_code()) ? Outcome::kRetry : Outcome::kRunHere;
      result.error =
          fmt::format("{} ({})", status.error_message(), static_cast<int>(status.error_code()));
    }
    const std::shared_ptr<PointCall> self = std::move(self_);  // this lives to the end
    events_.on_end(std::move(result));
  }

 private:
  jobs::PointAttemptEvents events_;
  std::shared_ptr<PointCall> self_;
  grpc::ClientContext context_;
  v1::RunPointRequest request_;
  v1::RunPointReply reply_;
  bool started_ = false, ended_ = false;
  std::vector<std::pair<std::string, std::string>> files_;
  std::optional<v1::Summary> summary_;
  std::string error_, protocol_error_;
};

class PointHandle final : public jobs::PointAttempt {
 public:
  explicit PointHandle(std::shared_ptr<PointCall> call) : call_(std::move(call)) {}
  void Cancel() override { call_->Cancel(); }

 private:
  std::shared_ptr<PointCall> call_;
};

class FanoutPoints final : public jobs::RemotePoints {
 public:
  FanoutPoints(const FanoutOptions& options, std::shared_ptr<v1::WorkerService::Stub> stub)
      : options_(options), stub_(std::move(stub)) {}

  std::string target() const override { return options_.target; }
  int in_flight() const override { return options_.in_flight; }
  int attempts() const override { return options_.attempts; }

  std::unique_ptr<jobs::PointAttempt> Start(const v1::JobSpec& spec,
                                            jobs::PointAttemptEvents events) override {
    return std::make_unique<PointHandle>(
        PointCall::Start(*stub_, options_.token, spec, std::move(events)));
  }

 private:
  const FanoutOptions options_;
  const std::shared_ptr<v1::WorkerService::Stub> stub_;
};

}  // namespace

void CheckFanoutOptions(const FanoutOptions& options) {
  if (!(options.deadline_s > 0 && options.deadline_s <= 86400)) {
    throw std::invalid_argument(
        fmt::format("--fanout-deadline: {} s, allowed (0, 86400]", options.deadline_s));
  }
  if (options.attempts < 1 || options.attempts > 100) {
    throw std::invalid_argument(
        fmt::format("--fanout-attempts: {}, allowed 1 to 100", options.attempts));
  }
  if (options.batch < 1 || options.batch > 1024) {
    throw std::invalid_argument(fmt::format("--fanout-batch: {}, allowed 1 to 1024", options.batch));
  }
  if (options.in_flight < 1 || options.in_flight > 4096) {
    throw std::invalid_argument(
        fmt::format("--fanout-in-flight: {}, allowed 1 to 4096", options.in_flight));
  }
}

bool RetryOnAnotherWorker(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::ABORTED:
    case grpc::StatusCode::CANCELLED:  // the worker shutting down
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNKNOWN:
      return true;
    default:  // INVALID_ARGUMENT, UNAUTHENTICATED, UNIMPLEMENTED, ...: the same anywhere
      return false;
  }
}

WorkerFanout::WorkerFanout(FanoutOptions options) : options_(std::move(options)) {
  CheckFanoutOptions(options_);
  grpc::ChannelArguments args;
  args.SetServiceConfigJSON(R"({"loadBalancingConfig":[{"round_robin":{}}]})");
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  args.SetMaxSendMessageSize(kMaxMessageBytes);
  // A worker that went away is tried again soon, not after minutes.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 200);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 5000);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (options_.ca_file.empty()) {
    credentials = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadPem(options_.ca_file);
    credentials = grpc::SslCredentials(ssl);
  }
  channel_ = grpc::CreateCustomChannel(options_.target, credentials, args);
  stub_ = v1::WorkerService::NewStub(channel_);
}

std::shared_ptr<BatchEvaluation> WorkerFanout::ForJob(const v1::Optimisation& spec) const {
  return std::make_shared<FanoutBatches>(options_, stub_, spec);
}

std::shared_ptr<jobs::RemotePoints> WorkerFanout::ForSweep() const {
  return std::make_shared<FanoutPoints>(options_, stub_);
}

}  // namespace railstab::server
