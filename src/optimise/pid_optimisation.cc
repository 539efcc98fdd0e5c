#include "optimise/pid_optimisation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <pagmo/utils/genetic_operators.hpp>
#include <pagmo/utils/hypervolume.hpp>

#include "core/errors.h"
#include "optimise/nondominated_sort.h"
#include "optimise/parallel_for.h"

namespace railstab {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// pagmo's binary tournament (mo_tournament_selection): lower rank wins, then
// larger crowding distance, then a fair coin.
std::size_t Tournament(std::size_t a, std::size_t b, const std::vector<int>& rank,
                       const std::vector<double>& cd, std::mt19937& rng) {
  if (rank[a] != rank[b]) return rank[a] < rank[b] ? a : b;
  if (cd[a] != cd[b]) return cd[a] > cd[b] ? a : b;
  std::uniform_real_distribution<> coin(0., 1.);
  return coin(rng) < 0.5 ? a : b;
}

}  // namespace

struct PidOptimisation::State {
  OptimisationConfig config;
  CandidateEvaluator evaluator;
  int threads = 1;
  int n_var = 3;
  std::array<double, 2> reference{0, 0};
  std::pair<std::vector<double>, std::vector<double>> bounds;
  std::mt19937 rng;
  std::vector<Individual> population;
  int generation = -1;
  std::uint64_t evaluations = 0;
  double elapsed = 0;
  std::vector<GenerationRow> history;
  std::uint64_t exact_checks = 0, screen_fallbacks = 0, screen_errors_caught = 0;
  std::uint64_t reused = 0;
  bool exact_verified = false;
  std::shared_ptr<BatchEvaluation> batches;  // null: the local pool

  explicit State(const OptimisationConfig& c) : config(c), evaluator(c) {
    threads = c.threads > 0 ? c.threads
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    n_var = c.variables();
    bounds.first = {c.kp_range.lo, c.ki_range.lo, c.kd_range.lo};
    bounds.second = {c.kp_range.hi, c.ki_range.hi, c.kd_range.hi};
    if (c.separate_gains) {
      bounds.first.insert(bounds.first.end(),
                          {c.kp_yaw_range.lo, c.ki_yaw_range.lo, c.kd_yaw_range.lo});
      bounds.second.insert(bounds.second.end(),
                           {c.kp_yaw_range.hi, c.ki_yaw_range.hi, c.kd_yaw_range.hi});
    }
    rng.seed(static_cast<std::mt19937::result_type>(c.seed ^ (c.seed >> 32)));
  }

  static Individual Make(const Decision& x, const Evaluation& e) {
    Individual ind;
    ind.x = x;
    ind.feasible = e.feasible;
    ind.unstable_poles = e.unstable_poles;
    ind.margin_roots = e.margin_roots;
    ind.max_stroke = e.max_stroke;
    ind.max_coil_force = e.max_coil_force;
    if (e.feasible) {
      ind.f = e.objectives;
    } else {
      MakeInfeasible(ind, e.violation > 0 ? e.violation : ConstraintViolation(1, 0, 0));
    }
    return ind;
  }

  static void MakeInfeasible(Individual& ind, double violation) {
    ind.feasible = false;
    ind.violation = violation;
    ind.f = {kInfeasible * (1 + violation), kInfeasible * (1 + violation)};
  }

  // The exact check's figures on a member.
  static void Record(Individual& ind, const ExactVerdict& v) {
    ind.least_damping_ratio = v.least_damping_ratio;
    ind.least_damping_hz = v.least_damping_frequency_hz;
    ind.spectral_radius = v.spectral_radius;
  }

