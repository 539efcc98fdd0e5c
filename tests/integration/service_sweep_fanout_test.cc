// A sweep's points on worker replicas (--fanout, docs/deploy.md "Workers"):
// a coordinator and three workers on loopback give sweep.csv and every
// point's files byte for byte as one server alone; a worker SIGKILLed while
// it runs a point has that point sent again and the sweep still succeeds
// with the same files; with no worker reachable every point runs on the
// coordinator, with the same files; a coordinator killed mid-sweep goes on
// from its checkpoint after the restart; a cancel ends CANCELLED with the
// rows done; RunPoint refuses by field what is never a point, and needs the
// token when auth is on.
#include <algorithm>
#include <map>
#include <regex>
#include <sstream>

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

// Six points of about a second each on two busy cores: a worker killed as
// one of its points starts dies with that point in flight.
const std::string kSweep = R"({"name": "fan-out sweep", "sweep": {
    "base": {"linear_simulation": {"duration": 20, "track": {"harmonics": 6000}}},
    "points": [{"overrides": [{"field": "linear_simulation.input_model", "value": "CONTACT"}]},
               {"overrides": [{"field": "linear_simulation.input_model", "value": "PAPER"}]}],
    "grid": [{"field": "linear_simulation.speed", "values": [40, 70, 100]}]}})";
constexpr std::size_t kPoints = 6;

struct SweepResult {
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;
  std::map<std::string, std::string> files;  // every result file: name, bytes
  std::vector<std::string> logs;
};

SweepResult Collect(client::Connection& connection, const std::string& id,
                    const std::vector<v1::JobEvent>& events) {
  SweepResult r;
  if (!events.empty() && events.back().has_state_change()) {
    r.state = events.back().state_change().state();
  }
  for (const auto& e : events) {
    if (e.has_log()) r.logs.push_back(e.log().text());
  }
  const auto out = MakeTempDir("sweep-fanout-fetch");
  client::FetchResults(connection, id, out);
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    r.files[entry.path().filename().string()] = ReadText(entry.path());
  }
  return r;
}

SweepResult RunSweep(const ServerProcess& server) {
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, kSweep);
  return Collect(connection, job.id(), CollectEvents(connection, job.id()));
}

// The sweep on one server without fan-out, run once for the suite.
const SweepResult& Reference() {
  static const SweepResult reference = [] {
    ServerProcess server(MakeTempDir("sweep-fanout-reference"), {"--workers", "1"});
    return RunSweep(server);
  }();
  return reference;
}

void ExpectSameFiles(const SweepResult& reference, const SweepResult& fanned) {
  ASSERT_TRUE(reference.files.count("sweep.csv"));
  for (std::size_t i = 0; i < kPoints; ++i) {
    EXPECT_TRUE(reference.files.count(fmt::format("p{:04d}_timeseries.csv", i))) << i;
    EXPECT_TRUE(reference.files.count(fmt::format("p{:04d}_summary.json", i))) << i;
  }
  std::vector<std::string> a, b;
  for (const auto& [name, bytes] : reference.files) a.push_back(name);
  for (const auto& [name, bytes] : fanned.files) b.push_back(name);
  EXPECT_EQ(a, b);  // the same names
  for (const auto& [name, bytes] : reference.files) {
    const auto it = fanned.files.find(name);
    if (it == fanned.files.end()) continue;
    if (name == "summary.json") {
      // The sweep's own summary is a Struct: the same fields and values,
      // in the order of a protobuf map, which differs from one process to
      // another (two servers alone differ too).
      google::protobuf::Struct a_summary, b_summary;
      jobs::ParseJson(name, bytes, &a_summary);
      jobs::ParseJson(name, it->second, &b_summary);
      EXPECT_EQ(a_summary.fields().size(), b_summary.fields().size());
      for (const auto& [field, value] : a_summary.fields()) {
        ASSERT_TRUE(b_summary.fields().count(field)) << field;
        EXPECT_EQ(value.number_value(), b_summary.fields().at(field).number_value()) << field;
      }
      continue;
    }
    EXPECT_TRUE(it->second == bytes) << name << " differs";  // byte for byte
  }
}

