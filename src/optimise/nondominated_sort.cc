#include "optimise/nondominated_sort.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace railstab {

NonDominatedSorting SortNonDominated(const std::vector<Objectives2>& f) {
  const std::size_t n = f.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
  NonDominatedSorting s;
  s.rank.assign(n, 0);
  // In lexicographic order, a front's last member has its smallest f2; p is
  // dominated by front k iff that member has f2 < p.f2, or the same f2 and a
  // smaller f1. Domination by front k implies domination by front k - 1, so
  // the first front that does not dominate p is found by bisection.
  std::vector<std::size_t> last;  // last member of each front
  for (const std::size_t p : order) {
    auto dominates = [&](std::size_t q) {
      return f[q][1] < f[p][1] || (f[q][1] == f[p][1] && f[q][0] < f[p][0]);
    };
    std::size_t lo = 0, hi = last.size();
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (dominates(last[mid])) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    if (lo == last.size()) {
      last.push_back(p);
      s.fronts.emplace_back();
    } else {
      last[lo] = p;
    }
    s.rank[p] = static_cast<int>(lo);
    s.fronts[lo].push_back(p);
  }
  for (auto& front : s.fronts) std::sort(front.begin(), front.end());
  return s;
}

namespace {

void FrontCrowding(const std::vector<Objectives2>& f, const std::vector<std::size_t>& front,
                   std::vector<double>& cd) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (front.size() <= 2) {
    for (const std::size_t i : front) cd[i] = kInf;
    return;
  }
  for (const std::size_t i : front) cd[i] = 0;
  std::vector<std::size_t> sorted = front;
  for (int m = 0; m < 2; ++m) {
    std::stable_sort(sorted.begin(), sorted.end(),
                     [&](std::size_t a, std::size_t b) { return f[a][m] < f[b][m]; });
    const double range = f[sorted.back()][m] - f[sorted.front()][m];
    cd[sorted.front()] = kInf;
    cd[sorted.back()] = kInf;
    if (range == 0) continue;
    for (std::size_t j = 1; j + 1 < sorted.size(); ++j) {
      cd[sorted[j]] += (f[sorted[j + 1]][m] - f[sorted[j - 1]][m]) / range;
    }
  }
}

}  // namespace

std::vector<double> CrowdingDistances(const std::vector<Objectives2>& f,
                                      const NonDominatedSorting& sorting) {
  std::vector<double> cd(f.size(), 0);
  for (const auto& front : sorting.fronts) FrontCrowding(f, front, cd);
  return cd;
}

std::vector<std::size_t> SelectBest(const std::vector<Objectives2>& f, std::size_t n) {
  const NonDominatedSorting s = SortNonDominated(f);
  std::vector<std::size_t> best;
  best.reserve(n);
  for (const auto& front : s.fronts) {
    if (best.size() + front.size() <= n) {
      best.insert(best.end(), front.begin(), front.end());
      if (best.size() == n) break;
      continue;
    }
    std::vector<double> cd(f.size(), 0);
    FrontCrowding(f, front, cd);
    std::vector<std::size_t> byCrowding = front;
    std::stable_sort(byCrowding.begin(), byCrowding.end(),
                     [&](std::size_t a, std::size_t b) { return cd[a] > cd[b]; });
    best.insert(best.end(), byCrowding.begin(),
                byCrowding.begin() + static_cast<std::ptrdiff_t>(n - best.size()));
    break;
  }
  return best;
}

}  // namespace railstab
