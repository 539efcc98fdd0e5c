// Linear critical speed: the lowest speed of a range with an unstable mode
// (docs/analysis.md), bracketed on the speed grid and bisected.
//
// The grid is scanned upwards; the first unstable grid speed after a stable
// one brackets the crossing, which is bisected until the bracket is at most
// `tolerance` wide. The result is the bracket's upper end: the lowest speed
// actually found unstable, so the true crossing lies in (result - tolerance,
// result]. A range that is unstable at its first speed reports that speed
// with `unstable_at_start` set: the crossing is at or below it.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "core/run_control.h"

namespace railstab {

struct CriticalSpeed {
  std::optional<double> speed;  // m/s; none when the whole range is stable
  bool unstable_at_start = false;
  int bisection_steps = 0;
};

// `unstable_on_grid[i]` is the verdict at `grid[i]` (ascending);
// `unstable_at(v)` evaluates a speed inside a bracket.
CriticalSpeed SearchCriticalSpeed(const std::vector<double>& grid,
                                  const std::vector<bool>& unstable_on_grid,
                                  const std::function<bool(double)>& unstable_at,
                                  double tolerance, const RunControl& control);

}  // namespace railstab
