// The job operations the CLI is made of, on a Connection: submit, follow a
// job's events to its end (reconnecting from the last sequence number when
// the connection drops), fetch result files into a folder.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "connection.h"

namespace railstab::client {

v1::Job Submit(Connection& connection, const v1::JobSpec& spec);
v1::Job GetJob(Connection& connection, const std::string& job_id, bool include_spec = false);
v1::Job CancelJob(Connection& connection, const std::string& job_id);

// Streams the job's events from `from_sequence` to `on_event` until the
// terminal state change, then returns the final job record. Retries
// UNAVAILABLE up to `retries` times, resuming after the last event seen.
v1::Job FollowJob(Connection& connection, const std::string& job_id,
                  const std::function<void(const v1::JobEvent&)>& on_event,
                  std::uint64_t from_sequence = 1, int retries = 5);

// Writes every result file of a finished job into `folder` (created);
// returns the file names.
std::vector<std::string> FetchResults(Connection& connection, const std::string& job_id,
                                      const std::filesystem::path& folder);

}  // namespace railstab::client
