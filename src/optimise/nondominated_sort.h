// NSGA-II ranking for two objectives (minimisation), in O(N log N):
// non-domination ranks, crowding distances and the crowded-comparison
// selection of the best N (Deb et al. 2002), with the definitions pagmo2 uses
// (pagmo::fast_non_dominated_sorting, crowding_distance, select_best_N_mo):
// a dominates b when a <= b in both objectives and a < b in one; equal points
// share a front; a front of one or two points has infinite crowding; the two
// extremes of a front have infinite crowding.
//
// Where pagmo leaves an order to std::sort (ties), this code breaks ties by
// index so that the result is the same on every run.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace railstab {

using Objectives2 = std::array<double, 2>;

struct NonDominatedSorting {
  std::vector<std::vector<std::size_t>> fronts;  // fronts[0] is non-dominated
  std::vector<int> rank;                         // rank[i] = front of point i
};

// Fronts list their points in ascending index order.
NonDominatedSorting SortNonDominated(const std::vector<Objectives2>& f);

// Crowding distance of every point, computed within its own front.
std::vector<double> CrowdingDistances(const std::vector<Objectives2>& f,
                                      const NonDominatedSorting& sorting);

// Indices of the best n points: whole fronts in rank order, the last front
// cut by decreasing crowding distance.
std::vector<std::size_t> SelectBest(const std::vector<Objectives2>& f, std::size_t n);

}  // namespace railstab
