// Paper-scale PID optimisation timings (issue 4) and the NSGA-II bookkeeping
// that sits around the evaluations. A plain timing program:
//
//   optimisation_bench overhead                       pagmo nsga2 vs own step
//   optimisation_bench run MODE POP GEN THREADS       MODE = time | spectral
//                                                     (or TIME_DOMAIN | SPECTRAL)
//   optimisation_bench parts                          per-candidate costs
//
// e.g. `optimisation_bench run time 2000 100 2`. Prints wall time,
// evaluations per second and per second per thread; the machine load is
// printed alongside (figures are only comparable at similar load).
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <optional>
#include <random>
#include <span>
#include <string>

#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/utils/multi_objective.hpp>

#include "optimise/candidate_evaluator.h"
#include "optimise/nondominated_sort.h"
#include "optimise/pid_optimisation.h"
#include "solve/linear_simulation.h"

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string Load() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// A two-objective problem that costs nothing to evaluate (ZDT1-like, 3 vars).
struct FreeProblem {
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const double g = 1 + 4.5 * (x[1] + x[2]);
    return {x[0], g * (1 - std::sqrt(x[0] / g))};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {{0, 0, 0}, {1, 1, 1}};
  }
  pagmo::vector_double::size_type get_nobj() const { return 2; }
};

void Overhead() {
  const int n = 2000;
  pagmo::population pop(pagmo::problem(FreeProblem{}), n, 1);
  pagmo::algorithm algo(pagmo::nsga2(1, 0.95, 10, 0.01, 50, 1));
  const int gens = 10;
  auto t = Clock::now();
  for (int g = 0; g < gens; ++g) pop = algo.evolve(pop);
  std::printf("pagmo::nsga2 gen=1 evolve, population %d, free problem: %.4f s/generation\n", n,
              Since(t) / gens);

  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<pagmo::vector_double> pts(2 * n);
  std::vector<railstab::Objectives2> mine(2 * n);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double a = u(rng), b = u(rng);
    pts[i] = {a, 1 - std::sqrt(a) + 0.5 * b};
    mine[i] = {pts[i][0], pts[i][1]};
  }
  t = Clock::now();
  for (int k = 0; k < 3; ++k) pagmo::fast_non_dominated_sorting(pts);
  std::printf("pagmo::fast_non_dominated_sorting, %d points: %.4f s\n", 2 * n, Since(t) / 3);
  t = Clock::now();
  for (int k = 0; k < 3; ++k) pagmo::select_best_N_mo(pts, n);
  std::printf("pagmo::select_best_N_mo, %d -> %d: %.4f s\n", 2 * n, n, Since(t) / 3);
  t = Clock::now();
  const int reps = 50;
  for (int k = 0; k < reps; ++k) {
    const auto best = railstab::SelectBest(mine, n);
    std::vector<railstab::Objectives2> kept;
    for (auto i : best) kept.push_back(mine[i]);
    const auto s = railstab::SortNonDominated(kept);
    (void)railstab::CrowdingDistances(kept, s);
  }
  std::printf("own SelectBest %d -> %d + ranking and crowding of %d: %.5f s/generation\n", 2 * n,
              n, n, Since(t) / reps);
}

// The objective mode named `mode`, case-insensitively: time or TIME_DOMAIN,
// spectral or SPECTRAL.
std::optional<railstab::ObjectiveMode> ParseMode(std::string mode) {
  for (char& ch : mode) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (mode == "spectral") return railstab::ObjectiveMode::kSpectral;
  if (mode == "time" || mode == "time_domain") return railstab::ObjectiveMode::kTimeDomain;
  return std::nullopt;
}