  // Evaluates xs on the worker threads; a decision vector bit-identical to a
  // member of `known` takes that member's evaluation.
  std::vector<Individual> EvaluateAll(const std::vector<Decision>& xs,
                                      const std::vector<Individual>& known,
                                      const RunControl& control, std::uint64_t& fallbacks,
                                      std::uint64_t& reused_count) const {
    std::map<Decision, std::size_t> index;
    for (std::size_t i = 0; i < known.size(); ++i) index.emplace(known[i].x, i);
    std::vector<Individual> out(xs.size());
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const auto it = index.find(xs[i]);
      if (it != index.end()) {
        out[i] = known[it->second];
        ++reused_count;
      } else {
        todo.push_back(i);
      }
    }
    std::vector<char> exact(xs.size(), 0);
    if (batches) {
      std::vector<Decision> x(todo.size());
      std::vector<Evaluation> e(todo.size());
      for (std::size_t k = 0; k < todo.size(); ++k) x[k] = xs[todo[k]];
      batches->EvaluateAll(evaluator, x, e, control);
      for (std::size_t k = 0; k < todo.size(); ++k) {
        exact[todo[k]] = e[k].exact;
        out[todo[k]] = Make(xs[todo[k]], e[k]);
      }
      for (const char c : exact) fallbacks += static_cast<std::uint64_t>(c);
      return out;
    }
    // Fixed chunks of the work list, one pool task each, evaluated together
    // (the time-domain objectives across SIMD lanes). Each candidate's
    // result depends on its decision alone, not on its chunk or thread.
    constexpr std::size_t kChunk = kEvaluationChunk;
    ParallelFor((todo.size() + kChunk - 1) / kChunk, threads, [&](std::size_t chunk) {
      control.ThrowIfCancelled();
      const std::size_t first = chunk * kChunk;
      const std::size_t count = std::min(kChunk, todo.size() - first);
      std::array<Decision, kChunk> x;
      std::array<Evaluation, kChunk> e;
      for (std::size_t j = 0; j < count; ++j) x[j] = xs[todo[first + j]];
      evaluator.EvaluateBatch(std::span<const Decision>(x.data(), count),
                              std::span<Evaluation>(e.data(), count));
      for (std::size_t j = 0; j < count; ++j) {
        const std::size_t i = todo[first + j];
        exact[i] = e[j].exact;
        out[i] = Make(xs[i], e[j]);
      }
    });
    for (const char e : exact) fallbacks += static_cast<std::uint64_t>(e);
    return out;
  }

  // Fixed variables (lo == hi) stay exactly at their value.
  void Clamp(Decision& x) const {
    for (int j = 0; j < n_var; ++j) {
      if (bounds.first[j] == bounds.second[j]) x[j] = bounds.first[j];
      x[j] = std::clamp(x[j], bounds.first[j], bounds.second[j]);
    }
  }

  std::vector<Decision> Offspring(std::mt19937& r) const {
    const std::size_t n = population.size();
    std::vector<std::size_t> shuffle1(n), shuffle2(n);
    std::iota(shuffle1.begin(), shuffle1.end(), 0);
    std::iota(shuffle2.begin(), shuffle2.end(), 0);
    std::shuffle(shuffle1.begin(), shuffle1.end(), r);
    std::shuffle(shuffle2.begin(), shuffle2.end(), r);
    std::vector<Objectives2> f(n);
    for (std::size_t i = 0; i < n; ++i) f[i] = population[i].f;
    const NonDominatedSorting sorting = SortNonDominated(f);
    const std::vector<double> cd = CrowdingDistances(f, sorting);
    const OptimisationConfig& c = config;
    std::vector<Decision> children;
    children.reserve(n);
    auto breed = [&](const std::vector<std::size_t>& s, std::size_t i) {
      const std::size_t p1 = Tournament(s[i], s[i + 1], sorting.rank, cd, r);
      const std::size_t p2 = Tournament(s[i + 2], s[i + 3], sorting.rank, cd, r);
      const auto& x1 = population[p1].x;
      const auto& x2 = population[p2].x;
      auto kids = pagmo::sbx_crossover({x1.begin(), x1.begin() + n_var},
                                       {x2.begin(), x2.begin() + n_var}, bounds, 0,
                                       c.crossover_probability, c.crossover_distribution, r);
      for (auto* kid : {&kids.first, &kids.second}) {
        pagmo::polynomial_mutation(*kid, bounds, 0, c.mutation_probability,
                                   c.mutation_distribution, r);
        Decision d{};
        std::copy(kid->begin(), kid->end(), d.begin());
        Clamp(d);
        children.push_back(d);
      }
    };
    for (std::size_t i = 0; i < n; i += 4) {
      breed(shuffle1, i);
      breed(shuffle2, i);
    }
    return children;
  }

  // Exact re-verification of every feasible non-dominated member not yet
  // verified; repeated because demoting one can expose another.
  void VerifyFront(std::vector<Individual>& pop, const RunControl& control,
                   std::uint64_t& checks, std::uint64_t& caught) const {
    for (;;) {
      std::vector<std::size_t> todo;
      for (const std::size_t i : FrontIndices(pop)) {
        if (!pop[i].verified) todo.push_back(i);
      }
      if (todo.empty()) return;
      // One check per distinct decision: the check is a function of x alone,
      // and a front often holds copies of the same individual.
      std::map<Decision, std::size_t> distinct;
      std::vector<std::size_t> slot(todo.size());
      std::vector<Decision> unique;
      for (std::size_t k = 0; k < todo.size(); ++k) {
        const auto [it, added] = distinct.emplace(pop[todo[k]].x, unique.size());
        if (added) unique.push_back(pop[todo[k]].x);
        slot[k] = it->second;
      }
      std::vector<ExactVerdict> verdict(unique.size());
      ParallelFor(unique.size(), threads, [&](std::size_t u) {
        control.ThrowIfCancelled();
        verdict[u] = evaluator.Exact(unique[u]);
      });
      checks += unique.size();
      for (std::size_t k = 0; k < todo.size(); ++k) {
        Individual& ind = pop[todo[k]];
        const ExactVerdict& v = verdict[slot[k]];
        ind.verified = true;
        Record(ind, v);
        if (!evaluator.ExactlyFeasible(v)) {
          ind.unstable_poles = v.unstable_poles;
          ind.margin_roots = v.outside_region;
          MakeInfeasible(ind, ConstraintViolation(v.unstable_poles,
                                                  std::max(v.outside_region, 1), 0));
          ++caught;
        }
      }
    }
  }

  // Feasible members of the first front.
  static std::vector<std::size_t> FrontIndices(const std::vector<Individual>& pop) {
    std::vector<Objectives2> f;
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < pop.size(); ++i) {
      if (!pop[i].feasible) continue;
      f.push_back(pop[i].f);
      index.push_back(i);
    }
    std::vector<std::size_t> out;
    if (f.empty()) return out;
    const NonDominatedSorting sorting = SortNonDominated(f);
    for (const std::size_t j : sorting.fronts[0]) out.push_back(index[j]);
    return out;
  }

  ParetoPoint Point(const Individual& ind) const {
    ParetoPoint p;
    p.kp = ind.x[0];
    p.ki = ind.x[1];
    p.kd = ind.x[2];
    const bool separate = config.separate_gains;
    p.kp_yaw = separate ? ind.x[3] : p.kp;
    p.ki_yaw = separate ? ind.x[4] : p.ki;
    p.kd_yaw = separate ? ind.x[5] : p.kd;
    p.y_s = ind.f[0];
    p.phi_s = ind.f[1];
    p.least_damping_ratio = ind.least_damping_ratio;
    p.least_damping_hz = ind.least_damping_hz;
    p.spectral_radius = ind.spectral_radius;
    p.max_stroke = ind.max_stroke;
    p.max_coil_force = ind.max_coil_force;
    return p;
  }

  std::vector<ParetoPoint> Front() const {
    std::vector<ParetoPoint> front;
    for (const std::size_t i : FrontIndices(population)) front.push_back(Point(population[i]));
    auto key = [](const ParetoPoint& p) {
      return std::array<double, 8>{p.y_s, p.phi_s, p.kp, p.ki, p.kd, p.kp_yaw, p.ki_yaw, p.kd_yaw};
    };
    std::sort(front.begin(), front.end(),
              [&](const ParetoPoint& a, const ParetoPoint& b) { return key(a) < key(b); });
    front.erase(std::unique(front.begin(), front.end(),
                            [&](const ParetoPoint& a, const ParetoPoint& b) {
                              return key(a) == key(b);
                            }),
                front.end());
    return front;
  }

  double Hypervolume(const std::vector<ParetoPoint>& front) const {
    std::vector<pagmo::vector_double> points;
    for (const ParetoPoint& p : front) {
      if (p.y_s < reference[0] && p.phi_s < reference[1]) points.push_back({p.y_s, p.phi_s});
    }
    if (points.empty()) return 0;
    return pagmo::hypervolume(points, true).compute({reference[0], reference[1]});
  }
};

