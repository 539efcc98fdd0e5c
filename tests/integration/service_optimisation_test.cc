// The optimisation job through the real server: a streamed round trip, a
// cancel that keeps the last generation, a kill -9 from which the job
// resumes to the same front as an uninterrupted run, invalid settings.
#include <atomic>
#include <mutex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

using namespace std::chrono_literals;

const std::string kSmallSpec =
    R"({"name": "small optimisation", "optimisation": {"case": {"duration": 1},
        "population": 16, "generations": 4, "seed": 3}})";
// About 0.2 s per generation here (120 s cases, about 20 stable candidates
// simulated per generation on 2 cores): a few seconds in all.
const std::string kLongSpec =
    R"({"name": "long optimisation", "optimisation": {"case": {"duration": 120,
        "track": {"harmonics": 500}}, "population": 24, "generations": 16, "seed": 5}})";

std::vector<std::vector<double>> CsvRows(const std::string& csv, std::string* header) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  *header = line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    auto& values = rows.emplace_back();
    while (std::getline(row, cell, ',')) values.push_back(std::stod(cell));
  }
  return rows;
}

std::vector<const v1::ParetoFront*> Fronts(const std::vector<v1::JobEvent>& events) {
  std::vector<const v1::ParetoFront*> fronts;
  for (const auto& e : events) {
    if (e.has_pareto_front()) fronts.push_back(&e.pareto_front());
  }
  return fronts;
}

void ExpectMutuallyNonDominated(const v1::ParetoFront& front) {
  for (const auto& a : front.points()) {
    for (const auto& b : front.points()) {
      const bool dominates = a.y_s() <= b.y_s() && a.phi_s() <= b.phi_s() &&
                             (a.y_s() < b.y_s() || a.phi_s() < b.phi_s());
      EXPECT_FALSE(dominates) << "generation " << front.generation();
    }
  }
}

v1::OptimisationSummary ReadSummary(const std::filesystem::path& file) {
  v1::OptimisationSummary summary;
  jobs::ParseJson("summary.json", ReadText(file), &summary);
  return summary;
}

TEST(ServiceOptimisation, RoundTripStreamsOneFrontPerGeneration) {
  ServerProcess server(MakeTempDir("opt-roundtrip"), {"--workers", "1"});
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, kSmallSpec);
  EXPECT_EQ(job.kind(), "optimisation");
  const auto events = CollectEvents(connection, job.id());
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  const auto fronts = Fronts(events);
  ASSERT_EQ(fronts.size(), 5u);  // the initial population and 4 generations
  std::size_t progress = 0;
  for (const auto& e : events) progress += e.has_progress();
  EXPECT_GE(progress, 5u);
  for (std::size_t g = 0; g < fronts.size(); ++g) {
    const v1::ParetoFront& f = *fronts[g];
    EXPECT_EQ(f.generation(), g);
    EXPECT_EQ(f.evaluations(), 16 * (g + 1));
    EXPECT_GT(f.points_size(), 0);
    EXPECT_GT(f.hypervolume(), 0);
    EXPECT_EQ(f.reference_point().y_s(), fronts[0]->reference_point().y_s());
    EXPECT_GT(f.reference_point().phi_s(), 0);
    if (g > 0) {
      EXPECT_GE(f.hypervolume(), fronts[g - 1]->hypervolume());  // elitist
      EXPECT_GE(f.elapsed_s(), fronts[g - 1]->elapsed_s());
    }
    ExpectMutuallyNonDominated(f);
  }

  const auto out = MakeTempDir("opt-fetch");
  const CliResult fetch =
      RunCli({"fetch", job.id(), "--out", out.string(), "--server", server.address()});
  ASSERT_EQ(fetch.exit_code, 0) << fetch.err;
  std::string header;
  const auto pareto = CsvRows(ReadText(out / "pareto.csv"), &header);
  EXPECT_EQ(header,
            "kp,ki,kd,y_s,phi_s,kp_yaw,ki_yaw,kd_yaw,least_damping_ratio,least_damping_hz,"
            "spectral_radius,max_stroke,max_coil_force");
  const v1::ParetoFront& last = *fronts.back();
  ASSERT_EQ(pareto.size(), static_cast<std::size_t>(last.points_size()));
  for (std::size_t i = 0; i < pareto.size(); ++i) {
    const auto& p = last.points(static_cast<int>(i));
    ASSERT_EQ(pareto[i].size(), 13u);
    // The first eight columns are the event's point; shared gains repeat.
    EXPECT_EQ(std::vector<double>(pareto[i].begin(), pareto[i].begin() + 8),
              (std::vector<double>{p.kp(), p.ki(), p.kd(), p.y_s(), p.phi_s(), p.kp(), p.ki(),
                                   p.kd()}));
    // The final front's damping from the exact check, in the event too.
    ASSERT_TRUE(p.has_least_damping_ratio());
    EXPECT_EQ(pareto[i][8], p.least_damping_ratio());
    EXPECT_EQ(pareto[i][9], p.least_damping_hz());
    EXPECT_GT(pareto[i][8], 0);
    EXPECT_LT(pareto[i][10], 1);  // stable
  }
  const auto generations = CsvRows(ReadText(out / "generations.csv"), &header);
  EXPECT_EQ(header, "generation,evaluations,hypervolume,best_y_s,best_phi_s,elapsed_s");
  ASSERT_EQ(generations.size(), 5u);
  EXPECT_EQ(generations[4][1], 80);
  EXPECT_EQ(generations[4][2], last.hypervolume());

  const v1::OptimisationSummary summary = ReadSummary(out / "summary.json");
  EXPECT_TRUE(summary.complete());
  EXPECT_EQ(summary.evaluations(), 80u);
  EXPECT_EQ(summary.generations(), 4u);
  EXPECT_EQ(summary.hypervolume(), last.hypervolume());
  EXPECT_EQ(summary.reference_point().y_s(), last.reference_point().y_s());
  EXPECT_GT(summary.wall_time_s(), 0);
  ASSERT_TRUE(summary.has_selected());
  EXPECT_FALSE(summary.selected().rule().empty());
  bool on_front = false;
  for (const auto& p : last.points()) {
    on_front |= p.kp() == summary.selected().kp() && p.y_s() == summary.selected().y_s();
  }
  EXPECT_TRUE(on_front);
  const v1::Job done = client::GetJob(connection, job.id());
  EXPECT_EQ(done.summary().optimisation().SerializeAsString(), summary.SerializeAsString());
}

