// Scale-out (--fanout, docs/deploy.md "Workers"): three real servers on
// loopback, a coordinator fanning its optimisation batches out to two
// workers. The result is the single server's bit for bit; a worker killed
// (SIGKILL) mid-run has its batches re-sent and the job still succeeds with
// the same result; a cancel stops the fan-out; the WorkerService refuses bad
// requests by field and requires the token when auth is on.
#include <limits>
#include <regex>
#include <string>

#include <fmt/format.h>
#include <grpcpp/create_channel.h>
#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "harness.h"
#include "railstab/v1/worker.grpc.pb.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

using namespace std::chrono_literals;

// 64 x 10 on 120 s cases: about half a second per generation on two cores,
// so a worker killed after a generation's event dies with batches in flight
// (--fanout-batch 16: about four batches per generation, two per worker).
const std::string kSpec =
    R"({"name": "fan-out optimisation", "optimisation": {"case": {"duration": 120,
        "track": {"harmonics": 500}}, "population": 64, "generations": 10, "seed": 9}})";

struct RunResult {
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;
  std::string pareto, validation;
  v1::OptimisationSummary summary;
  std::vector<std::string> logs;
};

RunResult Collect(client::Connection& connection, const std::string& id,
                  const std::vector<v1::JobEvent>& events) {
  RunResult r;
  if (!events.empty() && events.back().has_state_change()) {
    r.state = events.back().state_change().state();
  }
  for (const auto& e : events) {
    if (e.has_log()) r.logs.push_back(e.log().text());
  }
  const auto out = MakeTempDir("fanout-fetch");
  client::FetchResults(connection, id, out);
  r.pareto = ReadText(out / "pareto.csv");
  jobs::ParseJson("summary.json", ReadText(out / "summary.json"), &r.summary);
  return r;
}

RunResult RunJob(const ServerProcess& server, const std::string& spec) {
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, spec);
  return Collect(connection, job.id(), CollectEvents(connection, job.id()));
}

// The single-server result, computed once for the suite.
const RunResult& Reference() {
  static const RunResult reference = [] {
    ServerProcess server(MakeTempDir("fanout-reference"), {"--workers", "1"});
    return RunJob(server, kSpec);
  }();
  return reference;
}

void ExpectSameResult(const RunResult& a, const RunResult& b) {
  EXPECT_GT(a.pareto.size(), 30u);
  EXPECT_EQ(a.pareto, b.pareto);  // the same text, every column
  EXPECT_EQ(a.summary.selected().SerializeAsString(), b.summary.selected().SerializeAsString());
  EXPECT_EQ(a.summary.evaluations(), b.summary.evaluations());
  EXPECT_EQ(a.summary.hypervolume(), b.summary.hypervolume());  // bit for bit
  EXPECT_EQ(a.summary.pareto_points(), b.summary.pareto_points());
  EXPECT_EQ(a.summary.generations(), b.summary.generations());
}

struct FanoutCounts {
  bool found = false;
  long remote = 0, resent = 0, local = 0;
};

FanoutCounts CountsFromLog(const std::vector<std::string>& logs) {
  const std::regex pattern(
      "fan-out to .*: ([0-9]+) batches evaluated by workers, ([0-9]+) re-sent, ([0-9]+) "
      "evaluated locally");
  FanoutCounts c;
  for (const auto& line : logs) {
    std::smatch m;
    if (std::regex_search(line, m, pattern)) {
      c.found = true;
      c.remote = std::stol(m[1]);
      c.resent = std::stol(m[2]);
      c.local = std::stol(m[3]);
    }
  }
  return c;
}

std::string Target(const ServerProcess& a, const ServerProcess& b) {
  return "ipv4:" + a.address() + "," + b.address();
}

TEST(ServiceFanout, ThreeServersGiveTheSingleServerResult) {
  const RunResult& reference = Reference();
  ASSERT_EQ(reference.state, v1::SUCCEEDED);
  ServerProcess w1(MakeTempDir("fanout-w1")), w2(MakeTempDir("fanout-w2"));
  ServerProcess coordinator(MakeTempDir("fanout-coordinator"),
                            {"--workers", "1", "--fanout", Target(w1, w2), "--fanout-batch", "16"});
  const RunResult fanned = RunJob(coordinator, kSpec);
  ASSERT_EQ(fanned.state, v1::SUCCEEDED);
  ExpectSameResult(fanned, reference);
  const FanoutCounts counts = CountsFromLog(fanned.logs);
  ASSERT_TRUE(counts.found) << "no fan-out line in the job's log";
  EXPECT_GT(counts.remote, 0);
  EXPECT_EQ(counts.local, 0);
  EXPECT_EQ(counts.resent, 0);
}