struct PointCounts {
  bool found = false;
  long remote = 0, resent = 0, here = 0;
};

PointCounts CountsFromLog(const std::vector<std::string>& logs) {
  const std::regex pattern(
      "fan-out to .*: ([0-9]+) points run by workers, ([0-9]+) re-sent, ([0-9]+) run here");
  PointCounts c;
  for (const auto& line : logs) {
    std::smatch m;
    if (std::regex_search(line, m, pattern)) {
      c.found = true;
      c.remote = std::stol(m[1]);
      c.resent = std::stol(m[2]);
      c.here = std::stol(m[3]);
    }
  }
  return c;
}

std::string Target(const std::vector<const ServerProcess*>& servers) {
  std::string target = "ipv4:";
  for (std::size_t i = 0; i < servers.size(); ++i) {
    target += (i ? "," : "") + servers[i]->address();
  }
  return target;
}

TEST(ServiceSweepFanout, ThreeWorkersGiveTheSingleServerFiles) {
  const SweepResult& reference = Reference();
  ASSERT_EQ(reference.state, v1::SUCCEEDED);
  ServerProcess w1(MakeTempDir("sweep-fanout-w1")), w2(MakeTempDir("sweep-fanout-w2")),
      w3(MakeTempDir("sweep-fanout-w3"));
  ServerProcess coordinator(MakeTempDir("sweep-fanout-coordinator"),
                            {"--workers", "1", "--fanout", Target({&w1, &w2, &w3})});
  const SweepResult fanned = RunSweep(coordinator);
  ASSERT_EQ(fanned.state, v1::SUCCEEDED);
  ExpectSameFiles(reference, fanned);
  const PointCounts counts = CountsFromLog(fanned.logs);
  ASSERT_TRUE(counts.found) << "no fan-out line in the job's log";
  EXPECT_EQ(counts.remote, static_cast<long>(kPoints));
  EXPECT_EQ(counts.resent, 0);
  EXPECT_EQ(counts.here, 0);
}

TEST(ServiceSweepFanout, WorkerKilledWhileItRunsAPointHasThePointSentAgain) {
  const SweepResult& reference = Reference();
  ASSERT_EQ(reference.state, v1::SUCCEEDED);
  ServerProcess w1(MakeTempDir("sweep-fanout-kill-w1")), w2(MakeTempDir("sweep-fanout-kill-w2")),
      w3(MakeTempDir("sweep-fanout-kill-w3"));
  ServerProcess coordinator(MakeTempDir("sweep-fanout-kill-coordinator"),
                            {"--workers", "1", "--fanout", Target({&w1, &w2, &w3}),
                             "--fanout-in-flight", "3"});
  auto connection = coordinator.Connect();
  const v1::Job job = SubmitJson(connection, kSweep);
  // The coordinator logs "point N: running on ipv4:ADDRESS (attempt 1)" when
  // a worker has started the point: kill that worker as soon as it runs one
  // (round_robin sends the first points to whichever worker was ready first).
  ServerProcess* workers[] = {&w1, &w2, &w3};
  ServerProcess* victim = nullptr;
  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(WatchUntil(
      connection, job.id(),
      [&](const v1::JobEvent& e) {
        if (!e.has_log()) return false;
        for (ServerProcess* w : workers) {
          if (e.log().text().find("running on ipv4:" + w->address() + " ") != std::string::npos) {
            victim = w;
          }
        }
        return victim != nullptr;
      },
      120s, &events))
      << "no point ran on a worker";
  victim->Kill();
  const auto rest = CollectEvents(connection, job.id(), events.back().sequence() + 1);
  events.insert(events.end(), rest.begin(), rest.end());
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  const SweepResult fanned = Collect(connection, job.id(), events);
  ExpectSameFiles(reference, fanned);
  const PointCounts counts = CountsFromLog(fanned.logs);
  ASSERT_TRUE(counts.found) << "no fan-out line in the job's log";
  EXPECT_GT(counts.resent, 0) << "the kill found no point in flight on the killed worker";
  EXPECT_EQ(counts.remote + counts.here, static_cast<long>(kPoints));
  EXPECT_TRUE(std::any_of(fanned.logs.begin(), fanned.logs.end(), [](const std::string& l) {
    return l.find("attempt 1 failed (") != std::string::npos &&
           l.find("sent again") != std::string::npos;
  }));
  EXPECT_FALSE(victim->Running());
}