TEST(ServiceOptimisation, CancelKeepsTheLastCompleteGeneration) {
  ServerProcess server(MakeTempDir("opt-cancel"), {"--workers", "1"});
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, kLongSpec);
  ASSERT_TRUE(WaitUntil([&] { return client::GetJob(connection, job.id()).progress() > 0.1; },
                        60s));
  client::CancelJob(connection, job.id());
  // The cancel ends the job (its latency is a figure of bench/service_bench.sh).
  std::vector<v1::JobEvent> events;
  ASSERT_EQ(WaitForTerminalState(connection, job.id(), 60s, &events), v1::CANCELLED);
  ExpectCompleteHistory(events, 1, v1::CANCELLED);
  const auto fronts = Fronts(events);
  ASSERT_FALSE(fronts.empty());
  const auto out = MakeTempDir("opt-cancel-fetch");
  client::FetchResults(connection, job.id(), out);
  std::string header;
  const auto pareto = CsvRows(ReadText(out / "pareto.csv"), &header);
  EXPECT_EQ(pareto.size(), static_cast<std::size_t>(fronts.back()->points_size()));
  EXPECT_EQ(CsvRows(ReadText(out / "generations.csv"), &header).size(), fronts.size());
  const v1::OptimisationSummary summary = ReadSummary(out / "summary.json");
  EXPECT_FALSE(summary.complete());
  EXPECT_EQ(summary.generations(), fronts.back()->generation());
  EXPECT_EQ(summary.evaluations(), fronts.back()->evaluations());
}

TEST(ServiceOptimisation, KillNineResumesToTheSameFrontAsAnUninterruptedRun) {
  const auto data = MakeTempDir("opt-kill");
  std::string id;
  std::vector<v1::JobEvent> before;
  {
    ServerProcess server(data, {"--workers", "1"});
    auto submitter = server.Connect();
    id = SubmitJson(submitter, kLongSpec).id();
    std::mutex mutex;
    std::atomic<int> generation{-1};
    std::thread watcher([&] {
      auto connection = server.Connect();
      try {
        client::FollowJob(
            connection, id,
            [&](const v1::JobEvent& e) {
              std::lock_guard lock(mutex);
              before.push_back(e);
              if (e.has_pareto_front()) generation = static_cast<int>(e.pareto_front().generation());
            },
            1, /*retries=*/0);
      } catch (const std::exception&) {
        // the server was killed under the stream
      }
    });
    const bool reached = WaitUntil([&] { return generation >= 3; }, 60s);
    server.Kill();
    watcher.join();
    ASSERT_TRUE(reached);
  }
  ASSERT_FALSE(before.empty());
  ASSERT_FALSE(before.back().has_state_change() &&
               before.back().state_change().state() == v1::SUCCEEDED)
      << "the run finished before the kill; make kLongSpec longer";

  ServerProcess server(data, {"--workers", "2"});
  auto connection = server.Connect();
  const v1::Job reference = SubmitJson(connection, kLongSpec);
  // The watcher reconnects after its last event and misses nothing.
  const auto after = CollectEvents(connection, id, before.back().sequence() + 1);
  std::vector<v1::JobEvent> all = before;
  all.insert(all.end(), after.begin(), after.end());
  ExpectCompleteHistory(all, 1, v1::SUCCEEDED);
  bool resumed = false;
  for (const auto& e : after) {
    resumed |= e.has_state_change() && e.state_change().state() == v1::QUEUED &&
               e.state_change().message().find("resumes") != std::string::npos;
  }
  EXPECT_TRUE(resumed);
  std::vector<std::uint32_t> generations;
  for (const auto* f : Fronts(all)) generations.push_back(f->generation());
  std::vector<std::uint32_t> expected(17);
  for (std::uint32_t g = 0; g < 17; ++g) expected[g] = g;
  EXPECT_EQ(generations, expected);  // each generation once: none repeated, none skipped

  ExpectCompleteHistory(CollectEvents(connection, reference.id()), 1, v1::SUCCEEDED);
  const auto resumed_out = MakeTempDir("opt-kill-resumed");
  const auto reference_out = MakeTempDir("opt-kill-reference");
  client::FetchResults(connection, id, resumed_out);
  client::FetchResults(connection, reference.id(), reference_out);
  const std::string front = ReadText(resumed_out / "pareto.csv");
  EXPECT_GT(front.size(), 30u);
  EXPECT_EQ(front, ReadText(reference_out / "pareto.csv"));
  const auto a = ReadSummary(resumed_out / "summary.json");
  const auto b = ReadSummary(reference_out / "summary.json");
  EXPECT_EQ(a.selected().SerializeAsString(), b.selected().SerializeAsString());
  EXPECT_EQ(a.evaluations(), b.evaluations());
  EXPECT_EQ(a.hypervolume(), b.hypervolume());
  std::string header;
  EXPECT_EQ(CsvRows(ReadText(resumed_out / "generations.csv"), &header).size(), 17u);
}