// The kill is meant to land while generation 2's batches are in flight on
// both workers. A worker evaluates its batch in milliseconds, though, and the
// Progress event reaches the test through the watch stream: on a loaded
// machine the killed worker can already be idle, and the batches then go to
// the other one without a failure (once in CI). Such an attempt did not test
// the resend; it is void and is run again, at most 4 times. Every attempt
// must still give the single server's result.
TEST(ServiceFanout, WorkerKilledMidRunHasItsBatchesResent) {
  const RunResult& reference = Reference();
  ASSERT_EQ(reference.state, v1::SUCCEEDED);
  constexpr int kAttempts = 4;
  int attempt = 0;
  for (; attempt < kAttempts; ++attempt) {
    const std::string tag = fmt::format("fanout-kill{}-", attempt);
    ServerProcess w1(MakeTempDir(tag + "w1")), w2(MakeTempDir(tag + "w2"));
    ServerProcess coordinator(MakeTempDir(tag + "coordinator"),
                              {"--workers", "1", "--fanout", Target(w1, w2), "--fanout-batch", "16"});
    auto connection = coordinator.Connect();
    const v1::Job job = SubmitJson(connection, kSpec);
    // The Progress event of generation 1 is committed as generation 2's
    // batches go out.
    std::vector<v1::JobEvent> events;
    int progress = 0;
    ASSERT_TRUE(WatchUntil(
        connection, job.id(),
        [&](const v1::JobEvent& e) { return e.has_progress() && ++progress == 2; }, 120s, &events));
    w1.Kill();
    const auto rest = CollectEvents(connection, job.id(), events.back().sequence() + 1);
    events.insert(events.end(), rest.begin(), rest.end());
    ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
    const RunResult fanned = Collect(connection, job.id(), events);
    ExpectSameResult(fanned, reference);
    const FanoutCounts counts = CountsFromLog(fanned.logs);
    ASSERT_TRUE(counts.found) << "no fan-out line in the job's log";
    EXPECT_GT(counts.remote, 0);
    EXPECT_FALSE(w1.Running());
    if (counts.resent > 0) break;
  }
  EXPECT_LT(attempt, kAttempts) << "in " << kAttempts << " attempts the kill never found a batch in flight "
                                << "on the killed worker";
}

TEST(ServiceFanout, AllWorkersGoneEvaluatesLocallyWithTheSameResult) {
  const RunResult& reference = Reference();
  ASSERT_EQ(reference.state, v1::SUCCEEDED);
  // Nothing listens on these ports: every attempt fails UNAVAILABLE.
  ServerProcess gone(MakeTempDir("fanout-gone"));
  const std::string target = "ipv4:" + gone.address();
  gone.Kill();
  ServerProcess coordinator(MakeTempDir("fanout-local"),
                            {"--workers", "1", "--fanout", target, "--fanout-attempts", "2"});
  const RunResult fanned = RunJob(coordinator, kSpec);
  ASSERT_EQ(fanned.state, v1::SUCCEEDED);
  ExpectSameResult(fanned, reference);
  const FanoutCounts counts = CountsFromLog(fanned.logs);
  ASSERT_TRUE(counts.found);
  EXPECT_EQ(counts.remote, 0);
  EXPECT_GT(counts.local, 0);
  EXPECT_EQ(counts.resent, counts.local);  // one re-send per batch, then here
}

TEST(ServiceFanout, CancelStopsTheFanOutAndKeepsTheLastGeneration) {
  ServerProcess w1(MakeTempDir("fanout-cancel-w1"));
  ServerProcess coordinator(MakeTempDir("fanout-cancel-coordinator"),
                            {"--workers", "1", "--fanout", "ipv4:" + w1.address()});
  auto connection = coordinator.Connect();
  const v1::Job job = SubmitJson(connection, kSpec);
  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(WatchUntil(
      connection, job.id(), [](const v1::JobEvent& e) { return e.has_progress(); }, 120s,
      &events));
  client::CancelJob(connection, job.id());
  const auto rest = CollectEvents(connection, job.id(), events.back().sequence() + 1);
  events.insert(events.end(), rest.begin(), rest.end());
  ExpectCompleteHistory(events, 1, v1::CANCELLED);
  const v1::Job done = client::GetJob(connection, job.id());
  EXPECT_FALSE(done.summary().optimisation().complete());
  EXPECT_LT(done.summary().optimisation().generations(), 10u);
  // The worker still serves: nothing of the cancelled job holds it.
  ServerProcess c2(MakeTempDir("fanout-cancel-c2"),
                   {"--workers", "1", "--fanout", "ipv4:" + w1.address()});
  auto c2_connection = c2.Connect();
  const v1::Job small = SubmitJson(c2_connection, R"({"optimisation": {"case": {"duration": 1},
      "population": 16, "generations": 1, "seed": 3}})");
  ExpectCompleteHistory(CollectEvents(c2_connection, small.id()), 1, v1::SUCCEEDED);
}

