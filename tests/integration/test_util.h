// Small helpers shared by the integration tests.
#pragma once

#include <chrono>
#include <functional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "job_client.h"

namespace railstab::testing {

inline std::vector<v1::JobEvent> CollectEvents(client::Connection& connection,
                                               const std::string& job_id,
                                               std::uint64_t from_sequence = 1) {
  std::vector<v1::JobEvent> events;
  client::FollowJob(connection, job_id, [&](const v1::JobEvent& e) { events.push_back(e); },
                    from_sequence);
  return events;
}

// Sequence numbers from `first` without gaps; the last event is terminal.
inline void ExpectCompleteHistory(const std::vector<v1::JobEvent>& events, std::uint64_t first,
                                  v1::JobState final_state) {
  ASSERT_FALSE(events.empty());
  for (std::size_t i = 0; i < events.size(); ++i) {
    ASSERT_EQ(events[i].sequence(), first + i) << "gap or duplicate at event " << i;
  }
  ASSERT_TRUE(events.back().has_state_change());
  EXPECT_EQ(events.back().state_change().state(), final_state);
}

inline bool WaitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

inline v1::Job SubmitJson(client::Connection& connection, const std::string& json);

}  // namespace railstab::testing

#include "adapter/spec_json.h"

namespace railstab::testing {
inline v1::Job SubmitJson(client::Connection& connection, const std::string& json) {
  return client::Submit(connection, jobs::ParseJobSpecJson(json));
}
}  // namespace railstab::testing