// The checkpoint (docs/api.md, "Sweeps"): the coordinator killed (kill -9)
// once the sweep's second point has ended goes on after the restart from
// its checkpoint, with the remaining points on a worker it now fans out
// to, and ends with the files of an uninterrupted run on one server.
TEST(ServiceSweepFanout, KillNineResumesFromTheCheckpointWithTheFilesOfOneRun) {
  const SweepResult& reference = Reference();
  ASSERT_EQ(reference.state, v1::SUCCEEDED);
  const auto data = MakeTempDir("sweep-kill-nine");
  std::string id;
  std::vector<v1::JobEvent> before;
  {
    ServerProcess server(data, {"--workers", "1"});
    auto connection = server.Connect();
    id = SubmitJson(connection, kSweep).id();
    ASSERT_TRUE(WatchUntil(
        connection, id,
        [](const v1::JobEvent& e) {
          return e.has_log() && e.log().text().rfind(fmt::format("point 2 of {} ", kPoints), 0) == 0;
        },
        120s, &before))
        << "the second point never ended";
    server.Kill();
  }
  ASSERT_FALSE(before.empty());
  ASSERT_FALSE(before.back().has_state_change()) << "the sweep ended before the kill";

  ServerProcess worker(MakeTempDir("sweep-kill-nine-worker"), {"--workers", "1"});
  ServerProcess server(data, {"--workers", "1", "--fanout", Target({&worker})});
  auto connection = server.Connect();
  const auto after = CollectEvents(connection, id, before.back().sequence() + 1);
  std::vector<v1::JobEvent> all = before;
  all.insert(all.end(), after.begin(), after.end());
  ExpectCompleteHistory(all, 1, v1::SUCCEEDED);
  bool requeued = false;
  std::vector<std::string> logs_after;
  for (const auto& e : after) {
    requeued |= e.has_state_change() && e.state_change().state() == v1::QUEUED &&
                e.state_change().message().find("resumes after its checkpoint of") != std::string::npos &&
                e.state_change().message().find("point(s) done") != std::string::npos;
    if (e.has_log()) logs_after.push_back(e.log().text());
  }
  EXPECT_TRUE(requeued);
  auto logged = [&](const std::string& part) {
    return std::any_of(logs_after.begin(), logs_after.end(),
                       [&](const std::string& l) { return l.find(part) != std::string::npos; });
  };
  EXPECT_TRUE(logged("resumed from the checkpoint: "));
  // The first point's checkpoint was stored before the second began: it
  // never runs again (the second may, when the kill came before its own).
  EXPECT_FALSE(logged(fmt::format("point 1 of {} ", kPoints)));
  EXPECT_FALSE(logged("point 0: running on"));
  EXPECT_TRUE(logged(fmt::format("point {}: running on ipv4:{} ", kPoints - 1, worker.address())));
  const SweepResult resumed = Collect(connection, id, all);
  EXPECT_EQ(resumed.state, v1::SUCCEEDED);
  ExpectSameFiles(reference, resumed);
}

