// The clocks a sampled loop can run on (docs/model.md, "The control loop").
// Before sample k the loop calls Tick(k); false stops the loop there.
//
//  - OfflineClock: as fast as possible; every 4096 samples it runs the
//    caller's block hook (stream rows, checkpoint), then checks cancellation
//    and reports progress (at most about 1 ms of work between checks).
//  - WallClock: paced to CLOCK_MONOTONIC with absolute sleeps, sample k due
//    at start + k * period; records how late each wake was.
//  - ExternalClock: stepped by an outside party (a co-simulation peer, a
//    lockstep emulator): Tick(k) blocks until step k has been granted or the
//    clock is closed. Thread-safe between the loop and the granting thread.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>

#include <time.h>

#include "core/run_control.h"

namespace railstab {

class OfflineClock {
 public:
  static constexpr std::size_t kBlock = 4096;
  // `control` may be null (no cancellation, no progress); `total` is the
  // number of samples the loop will take (for progress).
  OfflineClock(const RunControl* control, std::size_t total,
               std::function<void(std::size_t)> on_block = {})
      : control_(control), total_(total), on_block_(std::move(on_block)) {}

  bool Tick(std::size_t k) {
    if (control_ == nullptr || k == 0 || k % kBlock != 0) return true;
    if (on_block_) on_block_(k);
    if (control_->CancelRequested()) return false;
    control_->ReportProgress(static_cast<double>(k) / static_cast<double>(total_));
    return true;
  }

 private:
  const RunControl* control_;
  std::size_t total_;
  std::function<void(std::size_t)> on_block_;
};

class WallClock {
 public:
  // The first sample is due at the first Tick.
  explicit WallClock(double period);
  bool Tick(std::size_t k);
  // Wake time minus due time of the last Tick, s (>= 0 up to clock
  // resolution: an absolute sleep never wakes early).
  double last_lateness() const { return last_lateness_; }
  double max_lateness() const { return max_lateness_; }
  // Stops the loop at its next Tick.
  void Stop() { stopped_ = true; }

 private:
  std::int64_t period_ns_;
  timespec start_{};
  bool started_ = false;
  bool stopped_ = false;
  double last_lateness_ = 0, max_lateness_ = 0;
};

class ExternalClock {
 public:
  // Allows samples up to and including k - 1 + steps.
  void Grant(std::size_t steps);
  // Ends the run: a Tick waiting or to come returns false.
  void Close();
  bool Tick(std::size_t k);
  std::size_t granted() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::size_t granted_ = 0;  // samples 0 .. granted_ - 1 may run
  bool closed_ = false;
};

}  // namespace railstab