std::unique_ptr<v1::WorkerService::Stub> WorkerStub(const ServerProcess& server) {
  return v1::WorkerService::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
}

v1::EvaluateBatchRequest SmallRequest() {
  v1::JobSpec spec = jobs::ParseJobSpecJson(
      R"({"optimisation": {"case": {"duration": 1}, "population": 16, "generations": 1}})");
  v1::EvaluateBatchRequest request;
  *request.mutable_optimisation() = spec.optimisation();
  for (double kp : {0.0, 10.0, 50.0}) {
    auto* d = request.add_decisions();
    d->add_x(kp);
    d->add_x(1.0);
    d->add_x(2.0);
  }
  return request;
}

TEST(ServiceFanout, WorkerServiceRefusesBadRequestsByField) {
  ServerProcess server(MakeTempDir("fanout-bad"));
  auto stub = WorkerStub(server);
  {
    grpc::ClientContext context;
    v1::EvaluateBatchResponse response;
    const grpc::Status status = stub->EvaluateBatch(&context, SmallRequest(), &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(response.evaluations_size(), 3);
  }
  auto expect_invalid = [&](v1::EvaluateBatchRequest request, const std::string& field) {
    grpc::ClientContext context;
    v1::EvaluateBatchResponse response;
    const grpc::Status status = stub->EvaluateBatch(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << field;
    EXPECT_NE(status.error_message().find(field), std::string::npos) << status.error_message();
  };
  v1::EvaluateBatchRequest r = SmallRequest();
  r.mutable_decisions(1)->mutable_x()->RemoveLast();
  expect_invalid(r, "decisions[1].x");
  r = SmallRequest();
  r.mutable_decisions(2)->set_x(0, std::numeric_limits<double>::quiet_NaN());
  expect_invalid(r, "decisions[2].x[0]");
  r = SmallRequest();
  r.clear_decisions();
  expect_invalid(r, "decisions");
  r = SmallRequest();
  r.mutable_optimisation()->mutable_case_()->set_duration(-1);
  expect_invalid(r, "optimisation.case.duration");
  r = SmallRequest();
  r.clear_optimisation();
  expect_invalid(r, "optimisation");
}

TEST(ServiceFanout, WorkerServiceNeedsTheTokenAndTheCoordinatorSendsIt) {
  const auto dir = MakeTempDir("fanout-auth");
  WriteText(dir / "token", "s3cret-fanout\n");
  const std::string token_file = (dir / "token").string();
  ServerProcess worker(MakeTempDir("fanout-auth-w"), {"--token-file", token_file});
  {
    auto stub = WorkerStub(worker);
    grpc::ClientContext context;
    v1::EvaluateBatchResponse response;
    EXPECT_EQ(stub->EvaluateBatch(&context, SmallRequest(), &response).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  ServerProcess coordinator(MakeTempDir("fanout-auth-c"), {"--token-file", token_file, "--workers", "1",
                                        "--fanout", "ipv4:" + worker.address()});
  auto connection = coordinator.Connect("s3cret-fanout");
  const v1::Job job = SubmitJson(connection, R"({"optimisation": {"case": {"duration": 1},
      "population": 16, "generations": 2, "seed": 3}})");
  const auto events = CollectEvents(connection, job.id());
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  std::vector<std::string> logs;
  for (const auto& e : events) {
    if (e.has_log()) logs.push_back(e.log().text());
  }
  const FanoutCounts counts = CountsFromLog(logs);
  ASSERT_TRUE(counts.found);
  EXPECT_GT(counts.remote, 0);
  EXPECT_EQ(counts.local, 0);
}

}  // namespace
}  // namespace railstab::testing
