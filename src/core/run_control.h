// What a long computation reports to whoever started it, and how it is asked
// to stop. The library knows no transport: the job runner adapts these
// callbacks to events. All callbacks are optional and are called on the
// computing thread; they must not block for long.
#pragma once

#include <atomic>
#include <functional>

#include "core/time_series.h"

namespace railstab {

struct RunControl {
  // Fraction done in [0, 1].
  std::function<void(double fraction)> on_progress;
  // Set by another thread to ask the run to stop; the run stops at its next
  // check (at least every few milliseconds of work) by throwing Cancelled, or,
  // where its header says so, by returning what it has so far.
  const std::atomic<bool>* cancel = nullptr;
  // Set with `cancel` by an emergency stop: a HIL session skips its ramp and
  // goes to the safe state at once; other runs treat it as a cancel.
  const std::atomic<bool>* emergency_stop = nullptr;
  // A run that keeps a time series shows it while it grows: `series` holds
  // the rows computed so far, of `total_rows` expected. Rows already shown
  // never change.
  std::function<void(const TimeSeries& series, std::size_t total_rows)> on_series;

  bool CancelRequested() const {
    return cancel != nullptr && cancel->load(std::memory_order_relaxed);
  }
  void ReportProgress(double fraction) const {
    if (on_progress) on_progress(fraction);
  }
  // Throws Cancelled if a stop was requested.
  void ThrowIfCancelled() const;
};

}  // namespace railstab
