// Submit, watch and fetch through the real server and CLI; a late watcher.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

// Column `name` of a CSV text.
std::vector<double> CsvColumn(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::istringstream header(line);
  std::string cell;
  int index = -1;
  for (int i = 0; std::getline(header, cell, ','); ++i) {
    if (cell == name) index = i;
  }
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (int i = 0; std::getline(row, cell, ','); ++i) {
      if (i == index) values.push_back(std::stod(cell));
    }
  }
  return values;
}

TEST(ServiceRoundTrip, SubmitWatchFetchWithCliAndClient) {
  ServerProcess server(MakeTempDir("roundtrip"), {"--workers", "2"});
  auto connection = server.Connect();
  const CliResult submit =
      RunCli({"submit", ExamplePath("paper_table1_tau30.json").string(), "--server",
              server.address()});
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  std::string id = submit.out.substr(0, submit.out.find('\n'));
  ASSERT_EQ(id.size(), 12u);

  const auto events = CollectEvents(connection, id);
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  EXPECT_EQ(events.front().state_change().state(), v1::QUEUED);
  std::size_t history_rows = 0, summaries = 0;
  for (const auto& e : events) {
    if (e.has_time_history()) {
      history_rows += e.time_history().rows_size();
      EXPECT_EQ(e.time_history().columns(0), "t");
    }
    summaries += e.has_summary();
  }
  EXPECT_EQ(summaries, 1u);
  EXPECT_GT(history_rows, 100u);
  EXPECT_LE(history_rows, 2001u);  // decimated; the CSV has all 8001 rows

  const auto out = MakeTempDir("fetch");
  const CliResult fetch = RunCli({"fetch", id, "--out", out.string(), "--server", server.address()});
  ASSERT_EQ(fetch.exit_code, 0) << fetch.err;
  const std::string csv = ReadText(out / "timeseries.csv");
  EXPECT_EQ(csv.rfind("t,y_w1,psi_w1,y_w2,psi_w2,y_f,psi_f,F_front,F_rear", 0), 0u);
  const auto y_f = CsvColumn(csv, "y_f");
  ASSERT_EQ(y_f.size(), 8001u);
  // Eq. (11) recomputed from the fetched file must match the summary.
  double mean = 0, square = 0;
  for (double y : y_f) mean += y;
  mean /= y_f.size();
  for (double y : y_f) square += (y - mean) * (y - mean);
  const double y_s = mean + 3 * std::sqrt(square / y_f.size());
  const v1::Job job = client::GetJob(connection, id);
  EXPECT_NEAR(job.summary().linear_simulation().y_s(), y_s, 1e-12);
  v1::LinearSimulationSummary file_summary;
  jobs::ParseJson("summary.json", ReadText(out / "summary.json"), &file_summary);
  EXPECT_EQ(file_summary.y_s(), job.summary().linear_simulation().y_s());
  EXPECT_EQ(file_summary.channels_size(), job.summary().linear_simulation().channels_size());

  const CliResult status = RunCli({"status", id, "--json", "--server", server.address()});
  EXPECT_EQ(status.exit_code, 0);
  EXPECT_NE(status.out.find("\"state\":\"SUCCEEDED\""), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("\"y_s\":"), std::string::npos);
  const CliResult list = RunCli({"list", "--server", server.address()});
  EXPECT_NE(list.out.find(id), std::string::npos);
  const CliResult watch = RunCli({"watch", id, "--json", "--server", server.address()});
  EXPECT_EQ(watch.exit_code, 0) << watch.err;
  EXPECT_NE(watch.out.find("\"job_id\":\"" + id + "\""), std::string::npos);
}

TEST(ServiceRoundTrip, AnalysisRunAgainstServerPrintsOneJsonObject) {
  ServerProcess server(MakeTempDir("analysis"));
  const auto out = MakeTempDir("analysis-out");
  const CliResult run = RunCli({"run", ExamplePath("analysis_200_450kmh.json").string(),
                                "--server", server.address(), "--out", out.string(), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out.find('\n'), run.out.size() - 1) << "one line of JSON";
  EXPECT_NE(run.out.find("\"kind\":\"linear_analysis\""), std::string::npos);
  EXPECT_NE(run.out.find("critical_speed_passive"), std::string::npos) << run.out;
  EXPECT_EQ(ReadText(out / "eigenvalues.csv").rfind("system,speed,real,imag,frequency_hz", 0), 0u);
  EXPECT_EQ(ReadText(out / "frequency_response.csv").rfind("system,frequency_hz,output", 0), 0u);
}

TEST(ServiceRoundTrip, EmbeddedRunReadsTrackFileBesideTheSpec) {
  const auto dir = MakeTempDir("embedded");
  std::string track = "distance,alignment\n";
  for (int i = -20; i <= 700; ++i) {
    track += std::to_string(i * 0.1) + "," + std::to_string(0.002 * std::sin(i * 0.05)) + "\n";
  }
  WriteText(dir / "track.csv", track);
  WriteText(dir / "spec.json", SimulationSpec(0.5, R"("track": {"file": "track.csv"})"));
  const CliResult run = RunCli({"run", (dir / "spec.json").string(), "--data",
                                (dir / "data").string(), "--out", (dir / "out").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("y_s = "), std::string::npos) << run.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "timeseries.csv"));
}

TEST(ServiceRoundTrip, LateWatcherGetsTheFullHistoryAndCanResume) {
  ServerProcess server(MakeTempDir("late"));
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, SimulationSpec(2));
  const auto live = CollectEvents(connection, job.id());
  ExpectCompleteHistory(live, 1, v1::SUCCEEDED);
  const auto late = CollectEvents(connection, job.id());
  ASSERT_EQ(late.size(), live.size());
  for (std::size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(late[i].SerializeAsString(), live[i].SerializeAsString()) << "event " << i;
  }
  const std::uint64_t resume = live.size() / 2 + 1;
  const auto tail = CollectEvents(connection, job.id(), resume);
  ExpectCompleteHistory(tail, resume, v1::SUCCEEDED);
  EXPECT_EQ(tail.size(), live.size() - resume + 1);
}

}  // namespace
}  // namespace railstab::testing