TEST(ServiceSweepFanout, NoWorkerReachableRunsEveryPointHere) {
  const SweepResult& reference = Reference();
  ASSERT_EQ(reference.state, v1::SUCCEEDED);
  ServerProcess gone(MakeTempDir("sweep-fanout-gone"));
  const std::string target = "ipv4:" + gone.address();
  gone.Kill();  // nothing listens there: every attempt fails UNAVAILABLE
  ServerProcess coordinator(MakeTempDir("sweep-fanout-local"),
                            {"--workers", "1", "--fanout", target, "--fanout-attempts", "2"});
  const SweepResult fanned = RunSweep(coordinator);
  ASSERT_EQ(fanned.state, v1::SUCCEEDED);
  ExpectSameFiles(reference, fanned);
  const PointCounts counts = CountsFromLog(fanned.logs);
  ASSERT_TRUE(counts.found);
  EXPECT_EQ(counts.remote, 0);
  EXPECT_EQ(counts.here, static_cast<long>(kPoints));
  EXPECT_EQ(counts.resent, static_cast<long>(kPoints));  // one re-send per point, then here
}

TEST(ServiceSweepFanout, CancelEndsCancelledWithTheRowsDone) {
  ServerProcess w1(MakeTempDir("sweep-fanout-cancel-w1"));
  ServerProcess coordinator(MakeTempDir("sweep-fanout-cancel-coordinator"),
                            {"--workers", "1", "--fanout", "ipv4:" + w1.address(),
                             "--fanout-in-flight", "1"});
  auto connection = coordinator.Connect();
  const v1::Job job = SubmitJson(connection, kSweep);
  // One point at a time: cancel once the first row is in.
  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(WatchUntil(
      connection, job.id(),
      [](const v1::JobEvent& e) {
        return e.has_log() && e.log().text().starts_with("point 1 of 6");
      },
      120s, &events));
  client::CancelJob(connection, job.id());
  const auto rest = CollectEvents(connection, job.id(), events.back().sequence() + 1);
  events.insert(events.end(), rest.begin(), rest.end());
  ExpectCompleteHistory(events, 1, v1::CANCELLED);
  const SweepResult cancelled = Collect(connection, job.id(), events);
  ASSERT_TRUE(cancelled.files.count("sweep.csv"));
  std::istringstream csv(cancelled.files.at("sweep.csv"));
  std::string line;
  std::getline(csv, line);  // header
  std::size_t ok = 0, not_run = 0, row = 0;
  while (std::getline(csv, line)) {
    if (line.find(",ok") != std::string::npos) {
      ++ok;
      EXPECT_TRUE(cancelled.files.count(fmt::format("p{:04d}_timeseries.csv", row))) << row;
    } else if (line.find(",not run") != std::string::npos) {
      ++not_run;
      EXPECT_FALSE(cancelled.files.count(fmt::format("p{:04d}_timeseries.csv", row))) << row;
    }
    ++row;
  }
  EXPECT_EQ(row, kPoints);
  EXPECT_GE(ok, 1u);
  EXPECT_GE(not_run, 1u);
  EXPECT_EQ(ok + not_run, kPoints);
  // The worker still serves: nothing of the cancelled sweep holds it.
  ServerProcess c2(MakeTempDir("sweep-fanout-cancel-c2"),
                   {"--workers", "1", "--fanout", "ipv4:" + w1.address()});
  auto c2_connection = c2.Connect();
  const v1::Job small = SubmitJson(c2_connection, R"({"sweep": {
      "base": {"linear_simulation": {"duration": 0.2, "track": {"harmonics": 50}}},
      "grid": [{"field": "linear_simulation.speed", "values": [50]}]}})");
  const auto small_events = CollectEvents(c2_connection, small.id());
  ExpectCompleteHistory(small_events, 1, v1::SUCCEEDED);
  std::vector<std::string> logs;
  for (const auto& e : small_events) {
    if (e.has_log()) logs.push_back(e.log().text());
  }
  EXPECT_EQ(CountsFromLog(logs).remote, 1);
}

std::unique_ptr<v1::WorkerService::Stub> WorkerStub(const ServerProcess& server) {
  return v1::WorkerService::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
}

struct PointReplies {
  grpc::Status status;
  std::vector<v1::RunPointReply> replies;
};

