// The O(N log N) two-objective ranking against pagmo's own definitions, and
// pagmo's hypervolume against a hand-computed staircase.
#include <random>

#include <gtest/gtest.h>
#include <pagmo/utils/hypervolume.hpp>
#include <pagmo/utils/multi_objective.hpp>

#include "optimise/nondominated_sort.h"

namespace railstab {
namespace {

std::vector<Objectives2> RandomPoints(std::size_t n, unsigned seed, int levels) {
  // Few distinct levels give many ties and duplicates, the hard cases.
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(0, levels - 1);
  std::vector<Objectives2> f(n);
  for (auto& p : f) p = {static_cast<double>(level(rng)), static_cast<double>(level(rng))};
  return f;
}

std::vector<pagmo::vector_double> ToPagmo(const std::vector<Objectives2>& f) {
  std::vector<pagmo::vector_double> out;
  for (const auto& p : f) out.push_back({p[0], p[1]});
  return out;
}

TEST(NonDominatedSort, RanksEqualPagmoFastNonDominatedSorting) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    for (int levels : {3, 10, 1000}) {
      const auto f = RandomPoints(300, seed, levels);
      const auto mine = SortNonDominated(f);
      const auto theirs = pagmo::fast_non_dominated_sorting(ToPagmo(f));
      const auto& ndr = std::get<3>(theirs);
      ASSERT_EQ(mine.fronts.size(), std::get<0>(theirs).size());
      for (std::size_t i = 0; i < f.size(); ++i) {
        EXPECT_EQ(static_cast<std::size_t>(mine.rank[i]), ndr[i]) << "point " << i;
      }
    }
  }
}

TEST(NonDominatedSort, CrowdingEqualsPagmoOnDistinctFront) {
  const auto f = RandomPoints(400, 7, 100000);
  const auto sorting = SortNonDominated(f);
  const auto cd = CrowdingDistances(f, sorting);
  for (const auto& front : sorting.fronts) {
    if (front.size() < 3) continue;
    std::vector<pagmo::vector_double> pts;
    for (auto i : front) pts.push_back({f[i][0], f[i][1]});
    const auto theirs = pagmo::crowding_distance(pts);
    for (std::size_t k = 0; k < front.size(); ++k) EXPECT_DOUBLE_EQ(cd[front[k]], theirs[k]);
  }
}

TEST(NonDominatedSort, SelectBestTakesSameFrontsAsPagmo) {
  const auto f = RandomPoints(200, 3, 100000);
  const auto mine = SelectBest(f, 100);
  const auto theirs = pagmo::select_best_N_mo(ToPagmo(f), 100);
  std::vector<std::size_t> a = mine, b(theirs.begin(), theirs.end());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
}

TEST(NonDominatedSort, FirstFrontIsMutuallyNonDominated) {
  const auto f = RandomPoints(500, 11, 50);
  const auto s = SortNonDominated(f);
  for (auto i : s.fronts[0]) {
    for (std::size_t j = 0; j < f.size(); ++j) {
      const bool dominates = f[j][0] <= f[i][0] && f[j][1] <= f[i][1] && f[j] != f[i];
      EXPECT_FALSE(dominates) << j << " dominates front member " << i;
    }
  }
}

TEST(Hypervolume, PagmoMatchesHandComputedStaircase) {
  // Points (1,3), (2,2), (3,1), reference (4,4): slabs 1x1 + 1x2 + 1x3 = 6.
  pagmo::hypervolume hv(std::vector<pagmo::vector_double>{{1, 3}, {2, 2}, {3, 1}}, true);
  EXPECT_DOUBLE_EQ(hv.compute({4, 4}), 6.0);
  // A dominated point adds nothing.
  pagmo::hypervolume hv2(std::vector<pagmo::vector_double>{{1, 3}, {2, 2}, {3, 1}, {3, 3}}, true);
  EXPECT_DOUBLE_EQ(hv2.compute({4, 4}), 6.0);
}

}  // namespace
}  // namespace railstab
