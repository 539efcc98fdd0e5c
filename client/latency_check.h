// `railstab hil latency-check` (docs/hil.md, "Checking a machine"): the
// session's real-time loop with no plant and no link, paced on
// CLOCK_MONOTONIC with the session's real-time set-up, printing the lateness
// histogram so that a user can judge a machine before a test.
#pragma once

#include <string>

namespace railstab::client {

struct LatencyCheckOptions {
  double duration = 10;   // s
  double period = 1e-3;   // s
  int cpu = -1;           // -1: the last core
  bool fifo = true;
  int priority = 80;
  int spin_us = 0;
  bool json = false;
};

int LatencyCheckCommand(const LatencyCheckOptions& options);

}  // namespace railstab::client
