#include "latency_check.h"

#include <cmath>
#include <cstdio>
#include <thread>

#include <fmt/format.h>

#include "commands.h"
#include "hil/session/rt_support.h"

namespace railstab::client {

int LatencyCheckCommand(const LatencyCheckOptions& o) {
  if (!(o.period >= 1e-5 && o.period <= 0.1)) {
    std::fprintf(stderr, "railstab: --period must be in [1e-05, 0.1] s, got %g\n", o.period);
    return kExitRejected;
  }
  if (!(o.duration > 0 && o.duration <= 3600)) {
    std::fprintf(stderr, "railstab: --duration must be in (0, 3600] s, got %g\n", o.duration);
    return kExitRejected;
  }
  if (o.cpu >= 0 && static_cast<unsigned>(o.cpu) >= std::thread::hardware_concurrency()) {
    std::fprintf(stderr, "railstab: --cpu must be a core of this machine (0..%u), got %d\n",
                 std::thread::hardware_concurrency() - 1, o.cpu);
    return kExitRejected;
  }
  hil::RealtimeOptions rt;
  rt.cpu = o.cpu;
  rt.fifo = o.fifo;
  rt.priority = o.priority;
  rt.spin_us = o.spin_us;
  hil::RealtimeReport report;
  hil::LogHistogram lateness, period_error;
  std::uint64_t late_periods = 0;
  const std::int64_t P = static_cast<std::int64_t>(std::llround(o.period * 1e9));
  const std::uint64_t cycles = static_cast<std::uint64_t>(std::llround(o.duration / o.period));
  std::thread loop([&] {
    hil::RealtimeScope scope(rt, &report);
    const hil::Pacer pacer(o.spin_us);
    const std::int64_t t0 = hil::MonotonicNowNs() + P;
    std::int64_t previous = 0;
    for (std::uint64_t k = 0; k < cycles; ++k) {
      const std::int64_t target = t0 + static_cast<std::int64_t>(k) * P;
      const std::int64_t wake = pacer.WaitUntil(target);
      lateness.Add(wake - target);
      if (wake - target > P) ++late_periods;
      if (k > 0) period_error.Add(std::llabs(wake - previous - P));
      previous = wake;
    }
  });
  loop.join();
  const double edges[] = {5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000};
  if (o.json) {
    std::printf(
        "{\"cycles\": %llu, \"period_s\": %g, \"lateness_us\": {\"p50\": %g, \"p99\": %g, \"p999\": %g, "
        "\"max\": %g}, \"period_err_us\": {\"p50\": %g, \"p99\": %g, \"max\": %g}, \"late_by_a_period\": %llu, "
        "\"rt_policy\": \"%s\", \"mlockall\": \"%s\", \"cpu\": %d, \"preempt_rt\": %s}\n",
        static_cast<unsigned long long>(lateness.count()), o.period, lateness.QuantileUs(0.5),
        lateness.QuantileUs(0.99), lateness.QuantileUs(0.999), lateness.QuantileUs(1), period_error.QuantileUs(0.5),
        period_error.QuantileUs(0.99), period_error.QuantileUs(1), static_cast<unsigned long long>(late_periods),
        report.rt_policy.c_str(), report.mlockall.c_str(), report.cpu, report.preempt_rt ? "true" : "false");
    return kExitOk;
  }
  std::printf("railstab hil latency-check: %llu cycles of %g ms on CPU %d\n",
              static_cast<unsigned long long>(lateness.count()), o.period * 1e3, report.cpu);
  std::printf("  scheduling   %s\n  mlockall     %s\n  pinning      %s\n  dma latency  %s\n  timer slack  %s\n"
              "  kernel       %s%s\n",
              report.rt_policy.c_str(), report.mlockall.c_str(), report.pinning.c_str(), report.dma_latency.c_str(),
              report.timer_slack.c_str(), report.kernel.c_str(), report.preempt_rt ? " (PREEMPT_RT)" : "");
  std::printf("\nlateness (wake - target), us:  p50 %.0f  p99 %.0f  p99.9 %.0f  max %.1f\n",
              lateness.QuantileUs(0.5), lateness.QuantileUs(0.99), lateness.QuantileUs(0.999), lateness.QuantileUs(1));
  std::printf("period error |W_k - W_k-1 - P|, us:  p50 %.0f  p99 %.0f  max %.1f\n\n", period_error.QuantileUs(0.5),
              period_error.QuantileUs(0.99), period_error.QuantileUs(1));
  // The histogram: cycles whose lateness is below each edge, as a bar.
  std::printf("  lateness        cycles   share\n");
  double previous_share = 0;
  for (double edge : edges) {
    const double share = lateness.FractionBelowUs(edge);
    const std::uint64_t n = static_cast<std::uint64_t>(std::llround((share - previous_share) * lateness.count()));
    const int bar = static_cast<int>(std::lround(40 * (share - previous_share)));
    std::printf("  < %6.0f us  %9llu  %6.2f %%  %s\n", edge, static_cast<unsigned long long>(n),
                100 * (share - previous_share), std::string(static_cast<std::size_t>(bar), '#').c_str());
    previous_share = share;
  }
  const std::uint64_t rest = static_cast<std::uint64_t>(std::llround((1 - previous_share) * lateness.count()));
  std::printf("  >= %5.0f us  %9llu  %6.2f %%\n", edges[std::size(edges) - 1], static_cast<unsigned long long>(rest),
              100 * (1 - previous_share));
  std::printf("\nwakes later than one period: %llu. A HIL session at this period faults on a wake later than\n"
              "max_lag_periods (default 2) periods; docs/hil.md, \"Checking a machine\", says how to read this.\n",
              static_cast<unsigned long long>(late_periods));
  return kExitOk;
}

}  // namespace railstab::client