PidOptimisation::PidOptimisation(const OptimisationConfig& config,
                                 const OptimisationLimits& limits) {
  const Clock::time_point start = Clock::now();
  config.Validate("optimisation", limits);
  s_ = std::make_unique<State>(config);
  State& s = *s_;
  if (config.reference_point) {
    s.reference = *config.reference_point;
  } else {
    // Zero gains: the passive bogie for IDEAL actuators, passive absorbers
    // for INERTIAL ones; evaluated in the objective mode.
    const Decision zero{};
    const std::array<double, 2> f = s.evaluator.Objectives(zero);
    if (!s.evaluator.ExactlyStable(zero) || !(f[0] > 0 && f[1] > 0) || !std::isfinite(f[0]) ||
        !std::isfinite(f[1])) {
      throw InvalidArgument(
          "optimisation.reference_point is required for this case: the bogie with zero gains "
          "is not stable, so it gives no reference for the hypervolume");
    }
    s.reference = {config.reference_factor * f[0], config.reference_factor * f[1]};
  }
  s.elapsed = Seconds(start);
}

PidOptimisation::~PidOptimisation() = default;
PidOptimisation::PidOptimisation(PidOptimisation&&) noexcept = default;

void PidOptimisation::SetBatchEvaluation(std::shared_ptr<BatchEvaluation> batches) {
  s_->batches = std::move(batches);
}