PointReplies RunPoint(v1::WorkerService::Stub& stub, const std::string& json,
                      const std::string& token = "") {
  v1::RunPointRequest request;
  if (!json.empty()) *request.mutable_spec() = jobs::ParseJobSpecJson(json);
  grpc::ClientContext context;
  if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
  auto reader = stub.RunPoint(&context, request);
  PointReplies r;
  v1::RunPointReply reply;
  while (reader->Read(&reply)) r.replies.push_back(reply);
  r.status = reader->Finish();
  return r;
}

const std::string kPoint =
    R"({"linear_simulation": {"duration": 0.2, "track": {"harmonics": 50}, "speed": 50}})";

TEST(ServiceSweepFanout, RunPointStreamsTheFilesAndRefusesByField) {
  ServerProcess server(MakeTempDir("sweep-fanout-runpoint"));
  auto stub = WorkerStub(server);
  {
    const PointReplies ok = RunPoint(*stub, kPoint);
    ASSERT_TRUE(ok.status.ok()) << ok.status.error_message();
    ASSERT_FALSE(ok.replies.empty());
    bool timeseries = false;
    for (const auto& r : ok.replies) {
      if (r.has_file() && r.file().name() == "timeseries.csv" && r.file().first()) timeseries = true;
    }
    EXPECT_TRUE(timeseries);
    ASSERT_TRUE(ok.replies.back().has_end());
    EXPECT_TRUE(ok.replies.back().end().has_summary());
    EXPECT_EQ(ok.replies.back().end().error(), "");
  }
  auto expect_invalid = [&](const std::string& json, const std::string& field) {
    const PointReplies r = RunPoint(*stub, json);
    EXPECT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << field;
    EXPECT_NE(r.status.error_message().find(field), std::string::npos)
        << r.status.error_message();
    EXPECT_TRUE(r.replies.empty()) << field;
  };
  expect_invalid(R"({"linear_simulation": {"duration": 0.2, "speed": -1}})",
                 "linear_simulation.speed");
  expect_invalid(R"({"sweep": {"base": {"linear_simulation": {}},
      "grid": [{"field": "linear_simulation.speed", "values": [50]}]}})",
                 "spec.sweep");
  expect_invalid(R"({"hil_session": {}})", "spec.hil_session");
  expect_invalid(R"({"hil_delay_identification": {"rig": "bogie-rig-1"}})",
                 "spec.hil_delay_identification.rig");
  expect_invalid("", "spec");
}

TEST(ServiceSweepFanout, RunPointNeedsTheTokenAndTheCoordinatorSendsIt) {
  const auto dir = MakeTempDir("sweep-fanout-auth");
  WriteText(dir / "token", "s3cret-points\n");
  const std::string token_file = (dir / "token").string();
  ServerProcess worker(MakeTempDir("sweep-fanout-auth-w"), {"--token-file", token_file});
  auto stub = WorkerStub(worker);
  EXPECT_EQ(RunPoint(*stub, kPoint).status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(RunPoint(*stub, kPoint, "wrong").status.error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(RunPoint(*stub, kPoint, "s3cret-points").status.ok());
  ServerProcess coordinator(MakeTempDir("sweep-fanout-auth-c"),
                            {"--token-file", token_file, "--workers", "1", "--fanout",
                             "ipv4:" + worker.address()});
  auto connection = coordinator.Connect("s3cret-points");
  const v1::Job job = SubmitJson(connection, R"({"sweep": {
      "base": {"linear_simulation": {"duration": 0.2, "track": {"harmonics": 50}}},
      "grid": [{"field": "linear_simulation.speed", "values": [50, 60]}]}})");
  const auto events = CollectEvents(connection, job.id());
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  std::vector<std::string> logs;
  for (const auto& e : events) {
    if (e.has_log()) logs.push_back(e.log().text());
  }
  const PointCounts counts = CountsFromLog(logs);
  ASSERT_TRUE(counts.found);
  EXPECT_EQ(counts.remote, 2);
  EXPECT_EQ(counts.here, 0);
  const v1::Job done = client::GetJob(connection, job.id());
  EXPECT_EQ(done.summary().sweep().fields().at("failed").number_value(), 0);
}

}  // namespace
}  // namespace railstab::testing
