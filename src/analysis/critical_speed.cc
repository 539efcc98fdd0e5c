#include "analysis/critical_speed.h"

#include <cassert>

namespace railstab {

CriticalSpeed SearchCriticalSpeed(const std::vector<double>& grid,
                                  const std::vector<bool>& unstable_on_grid,
                                  const std::function<bool(double)>& unstable_at,
                                  double tolerance, const RunControl& control) {
  assert(grid.size() == unstable_on_grid.size() && tolerance > 0);
  CriticalSpeed result;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!unstable_on_grid[i]) continue;
    if (i == 0) {
      result.speed = grid[0];
      result.unstable_at_start = true;
      return result;
    }
    double lo = grid[i - 1];
    double hi = grid[i];
    while (hi - lo > tolerance) {
      control.ThrowIfCancelled();
      const double mid = 0.5 * (lo + hi);
      (unstable_at(mid) ? hi : lo) = mid;
      ++result.bisection_steps;
    }
    result.speed = hi;
    return result;
  }
  return result;
}

}  // namespace railstab
