// Runs fn(i) for i in [0, n) on the process-wide TBB pool, so that every
// caller (each optimisation job on its own runner worker) shares the same
// cores instead of starting threads of its own. The order of evaluation is
// arbitrary: fn must be a pure function of i writing only its own slot. The
// first exception thrown by any fn is rethrown here once the others stopped;
// after it, items not yet started are skipped (so a cancellation thrown from
// fn ends the loop at the next item).
//
// `threads` <= 1 runs every item on the calling thread, in order; more uses
// the shared arena, whose width (the hardware threads) bounds it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

namespace railstab {

// One arena for the process, as wide as the machine. The runner's worker
// threads that call ParallelFor join it; TBB's own workers fill the rest.
inline tbb::task_arena& SharedArena() {
  static tbb::task_arena arena(
      static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  return arena;
}

template <class Fn>
void ParallelFor(std::size_t n, int threads, Fn&& fn) {
  if (threads <= 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  SharedArena().execute([&] {
    // Isolated: a thread waiting here only runs this call's items, never a
    // concurrent job's, so one job's cancellation or end is not held up by
    // another's work. Its own context: one job's exception cancels only its
    // own items.
    tbb::this_task_arena::isolate([&] {
      tbb::task_group_context context(tbb::task_group_context::isolated);
      // One item per task: an item is an evaluation (~0.5 ms and up), so the
      // task overhead is negligible and the load balances like a counter.
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, n, 1),
          [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t i = range.begin(); i != range.end(); ++i) fn(i);
          },
          tbb::simple_partitioner(), context);
    });
  });
}

}  // namespace railstab