bool PidOptimisation::Done() const { return s_->generation >= s_->config.generations; }
int PidOptimisation::generation() const { return s_->generation; }
const std::array<double, 2>& PidOptimisation::reference_point() const { return s_->reference; }
const std::vector<Individual>& PidOptimisation::population() const { return s_->population; }

GenerationReport PidOptimisation::Step(const RunControl& control) {
  State& s = *s_;
  const Clock::time_point start = Clock::now();
  // Work on copies so that a cancellation leaves the last generation intact.
  std::mt19937 rng = s.rng;
  std::vector<Individual> next;
  std::uint64_t evaluated = 0, fallbacks = 0, checks = 0, caught = 0, reused = 0;
  if (s.generation < 0) {
    std::vector<Decision> xs(static_cast<std::size_t>(s.config.population));
    for (Decision& x : xs) {
      x = {};
      for (int j = 0; j < s.n_var; ++j) {
        const double lo = s.bounds.first[j], hi = s.bounds.second[j];
        x[j] = lo < hi ? std::uniform_real_distribution<double>(lo, hi)(rng) : lo;
      }
    }
    next = s.EvaluateAll(xs, {}, control, fallbacks, reused);
    evaluated = xs.size();
  } else {
    if (Done()) throw std::logic_error("PidOptimisation::Step called after the last generation");
    const std::vector<Individual> children =
        s.EvaluateAll(s.Offspring(rng), s.population, control, fallbacks, reused);
    evaluated = children.size();
    std::vector<Individual> merged = s.population;
    merged.insert(merged.end(), children.begin(), children.end());
    std::vector<Objectives2> f(merged.size());
    for (std::size_t i = 0; i < merged.size(); ++i) f[i] = merged[i].f;
    for (const std::size_t i : SelectBest(f, s.population.size())) next.push_back(merged[i]);
  }
  // The final front is re-checked exactly (see the header).
  const bool last = s.generation + 1 >= s.config.generations;
  if (last) s.VerifyFront(next, control, checks, caught);

  s.population = std::move(next);
  s.rng = rng;
  ++s.generation;
  s.evaluations += evaluated;
  s.elapsed += Seconds(start);
  s.exact_checks += checks;
  s.screen_fallbacks += fallbacks;
  s.screen_errors_caught += caught;
  s.reused += reused;
  s.exact_verified = last;

  GenerationReport report;
  report.generation = s.generation;
  report.evaluations = s.evaluations;
  report.front = s.Front();
  report.hypervolume = s.Hypervolume(report.front);
  report.reference_point = s.reference;
  report.elapsed_s = s.elapsed;
  report.exact_verified = last;
  GenerationRow row{report.generation, report.evaluations, report.hypervolume, 0, 0,
                    report.elapsed_s};
  if (!report.front.empty()) {
    row.best_y_s = report.front.front().y_s;
    row.best_phi_s = std::min_element(report.front.begin(), report.front.end(),
                                      [](const ParetoPoint& a, const ParetoPoint& b) {
                                        return a.phi_s < b.phi_s;
                                      })->phi_s;
  }
  s.history.push_back(row);
  return report;
}

Checkpoint PidOptimisation::Save() const {
  Checkpoint c;
  c.generation = s_->generation;
  c.evaluations = s_->evaluations;
  c.elapsed_s = s_->elapsed;
  std::ostringstream rng;
  rng << s_->rng;
  c.rng_state = rng.str();
  c.population = s_->population;
  c.history = s_->history;
  return c;
}

PidOptimisation PidOptimisation::Resume(const OptimisationConfig& config,
                                        const Checkpoint& checkpoint,
                                        const OptimisationLimits& limits) {
  PidOptimisation o(config, limits);
  State& s = *o.s_;
  const bool started = checkpoint.generation >= 0;
  if (checkpoint.generation > config.generations ||
      (started && checkpoint.population.size() != static_cast<std::size_t>(config.population))) {
    throw InvalidArgument(fmt::format(
        "checkpoint does not fit optimisation: generation {} of {}, population {} of {}",
        checkpoint.generation, config.generations, checkpoint.population.size(),
        config.population));
  }
  std::istringstream rng(checkpoint.rng_state);
  rng >> s.rng;
  if (!rng) throw InvalidArgument("checkpoint rng_state is not a std::mt19937 state");
  s.generation = checkpoint.generation;
  s.evaluations = checkpoint.evaluations;
  s.elapsed = checkpoint.elapsed_s;
  s.population = checkpoint.population;
  if (checkpoint.version == 1) {
    // Before constraints an infeasible member held a penalty for objectives.
    for (Individual& ind : s.population) {
      if (!ind.feasible) {
        State::MakeInfeasible(ind, ConstraintViolation(std::max(ind.unstable_poles, 1), 0, 0));
      }
    }
  }
  s.history = checkpoint.history;
  s.exact_verified = checkpoint.generation >= config.generations;
  return o;
}