TEST(ServiceOptimisation, SigtermLeavesAnOptimisationQueuedToResume) {
  const auto data = MakeTempDir("opt-sigterm");
  std::string id;
  {
    ServerProcess server(data, {"--workers", "1", "--grace", "0"});
    auto connection = server.Connect();
    id = SubmitJson(connection, kLongSpec).id();
    ASSERT_TRUE(WaitUntil([&] { return client::GetJob(connection, id).progress() > 0.1; }, 60s));
    EXPECT_EQ(server.Terminate(), 0);
  }
  ServerProcess server(data, {"--workers", "1"});
  auto connection = server.Connect();
  const auto events = CollectEvents(connection, id);
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  for (const auto& e : events) {
    EXPECT_FALSE(e.has_state_change() && e.state_change().state() == v1::INTERRUPTED);
  }
  std::set<std::uint32_t> generations;
  for (const auto* f : Fronts(events)) EXPECT_TRUE(generations.insert(f->generation()).second);
  EXPECT_EQ(generations.size(), 17u);
}

TEST(ServiceOptimisation, InvalidSettingsAreRejectedNamingTheField) {
  ServerProcess server(MakeTempDir("opt-invalid"), {"--workers", "1"});
  auto connection = server.Connect();
  struct Bad {
    std::string json;
    std::string message;
    grpc::StatusCode code = grpc::StatusCode::INVALID_ARGUMENT;
  };
  const std::vector<Bad> cases = {
      {R"({"optimisation": {"population": 10}})",
       "optimisation.population must be a multiple of 4 and at least 8 (NSGA-II), got 10"},
      {R"({"optimisation": {"kp_range": [5, 1]}})", "optimisation.kp_range"},
      {R"({"optimisation": {"ki_range": []}, "name": "empty is the default"})", ""},
      {R"({"optimisation": {"kd_range": [3]}})", "optimisation.kd_range"},
      {R"({"optimisation": {"generations": 0}})", "optimisation.generations"},
      {R"({"optimisation": {"crossover_probability": 1.5}})", "optimisation.crossover_probability"},
      {R"({"optimisation": {"case": {"speed": -1}}})", "optimisation.case.speed"},
      {R"({"optimisation": {"population": 20000, "generations": 100}})",
       "optimisation.population", grpc::StatusCode::RESOURCE_EXHAUSTED},
      {R"({"optimisation": {"population": 2000, "generations": 100, "case": {"duration": 120}}})",
       "simulated samples", grpc::StatusCode::RESOURCE_EXHAUSTED},
  };
  for (const Bad& c : cases) {
    try {
      const v1::Job job = SubmitJson(connection, c.json);
      EXPECT_TRUE(c.message.empty()) << "accepted: " << c.json;
      client::CancelJob(connection, job.id());
    } catch (const client::RpcError& e) {
      EXPECT_EQ(e.code, c.code) << c.json << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos)
          << c.json << ": " << e.what();
      EXPECT_FALSE(c.message.empty()) << c.json << ": " << e.what();
    }
  }
  // lo == hi fixes a gain; SPECTRAL is accepted.
  const v1::Job fixed = SubmitJson(
      connection, R"({"optimisation": {"case": {"duration": 1}, "population": 8,
                      "generations": 1, "kd_range": [0.5, 0.5], "objective_mode": "SPECTRAL"}})");
  ExpectCompleteHistory(CollectEvents(connection, fixed.id()), 1, v1::SUCCEEDED);
  const auto out = MakeTempDir("opt-fixed");
  client::FetchResults(connection, fixed.id(), out);
  std::string header;
  for (const auto& row : CsvRows(ReadText(out / "pareto.csv"), &header)) EXPECT_EQ(row[2], 0.5);
}

}  // namespace
}  // namespace railstab::testing
