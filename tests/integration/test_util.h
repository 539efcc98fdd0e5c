// Small helpers shared by the integration tests.
#pragma once

#include <chrono>
#include <functional>
#include <regex>
#include <string>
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

// The job id that `railstab run` logs on stderr ("job ID submitted"), or "".
inline std::string JobIdFromRunLog(const std::string& err) {
  std::smatch match;
  const std::regex pattern("job ([0-9a-z]+) submitted");
  return std::regex_search(err, match, pattern) ? match[1].str() : "";
}

inline bool WaitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

inline bool IsTerminal(v1::JobState state) {
  return state == v1::SUCCEEDED || state == v1::FAILED || state == v1::CANCELLED ||
         state == v1::INTERRUPTED;
}

inline bool IsTerminalEvent(const v1::JobEvent& e) {
  return e.has_state_change() && IsTerminal(e.state_change().state());
}

// Watches the job from `from_sequence` until an event satisfies `stop`; the
// events seen up to and including that one go to `*seen` (if given). False
// when the stream ended first (the job's terminal event went by without
// satisfying `stop`) or `timeout`, a failure guard, ran out.
inline bool WatchUntil(client::Connection& connection, const std::string& job_id,
                       const std::function<bool(const v1::JobEvent&)>& stop,
                       std::chrono::milliseconds timeout,
                       std::vector<v1::JobEvent>* seen = nullptr,
                       std::uint64_t from_sequence = 1) {
  auto context = connection.Context(timeout);
  v1::WatchJobRequest request;
  request.set_job_id(job_id);
  request.set_from_sequence(from_sequence);
  auto reader = connection.stub().WatchJob(context.get(), request);
  v1::JobEvent event;
  bool stopped = false;
  while (reader->Read(&event)) {
    if (seen) seen->push_back(event);
    if (stop(event)) {
      stopped = true;
      break;
    }
  }
  if (stopped) {
    context->TryCancel();
    while (reader->Read(&event)) {
    }
  }
  reader->Finish();
  return stopped;
}

// The state of the job's terminal event on the watch stream;
// JOB_STATE_UNSPECIFIED if none came within `timeout` (a failure guard).
inline v1::JobState WaitForTerminalState(client::Connection& connection,
                                         const std::string& job_id,
                                         std::chrono::milliseconds timeout,
                                         std::vector<v1::JobEvent>* seen = nullptr) {
  std::vector<v1::JobEvent> events;
  if (!WatchUntil(connection, job_id, IsTerminalEvent, timeout, &events)) return v1::JOB_STATE_UNSPECIFIED;
  if (seen) *seen = events;
  return events.back().state_change().state();
}

inline v1::Job SubmitJson(client::Connection& connection, const std::string& json);

}  // namespace railstab::testing

#include "adapter/spec_json.h"

namespace railstab::testing {
inline v1::Job SubmitJson(client::Connection& connection, const std::string& json) {
  return client::Submit(connection, jobs::ParseJobSpecJson(json));
}
}  // namespace railstab::testing