void Run(railstab::ObjectiveMode objective_mode, int population, int generations, int threads) {
  const std::string mode =
      objective_mode == railstab::ObjectiveMode::kSpectral ? "spectral" : "time";
  railstab::OptimisationConfig c;
  c.case_config.controller = railstab::ControllerConfig{};  // 30 ms delay, IDEAL, 8 s at 1 kHz
  c.population = population;
  c.generations = generations;
  c.threads = threads;
  c.objective_mode = objective_mode;
  std::printf("load before: %s\n", Load().c_str());
  const auto t = Clock::now();
  railstab::PidOptimisation o(c);
  const double setup = Since(t);
  while (!o.Done()) o.Step();
  const double wall = Since(t);
  const railstab::FinalReport r = o.Result();
  const double rate = static_cast<double>(r.evaluations) / wall;
  std::printf(
      "%s %d x %d, %d thread(s): wall %.2f s (setup %.2f s), %llu evaluations, %.0f eval/s, "
      "%.0f eval/s/thread, front %zu, hypervolume %.6g (ref %.6g m, %.6g rad)\n",
      mode.c_str(), population, generations, threads, wall, setup,
      static_cast<unsigned long long>(r.evaluations), rate, rate / threads, r.pareto.size(),
      r.hypervolume, r.reference_point[0], r.reference_point[1]);
  std::printf(
      "exact checks %llu, screen fallbacks %llu, screen errors caught %llu, reused "
      "evaluations %llu\n",
      static_cast<unsigned long long>(r.exact_checks),
      static_cast<unsigned long long>(r.screen_fallbacks),
      static_cast<unsigned long long>(r.screen_errors_caught),
      static_cast<unsigned long long>(r.reused_evaluations));
  if (r.has_selected) {
    std::printf("selected kp %.3f ki %.3f kd %.3f: y_s %.4g m, phi_s %.4g rad\n", r.selected.kp,
                r.selected.ki, r.selected.kd, r.selected.y_s, r.selected.phi_s);
  }
  std::printf("load after: %s\n", Load().c_str());
}

