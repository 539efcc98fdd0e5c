// 20 jobs submitted at once, 5 watchers on each: every watcher sees every
// event of its job once, in order, and every job got its own spec's result.
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <fmt/format.h>

#include "adapter/spec_conversion.h"
#include "adapter/spec_json.h"
#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

TEST(ServiceConcurrency, TwentyJobsWithFiveWatchersEach) {
  constexpr int kJobs = 20, kWatchers = 5;
  ServerProcess server(MakeTempDir("concurrency"), {"--workers", "2"});
  std::vector<std::string> specs(kJobs), ids(kJobs);
  std::vector<std::vector<std::vector<v1::JobEvent>>> seen(
      kJobs, std::vector<std::vector<v1::JobEvent>>(kWatchers));
  std::vector<std::thread> threads;
  std::mutex failures_mutex;
  std::vector<std::string> failures;
  for (int j = 0; j < kJobs; ++j) {
    specs[j] = SimulationSpec(0.5, fmt::format(R"("speed": {}, "track": {{"seed": {}}})",
                                               60 + 2 * j, 100 + j));
    threads.emplace_back([&, j] {
      try {
        auto connection = server.Connect();
        ids[j] = SubmitJson(connection, specs[j]).id();
        std::vector<std::thread> watchers;
        for (int w = 0; w < kWatchers; ++w) {
          watchers.emplace_back([&, j, w] {
            try {
              auto own = server.Connect();
              seen[j][w] = CollectEvents(own, ids[j]);
            } catch (const std::exception& e) {
              std::lock_guard lock(failures_mutex);
              failures.push_back(e.what());
            }
          });
        }
        for (auto& t : watchers) t.join();
      } catch (const std::exception& e) {
        std::lock_guard lock(failures_mutex);
        failures.push_back(e.what());
      }
    });
  }
  for (auto& t : threads) t.join();
  ASSERT_TRUE(failures.empty()) << failures.front();

  auto connection = server.Connect();
  for (int j = 0; j < kJobs; ++j) {
    const v1::Job job = client::GetJob(connection, ids[j]);
    ASSERT_EQ(job.state(), v1::SUCCEEDED) << job.message();
    for (int w = 0; w < kWatchers; ++w) {
      ExpectCompleteHistory(seen[j][w], 1, v1::SUCCEEDED);
      ASSERT_EQ(seen[j][w].size(), seen[j][0].size());
      for (std::size_t i = 0; i < seen[j][0].size(); ++i) {
        ASSERT_EQ(seen[j][w][i].SerializeAsString(), seen[j][0][i].SerializeAsString());
      }
    }
    // The job ran its own spec: the library, called directly on the same
    // spec, gives the same figures.
    const auto spec = jobs::ParseJobSpecJson(specs[j]);
    const auto config = jobs::ConvertLinearSimulation("linear_simulation", spec.linear_simulation());
    const auto direct = SimulateLinear(config, false);
    EXPECT_EQ(job.summary().linear_simulation().y_s(), direct.summary.y_s) << "job " << j;
    EXPECT_EQ(job.summary().linear_simulation().phi_s(), direct.summary.phi_s) << "job " << j;
  }
}

}  // namespace
}  // namespace railstab::testing
