// Limits the server puts on a single job, checked before any work starts
// (ResourceExhausted naming the field beyond them). Plain numbers of library
// quantities: the conversion layer checks specs against them and the runner
// hands them to each job kind, so they sit below both.
#pragma once

#include <cstddef>
#include <cstdint>

namespace railstab {

struct ServiceLimits {
  std::size_t max_samples = 2'000'000;        // rows of one simulation (about 150 MB of series)
  double max_duration = 3600;                 // s of simulated time
  std::size_t max_track_rows = 2'000'000;     // rows of a tabulated track
  std::size_t max_speed_points = 10'000;      // speeds of an analysis grid
  std::size_t max_frequency_points = 100'000; // frequencies of a response
  // Optimisation: population x (generations + 1) candidates, the population,
  // and, in TIME_DOMAIN, candidates x samples of the case (the paper's
  // 2000 x 101 x 8001 = 1.6e9 is well inside).
  std::uint64_t max_evaluations = 2'000'000;
  int max_population = 20'000;
  double max_simulated_samples = 2e10;
};

}  // namespace railstab