// Per-candidate cost of each stage on the paper case (30 ms, IDEAL), over
// the same random candidates from the default box.
void Parts() {
  railstab::OptimisationConfig c;
  c.case_config.controller = railstab::ControllerConfig{};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 200);
  std::vector<railstab::Decision> xs(400);
  for (auto& x : xs) x = {u(rng), u(rng), u(rng)};
  std::printf("load before: %s\n", Load().c_str());
  for (const auto mode : {railstab::ObjectiveMode::kSpectral, railstab::ObjectiveMode::kTimeDomain}) {
    c.objective_mode = mode;
    auto t = Clock::now();
    const railstab::CandidateEvaluator e(c);
    std::printf("%s setup: %.3f s, screen grid %zu points\n",
                mode == railstab::ObjectiveMode::kSpectral ? "spectral" : "time", Since(t),
                e.screen().grid_points());
    // CPU time of this (single) thread, so that other load on the machine
    // inflates the figure less than wall time would.
    auto time = [&](const char* what, auto&& f) {
      const std::clock_t c0 = std::clock();
      int reps = 0;
      double sink = 0;
      do {
        for (const auto& x : xs) sink += f(x);
        ++reps;
      } while (std::clock() - c0 < CLOCKS_PER_SEC);
      const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      std::printf("  %-22s %9.1f us CPU/candidate (checksum %g)\n", what,
                  1e6 * cpu / (reps * static_cast<double>(xs.size())), sink / reps);
    };
    if (mode == railstab::ObjectiveMode::kSpectral) {
      time("screen", [&](const railstab::Decision& x) {
        const auto k = e.Controller(x);
        return e.screen().Check(k.lateral, k.yaw_gains()).stable ? 1.0 : 0.0;
      });
      {
        // The same screen over chunks of 16, the lanes side by side.
        std::vector<railstab::PidGains> lat, yaw;
        for (const auto& x : xs) {
          const auto k = e.Controller(x);
          lat.push_back(k.lateral);
          yaw.push_back(k.yaw_gains());
        }
        for (const auto isa : {railstab::BatchIsa::kPortable, railstab::BatchIsa::kAvx2}) {
          if (!railstab::BatchIsaAvailable(isa)) continue;
          std::vector<railstab::ScreenVerdict> v(xs.size());
          railstab::ScreenBatchStats stats;
          std::size_t handed = 0, bisected = 0;
          const std::clock_t c0 = std::clock();
          int reps = 0;
          do {
            for (std::size_t i = 0; i < xs.size(); i += 16) {
              const std::size_t n = std::min<std::size_t>(16, xs.size() - i);
              e.screen().CheckBatch(std::span<const railstab::PidGains>(lat.data() + i, n),
                                    std::span<const railstab::PidGains>(yaw.data() + i, n),
                                    std::span<railstab::ScreenVerdict>(v.data() + i, n), isa,
                                    &stats);
              handed += stats.scalar_checks;
              bisected += stats.bisected_steps;
            }
            ++reps;
          } while (std::clock() - c0 < CLOCKS_PER_SEC);
          const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
          int stable = 0;
          for (const auto& s : v) stable += s.stable ? 1 : 0;
          const double per = reps * static_cast<double>(xs.size());
          std::printf(
              "  %-22s %9.1f us CPU/candidate (%d of %zu stable; %.2f grid steps bisected, "
              "%.1f %% to Check)\n",
              isa == railstab::BatchIsa::kAvx2 ? "screen batch, AVX2" : "screen batch, portable",
              1e6 * cpu / per, stable, xs.size(), static_cast<double>(bisected) / per,
              100.0 * static_cast<double>(handed) / per);
        }
      }
      time("exact eigenvalues", [&](const railstab::Decision& x) {
        return e.ExactlyStable(x) ? 1.0 : 0.0;
      });
    }
    time("objectives", [&](const railstab::Decision& x) { return e.Objectives(x)[0]; });
    // Whole evaluations (screen, then objectives of the feasible ones), one
    // at a time and in chunks of 16 as the optimiser runs them.
    time("evaluate", [&](const railstab::Decision& x) { return e.Evaluate(x).objectives[0]; });
    {
      const std::clock_t c0 = std::clock();
      int reps = 0;
      double sink = 0;
      std::vector<railstab::Evaluation> out(xs.size());
      do {
        for (std::size_t i = 0; i < xs.size(); i += 16) {
          const std::size_t n = std::min<std::size_t>(16, xs.size() - i);
          e.EvaluateBatch(std::span<const railstab::Decision>(xs.data() + i, n),
                          std::span<railstab::Evaluation>(out.data() + i, n));
        }
        for (const auto& v : out) sink += v.objectives[0];
        ++reps;
      } while (std::clock() - c0 < CLOCKS_PER_SEC);
      const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      int feasible = 0;
      for (const auto& v : out) feasible += v.feasible ? 1 : 0;
      std::printf("  %-22s %9.1f us CPU/candidate (checksum %g; %d of %zu feasible)\n",
                  "evaluate, chunks of 16", 1e6 * cpu / (reps * static_cast<double>(xs.size())),
                  sink / reps, feasible, xs.size());
    }
    if (mode == railstab::ObjectiveMode::kTimeDomain) {
      // The batched kernel alone, both builds, on all 400 candidates (the
      // unstable ones cost the same per sample).
      const railstab::LinearSimulationCase sim(c.case_config);
      std::vector<railstab::ControllerConfig> ks;
      for (const auto& x : xs) ks.push_back(e.Controller(x));
      std::vector<std::array<double, 2>> out(ks.size());
      for (const auto isa : {railstab::BatchIsa::kPortable, railstab::BatchIsa::kAvx2}) {
        if (!railstab::BatchIsaAvailable(isa)) continue;
        const std::clock_t c0 = std::clock();
        int reps = 0;
        do {
          sim.ObjectivesBatch(ks, out, isa);
          ++reps;
        } while (std::clock() - c0 < CLOCKS_PER_SEC);
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        std::printf("  %-22s %9.1f us CPU/candidate\n",
                    isa == railstab::BatchIsa::kAvx2 ? "objectives, AVX2" : "objectives, portable",
                    1e6 * cpu / (reps * static_cast<double>(ks.size())));
      }
    }
  }
  std::printf("load after: %s\n", Load().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "overhead";
  if (what == "overhead") {
    Overhead();
  } else if (what == "parts") {
    Parts();
  } else if (what == "run" && argc == 6 && ParseMode(argv[2])) {
    Run(*ParseMode(argv[2]), std::atoi(argv[3]), std::atoi(argv[4]), std::atoi(argv[5]));
  } else {
    std::fprintf(stderr, "usage: %s overhead | parts | run time|spectral POP GEN THREADS\n", argv[0]);
    return 2;
  }
  return 0;
}
