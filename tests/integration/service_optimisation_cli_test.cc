// What `railstab run` and `railstab watch` print for an optimisation, through
// the real server: the key figures on stdout are those of the job's summary
// (read back from the fetched summary.json and pareto.csv, parsed from the
// printed text, not compared to pasted output), a line per generation on
// stderr, one JSON object with --json, and a cancelled run that still reports
// its last complete generation out of the requested ones.
#include <cmath>
#include <regex>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

using namespace std::chrono_literals;

constexpr int kPopulation = 16;
constexpr int kGenerations = 3;
const std::string kSpec = fmt::format(
    R"({{"name": "cli optimisation", "optimisation": {{"case": {{"duration": 1}},
        "population": {}, "generations": {}, "seed": 7}}}})",
    kPopulation, kGenerations);
// About 0.2 s per generation (as in service_optimisation_test.cc), cancelled
// after a tenth: long enough that the cancel always lands in the middle.
constexpr int kLongGenerations = 40;
const std::string kLongSpec = fmt::format(
    R"({{"name": "long optimisation", "optimisation": {{"case": {{"duration": 120,
        "track": {{"harmonics": 500}}}}, "population": 24, "generations": {}, "seed": 5}}}})",
    kLongGenerations);

v1::OptimisationSummary ReadSummary(const std::filesystem::path& file) {
  v1::OptimisationSummary summary;
  jobs::ParseJson("summary.json", ReadText(file), &summary);
  return summary;
}

std::size_t DataRows(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::size_t rows = 0;
  std::getline(in, line);
  while (std::getline(in, line)) rows += !line.empty();
  return rows;
}

// The line of `text` that starts with `start` (empty if none).
std::string LineStarting(const std::string& text, const std::string& start) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(start, 0) == 0) return line;
  }
  return {};
}

// The first number printed after `label` ("kp = 12.345"), or NaN.
double Figure(const std::string& text, const std::string& label) {
  std::smatch match;
  const std::regex pattern(label + " ([-+0-9.eE]+)");
  if (!std::regex_search(text, match, pattern)) return std::nan("");
  return std::stod(match[1]);
}

