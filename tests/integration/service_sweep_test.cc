// The sweep kind through the real server: explicit sets times a grid, one
// sweep.csv row per point with the point's summary scalars (equal to the
// same spec run alone), each point's files, and a bad point refused before
// anything runs, naming the point and the field.
#include <algorithm>
#include <sstream>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

std::vector<std::vector<std::string>> CsvCells(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    auto& row = rows.emplace_back();
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(cell);
  }
  return rows;
}

const std::string kSweep = R"({"name": "speed study", "sweep": {
    "base": {"linear_simulation": {"duration": 0.5, "track": {"harmonics": 200}}},
    "points": [{"overrides": [{"field": "linear_simulation.input_model", "value": "CONTACT"}]},
               {"overrides": [{"field": "linear_simulation.input_model", "value": "PAPER"}]}],
    "grid": [{"field": "linear_simulation.speed", "values": [50, 100]}]}})";

TEST(ServiceSweep, GridOfSimulationsWritesOneRowPerPoint) {
  ServerProcess server(MakeTempDir("sweep"), {"--workers", "1"});
  auto connection = server.Connect();
  const v1::Job job = SubmitJson(connection, kSweep);
  EXPECT_EQ(job.kind(), "sweep");
  const auto events = CollectEvents(connection, job.id());
  ExpectCompleteHistory(events, 1, v1::SUCCEEDED);
  std::size_t progress = 0;
  for (const auto& e : events) progress += e.has_progress();
  EXPECT_GE(progress, 1u);

  const auto out = MakeTempDir("sweep-fetch");
  client::FetchResults(connection, job.id(), out);
  const auto rows = CsvCells(ReadText(out / "sweep.csv"));
  ASSERT_EQ(rows.size(), 5u);  // header and 4 points
  const auto& header = rows[0];
  ASSERT_GE(header.size(), 5u);
  EXPECT_EQ(header[0], "point");
  EXPECT_EQ(header[1], "linear_simulation.input_model");
  EXPECT_EQ(header[2], "linear_simulation.speed");
  EXPECT_EQ(header[3], "status");
  const auto y_s = std::find(header.begin(), header.end(), "y_s") - header.begin();
  ASSERT_LT(y_s, static_cast<long>(header.size()));
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"CONTACT", "50"}, {"CONTACT", "100"}, {"PAPER", "50"}, {"PAPER", "100"}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& row = rows[i + 1];
    ASSERT_EQ(row.size(), header.size()) << "row " << i;
    EXPECT_EQ(row[0], std::to_string(i));
    EXPECT_EQ(row[1], expected[i].first);
    EXPECT_EQ(row[2], expected[i].second);
    EXPECT_EQ(row[3], "ok");
    EXPECT_TRUE(std::filesystem::exists(out / fmt::format("p{:04d}_timeseries.csv", i)));
    EXPECT_TRUE(std::filesystem::exists(out / fmt::format("p{:04d}_summary.json", i)));
  }
  v1::Summary summary;
  jobs::ParseJson("summary.json", ReadText(out / "summary.json"), summary.mutable_sweep());
  EXPECT_EQ(summary.sweep().fields().at("points").number_value(), 4);
  EXPECT_EQ(summary.sweep().fields().at("succeeded").number_value(), 4);
  EXPECT_EQ(summary.sweep().fields().at("failed").number_value(), 0);

  // Point 3 run alone: the same y_s, bit for bit.
  const v1::Job alone = SubmitJson(connection, R"({"linear_simulation": {"duration": 0.5,
      "track": {"harmonics": 200}, "input_model": "PAPER", "speed": 100}})");
  ExpectCompleteHistory(CollectEvents(connection, alone.id()), 1, v1::SUCCEEDED);
  const v1::Job done = client::GetJob(connection, alone.id());
  EXPECT_EQ(std::stod(rows[4][static_cast<std::size_t>(y_s)]),
            done.summary().linear_simulation().y_s());
}

TEST(ServiceSweep, BadPointIsRefusedNamingThePointAndTheField) {
  ServerProcess server(MakeTempDir("sweep-bad"), {"--workers", "1"});
  auto connection = server.Connect();
  auto error_of = [&](const std::string& json) -> std::pair<grpc::StatusCode, std::string> {
    try {
      SubmitJson(connection, json);
    } catch (const client::RpcError& e) {
      return {e.code, e.what()};
    }
    return {grpc::StatusCode::OK, "accepted"};
  };
  auto [code, message] = error_of(R"({"sweep": {"base": {"linear_simulation": {"duration": 0.5}},
      "grid": [{"field": "linear_simulation.speed", "values": [50, -1]}]}})");
  EXPECT_EQ(code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(message.find("sweep point 1 (linear_simulation.speed=-1)"), std::string::npos) << message;
  EXPECT_NE(message.find("linear_simulation.speed"), std::string::npos) << message;
  std::tie(code, message) = error_of(R"({"sweep": {"base": {"linear_simulation": {}},
      "grid": [{"field": "linear_simulation.sped", "values": [50]}]}})");
  EXPECT_EQ(code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(message.find("sped"), std::string::npos) << message;
  std::tie(code, message) = error_of(R"({"sweep": {"base": {"linear_simulation": {}}}})");
  EXPECT_EQ(code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(message.find("sweep: give points"), std::string::npos) << message;
  std::tie(code, message) = error_of(R"({"sweep": {"grid": [{"field": "x.y", "values": [1]}]}})");
  EXPECT_EQ(code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(message.find("sweep.base"), std::string::npos) << message;
  EXPECT_EQ(RunCli({"list", "--server", server.address()}).out, "");  // nothing queued
}

}  // namespace
}  // namespace railstab::testing