FinalReport PidOptimisation::Result() const {
  const State& s = *s_;
  FinalReport r;
  r.pareto = s.Front();
  r.generations = s.history;
  r.evaluations = s.evaluations;
  r.hypervolume = s.Hypervolume(r.pareto);
  r.reference_point = s.reference;
  r.wall_time_s = s.elapsed;
  r.exact_checks = s.exact_checks;
  r.screen_fallbacks = s.screen_fallbacks;
  r.screen_errors_caught = s.screen_errors_caught;
  r.reused_evaluations = s.reused;
  r.exact_verified = s.exact_verified;
  r.selection_rule =
      "closest (Euclidean) to the utopia point (min y_s, min phi_s) with each objective "
      "normalised by the front's range; ties to the smaller y_s";
  if (r.pareto.empty() && !s.population.empty()) {
    // Nothing feasible: the least violation found, with its exact figures.
    const auto best = std::min_element(
        s.population.begin(), s.population.end(),
        [](const Individual& a, const Individual& b) { return a.violation < b.violation; });
    Individual ind = *best;
    const ExactVerdict v = s.evaluator.Exact(ind.x);
    State::Record(ind, v);
    r.has_least_violation = true;
    r.least_violation = ind.violation;
    r.least_violation_point = s.Point(ind);
    r.least_violation_unstable_poles = v.unstable_poles;
    r.least_violation_margin_roots = v.outside_region;
  }
  if (!r.pareto.empty()) {
    double lo0 = r.pareto.front().y_s, hi0 = lo0, lo1 = r.pareto.front().phi_s, hi1 = lo1;
    for (const ParetoPoint& p : r.pareto) {
      lo0 = std::min(lo0, p.y_s);
      hi0 = std::max(hi0, p.y_s);
      lo1 = std::min(lo1, p.phi_s);
      hi1 = std::max(hi1, p.phi_s);
    }
    auto norm = [](double v, double lo, double hi) { return hi > lo ? (v - lo) / (hi - lo) : 0; };
    double best = std::numeric_limits<double>::infinity();
    for (const ParetoPoint& p : r.pareto) {  // sorted by y_s: the first of equals wins
      const double d = std::hypot(norm(p.y_s, lo0, hi0), norm(p.phi_s, lo1, hi1));
      if (d < best) {
        best = d;
        r.selected = p;
        r.has_selected = true;
      }
    }
  }
  if (r.has_selected && Done() && !s.config.validation_seeds.empty()) {
    Decision x{r.selected.kp, r.selected.ki, r.selected.kd, 0, 0, 0};
    if (s.config.separate_gains) {
      x[3] = r.selected.kp_yaw;
      x[4] = r.selected.ki_yaw;
      x[5] = r.selected.kd_yaw;
    }
    ValidationReport v;
    v.runs = RunOnSeeds(s.config, s.evaluator.Controller(x), s.config.validation_seeds);
    v.training_y_s = r.selected.y_s;
    v.training_phi_s = r.selected.phi_s;
    auto spread = [&](auto get, double& mean, double& sd, double& lo, double& hi) {
      const double n = static_cast<double>(v.runs.size());
      mean = 0;
      lo = std::numeric_limits<double>::infinity();
      hi = -lo;
      for (const SeedRun& run : v.runs) {
        mean += get(run) / n;
        lo = std::min(lo, get(run));
        hi = std::max(hi, get(run));
      }
      double ss = 0;
      for (const SeedRun& run : v.runs) ss += (get(run) - mean) * (get(run) - mean);
      sd = v.runs.size() > 1 ? std::sqrt(ss / (n - 1)) : 0;  // sample standard deviation
    };
    spread([](const SeedRun& run) { return run.y_s; }, v.mean_y_s, v.std_y_s, v.min_y_s,
           v.max_y_s);
    spread([](const SeedRun& run) { return run.phi_s; }, v.mean_phi_s, v.std_phi_s, v.min_phi_s,
           v.max_phi_s);
    r.validation = std::move(v);
  }
  return r;
}

}  // namespace railstab
