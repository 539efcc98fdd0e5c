// What the real-time loop needs from Linux (docs/hil.md, "Pacing"), and the
// allocation-free histogram its timing goes into.
//
//  - PrepareRealtimeThread, on the RT thread before START: mlockall, a
//    prefaulted stack, the thread pinned to its core and every other thread
//    of the process moved off it, SCHED_FIFO when permitted (else timer
//    slack 1 ns under SCHED_OTHER), /dev/cpu_dma_latency held at 0. Each
//    step's outcome goes into the provenance, never silently.
//  - Pacer: absolute sleeps on CLOCK_MONOTONIC, optionally spinning the last
//    microseconds before the target.
//  - LogHistogram: 1 us bins to 1 ms, then 5 % bins to 100 s; exact maximum;
//    fixed storage, no allocation.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "hil/session/session_config.h"

namespace railstab::hil {

std::int64_t MonotonicNowNs();

struct RealtimeReport {
  std::string rt_policy = "SCHED_OTHER";  // "SCHED_FIFO 80" or "SCHED_OTHER (FIFO refused: ...)"
  bool fifo = false;
  std::string mlockall = "not requested";  // "ok" or the error
  int cpu = -1;                            // the core the RT thread is pinned to (-1: not pinned)
  std::string pinning;                     // "ok, 12 other threads moved" or the error
  std::string dma_latency = "not requested";
  std::string timer_slack = "default";
  std::string kernel;                      // uname -r -v
  bool preempt_rt = false;
};

class RealtimeScope {
 public:
  // Prepares the calling thread; restores the other threads' affinity, the
  // DMA latency request and the scheduling when destroyed.
  RealtimeScope(const RealtimeOptions& options, RealtimeReport* report);
  ~RealtimeScope();
  RealtimeScope(const RealtimeScope&) = delete;
  RealtimeScope& operator=(const RealtimeScope&) = delete;

 private:
  int dma_fd_ = -1;
  bool moved_ = false;
  std::array<std::uint64_t, 16> all_cpus_{};  // cpu_set_t bits of the process at start
};

// The kernel's name and whether it is PREEMPT_RT (for the provenance and
// the latency check).
void DescribeKernel(RealtimeReport* report);

class Pacer {
 public:
  explicit Pacer(int spin_us) : spin_ns_(static_cast<std::int64_t>(spin_us) * 1000) {}
  // Sleeps until `target_ns` (CLOCK_MONOTONIC); returns the wake time. A
  // target in the past returns at once.
  std::int64_t WaitUntil(std::int64_t target_ns) const;

 private:
  std::int64_t spin_ns_;
};

class LogHistogram {
 public:
  static constexpr int kLinearBins = 1000;  // 1 us each, 0..1 ms
  static constexpr int kLogBins = 300;      // 5 % each from 1 ms (to about 2e9 ms)
  void Add(std::int64_t ns);
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  // The upper edge of the bin holding quantile q (0..1), in us; the exact
  // maximum for q = 1; 0 when empty.
  double QuantileUs(double q) const;
  void Merge(const LogHistogram& other);
  // Share of the samples in bins whose upper edge is at most `us`.
  double FractionBelowUs(double us) const;

 private:
  static int Bin(std::int64_t ns);
  static double UpperEdgeUs(int bin);
  std::array<std::uint64_t, kLinearBins + kLogBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace railstab::hil
