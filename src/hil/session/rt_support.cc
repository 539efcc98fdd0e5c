#include "hil/session/rt_support.h"

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

namespace railstab::hil {

std::int64_t MonotonicNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

namespace {

std::string Errno(const char* what, int error) { return fmt::format("{}: {}", what, std::strerror(error)); }

// Touches a stack region so that page faults happen now, not in the loop.
__attribute__((noinline)) void PrefaultStack() {
  constexpr std::size_t kBytes = 256 * 1024;
  unsigned char stack[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) stack[i] = 0;
  // The array escapes into an empty asm that may read memory, so the stores stay.
  asm volatile("" : : "r"(stack) : "memory");
}

int LastCpu(const cpu_set_t& set) {
  for (int c = CPU_SETSIZE - 1; c >= 0; --c)
    if (CPU_ISSET(c, &set)) return c;
  return 0;
}

}  // namespace

void DescribeKernel(RealtimeReport* report) {
  utsname u{};
  if (uname(&u) == 0) report->kernel = fmt::format("{} {}", u.release, u.version);
  std::ifstream rt("/sys/kernel/realtime");
  int flag = 0;
  report->preempt_rt = (rt >> flag && flag == 1) || report->kernel.find("PREEMPT_RT") != std::string::npos;
}

RealtimeScope::RealtimeScope(const RealtimeOptions& options, RealtimeReport* report) {
  DescribeKernel(report);
  if (options.lock_memory) {
    report->mlockall = mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? "ok" : Errno("mlockall", errno);
  }
  PrefaultStack();

  cpu_set_t process{};
  if (sched_getaffinity(0, sizeof process, &process) == 0) {
    static_assert(sizeof(cpu_set_t) >= sizeof all_cpus_);
    std::memcpy(all_cpus_.data(), &process, sizeof all_cpus_);
    const int cpu = options.cpu >= 0 ? options.cpu : LastCpu(process);
    cpu_set_t mine{};
    CPU_SET(cpu, &mine);
    if (pthread_setaffinity_np(pthread_self(), sizeof mine, &mine) != 0) {
      report->pinning = fmt::format("cannot pin to CPU {}", cpu);
    } else {
      report->cpu = cpu;
      // Every other thread of the process off the RT core (when another exists).
      cpu_set_t others = process;
      CPU_CLR(cpu, &others);
      int moved = 0, failed = 0;
      const pid_t self = static_cast<pid_t>(syscall(SYS_gettid));
      if (CPU_COUNT(&others) > 0) {
        if (DIR* dir = opendir("/proc/self/task")) {
          while (dirent* e = readdir(dir)) {
            const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
            if (tid <= 0 || tid == self) continue;
            (sched_setaffinity(tid, sizeof others, &others) == 0 ? moved : failed)++;
          }
          closedir(dir);
        }
        moved_ = true;
      }
      report->pinning = CPU_COUNT(&others) > 0
                            ? fmt::format("ok, {} other thread(s) moved off CPU {}{}", moved, cpu,
                                          failed ? fmt::format(", {} could not be moved", failed) : "")
                            : fmt::format("ok, CPU {} is the process's only core: nothing moved", cpu);
    }
  } else {
    report->pinning = Errno("sched_getaffinity", errno);
  }

  if (options.fifo) {
    sched_param p{};
    p.sched_priority = options.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (rc == 0) {
      report->fifo = true;
      report->rt_policy = fmt::format("SCHED_FIFO {}", options.priority);
    } else {
      report->rt_policy = fmt::format("SCHED_OTHER (SCHED_FIFO {} refused: {})", options.priority, std::strerror(rc));
    }
  } else {
    report->rt_policy = "SCHED_OTHER (FIFO not requested)";
  }
  if (!report->fifo) {
    // Ordinary threads get 50 us of timer slack; 1 ns is the least.
    report->timer_slack = prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0) == 0 ? "1 ns" : Errno("PR_SET_TIMERSLACK", errno);
  }
  if (options.dma_latency) {
    dma_fd_ = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    if (dma_fd_ < 0) {
      report->dma_latency = Errno("/dev/cpu_dma_latency", errno);
    } else {
      const std::int32_t zero = 0;
      report->dma_latency = write(dma_fd_, &zero, sizeof zero) == sizeof zero ? "held at 0 us"
                                                                               : Errno("write", errno);
    }
  }
}

RealtimeScope::~RealtimeScope() {
  if (dma_fd_ >= 0) close(dma_fd_);
  sched_param p{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
  if (moved_) {
    cpu_set_t all{};
    std::memcpy(&all, all_cpus_.data(), sizeof all_cpus_);
    if (DIR* dir = opendir("/proc/self/task")) {
      while (dirent* e = readdir(dir)) {
        const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
        if (tid > 0) sched_setaffinity(tid, sizeof all, &all);
      }
      closedir(dir);
    }
  }
}

std::int64_t Pacer::WaitUntil(std::int64_t target_ns) const {
  const std::int64_t sleep_to = target_ns - spin_ns_;
  timespec ts{static_cast<time_t>(sleep_to / 1'000'000'000), static_cast<long>(sleep_to % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  std::int64_t now = MonotonicNowNs();
  while (now < target_ns && spin_ns_ > 0) now = MonotonicNowNs();
  return now;
}

int LogHistogram::Bin(std::int64_t ns) {
  if (ns < 0) ns = 0;
  if (ns < 1'000'000) return static_cast<int>(ns / 1000);
  const int b = kLinearBins + static_cast<int>(std::log(static_cast<double>(ns) / 1e6) / std::log(1.05));
  return std::min(b, kLinearBins + kLogBins - 1);
}

double LogHistogram::UpperEdgeUs(int bin) {
  if (bin < kLinearBins) return bin + 1.0;
  return 1000.0 * std::pow(1.05, bin - kLinearBins + 1);
}

void LogHistogram::Add(std::int64_t ns) {
  ++bins_[Bin(ns)];
  ++count_;
  if (ns > max_ns_) max_ns_ = ns;
}

double LogHistogram::FractionBelowUs(double us) const {
  if (count_ == 0) return 0;
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < bins_.size() && UpperEdgeUs(static_cast<int>(i)) <= us + 1e-9; ++i) n += bins_[i];
  return static_cast<double>(n) / static_cast<double>(count_);
}

void LogHistogram::Merge(const LogHistogram& other) {
  for (std::size_t i = 0; i < bins_.size(); ++i) bins_[i] += other.bins_[i];
  count_ += other.count_;
  if (other.max_ns_ > max_ns_) max_ns_ = other.max_ns_;
}

double LogHistogram::QuantileUs(double q) const {
  if (count_ == 0) return 0;
  if (q >= 1) return max_ns_ * 1e-3;
  const double rank = std::ceil(q * static_cast<double>(count_));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (static_cast<double>(seen) >= rank && seen > 0) {
      return std::min(UpperEdgeUs(static_cast<int>(i)), max_ns_ * 1e-3);
    }
  }
  return max_ns_ * 1e-3;
}

}  // namespace railstab::hil