TEST(ServiceOptimisationCli, RunPrintsTheSummaryKeyFiguresAndALinePerGeneration) {
  ServerProcess server(MakeTempDir("opt-cli"), {"--workers", "1"});
  const auto dir = MakeTempDir("opt-cli-run");
  WriteText(dir / "spec.json", kSpec);
  const CliResult run = RunCli({"run", (dir / "spec.json").string(), "--server", server.address(),
                                "--out", (dir / "out").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const v1::OptimisationSummary summary = ReadSummary(dir / "out" / "summary.json");
  ASSERT_TRUE(summary.has_selected());
  const v1::SelectedGains& selected = summary.selected();
  // Printed to 3 decimals (gains), 4 (mm, mrad): within half a unit of the last place.
  const std::string line = LineStarting(run.out, "selected:");
  EXPECT_NEAR(Figure(line, "kp ="), selected.kp(), 5.1e-4) << run.out;
  EXPECT_NEAR(Figure(line, "ki ="), selected.ki(), 5.1e-4) << run.out;
  EXPECT_NEAR(Figure(line, "kd ="), selected.kd(), 5.1e-4) << run.out;
  EXPECT_NEAR(Figure(line, "y_s ="), selected.y_s() * 1e3, 5.1e-5) << run.out;
  EXPECT_NEAR(Figure(line, "phi_s ="), selected.phi_s() * 1e3, 5.1e-5) << run.out;
  const std::size_t front = DataRows(ReadText(dir / "out" / "pareto.csv"));
  ASSERT_GT(front, 0u);
  EXPECT_EQ(Figure(run.out, "Pareto front"), static_cast<double>(front)) << run.out;
  // population x (generations + 1): the initial population and each generation's offspring.
  const int evaluations = kPopulation * (kGenerations + 1);
  EXPECT_NE(run.out.find(fmt::format("{0}/{0} generations, {1} evaluations", kGenerations,
                                     evaluations)),
            std::string::npos)
      << run.out;
  EXPECT_NEAR(Figure(run.out, "hypervolume"), summary.hypervolume(),
              1e-4 * summary.hypervolume()) << run.out;
  // Reference point in m and rad, to 5 significant digits.
  EXPECT_NEAR(Figure(run.out, "reference point y_s ="), summary.reference_point().y_s(),
              1e-4 * summary.reference_point().y_s()) << run.out;
  EXPECT_NEAR(Figure(LineStarting(run.out, "hypervolume"), "phi_s ="),
              summary.reference_point().phi_s(), 1e-4 * summary.reference_point().phi_s())
      << run.out;
  EXPECT_NE(run.out.find("rule: nearest to utopia"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("wall time"), std::string::npos) << run.out;
  EXPECT_TRUE(summary.exact_verified());
  EXPECT_NE(run.out.find("every point passed the exact eigenvalue check"), std::string::npos)
      << run.out;
  for (const char* file : {"pareto.csv", "generations.csv", "summary.json"}) {
    EXPECT_NE(run.out.find(file), std::string::npos) << run.out;
  }
  for (int g = 0; g <= kGenerations; ++g) {
    EXPECT_NE(run.err.find(fmt::format("generation {}/{}, {} evaluations, front ", g,
                                       kGenerations, kPopulation * (g + 1))),
              std::string::npos)
        << run.err;
  }
  EXPECT_EQ(run.err.find("progress "), std::string::npos)
      << "generation lines replace the 10 % lines: " << run.err;

  // `watch` of the finished job gets the requested generations from the stored spec.
  const std::string id = JobIdFromRunLog(run.err);
  ASSERT_FALSE(id.empty()) << run.err;
  const CliResult watch = RunCli({"watch", id, "--server", server.address()});
  EXPECT_EQ(watch.exit_code, 0) << watch.err;
  EXPECT_NE(watch.err.find(fmt::format("generation {0}/{0}, ", kGenerations)), std::string::npos)
      << watch.err;
  EXPECT_NEAR(Figure(LineStarting(watch.out, "selected:"), "kp ="), selected.kp(), 5.1e-4)
      << watch.out;

  const CliResult json = RunCli({"run", (dir / "spec.json").string(), "--server",
                                 server.address(), "--out", (dir / "json").string(), "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_EQ(json.out.find('\n'), json.out.size() - 1) << "one line of JSON: " << json.out;
  EXPECT_NE(json.out.find("\"kind\":\"optimisation\""), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"selected\":{"), std::string::npos) << json.out;
}

TEST(ServiceOptimisationCli, CancelledRunReportsItsLastGenerationOfTheRequested) {
  ServerProcess server(MakeTempDir("opt-cli-cancel"), {"--workers", "1"});
  auto connection = server.Connect();
  const auto dir = MakeTempDir("opt-cli-cancel-run");
  WriteText(dir / "spec.json", kLongSpec);
  CliResult run;
  std::thread cli([&] {
    run = RunCli({"run", (dir / "spec.json").string(), "--server", server.address(), "--out",
                  (dir / "out").string()});
  });
  std::string id;
  const bool started = WaitUntil(
      [&] {
        v1::ListJobsRequest request;
        v1::ListJobsResponse response;
        auto context = connection.Context();
        client::Check(connection.stub().ListJobs(context.get(), request, &response));
        if (response.jobs().empty() || response.jobs(0).progress() <= 0.1) return false;
        id = response.jobs(0).id();
        return true;
      },
      60s);
  if (started) client::CancelJob(connection, id);
  cli.join();
  ASSERT_TRUE(started);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  const v1::OptimisationSummary summary = ReadSummary(dir / "out" / "summary.json");
  EXPECT_FALSE(summary.complete());
  EXPECT_LT(summary.generations(), static_cast<std::uint32_t>(kLongGenerations));
  EXPECT_NE(run.out.find(fmt::format("{}/{} generations (stopped", summary.generations(),
                                     kLongGenerations)),
            std::string::npos)
      << run.out;
  EXPECT_NEAR(Figure(LineStarting(run.out, "selected:"), "kp ="), summary.selected().kp(), 5.1e-4)
      << run.out;
  EXPECT_FALSE(summary.exact_verified());
  EXPECT_NE(run.out.find("Nyquist screen only (not exact-verified)"), std::string::npos)
      << run.out;
}

}  // namespace
}  // namespace railstab::testing
