#include "control/loop_clock.h"

#include <algorithm>
#include <cerrno>
#include <cmath>

namespace railstab {

namespace {

constexpr std::int64_t kNs = 1'000'000'000;

timespec Add(timespec t, std::int64_t ns) {
  const std::int64_t total = t.tv_nsec + ns;
  t.tv_sec += static_cast<time_t>(total / kNs);
  t.tv_nsec = static_cast<long>(total % kNs);
  return t;
}

double Seconds(const timespec& a, const timespec& b) {  // a - b
  return static_cast<double>(a.tv_sec - b.tv_sec) + 1e-9 * static_cast<double>(a.tv_nsec - b.tv_nsec);
}

}  // namespace

WallClock::WallClock(double period)
    : period_ns_(static_cast<std::int64_t>(std::llround(period * 1e9))) {}

bool WallClock::Tick(std::size_t k) {
  if (stopped_) return false;
  if (!started_) {
    clock_gettime(CLOCK_MONOTONIC, &start_);
    started_ = true;
  }
  // Due times from the start, never from the last wake: lateness does not
  // accumulate into drift.
  const timespec due = Add(start_, static_cast<std::int64_t>(k) * period_ns_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, nullptr) == EINTR) {
  }
  timespec woke{};
  clock_gettime(CLOCK_MONOTONIC, &woke);
  last_lateness_ = Seconds(woke, due);
  max_lateness_ = std::max(max_lateness_, last_lateness_);
  return !stopped_;
}

void ExternalClock::Grant(std::size_t steps) {
  {
    std::lock_guard lock(mutex_);
    granted_ += steps;
  }
  changed_.notify_all();
}

void ExternalClock::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool ExternalClock::Tick(std::size_t k) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return closed_ || k < granted_; });
  return !closed_;
}

std::size_t ExternalClock::granted() const {
  std::lock_guard lock(mutex_);
  return granted_;
}

}  // namespace railstab
