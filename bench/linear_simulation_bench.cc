// One linear evaluation, the optimisation's unit of work: 8 s at 1 kHz with
// PID, 30 ms delay and ideal actuators, one-off setup (discretisation, track
// samples) excluded. Also how the time grows with duration and the actuator
// model, and what a full run with the time series and stability costs.
//
//   build/bench/linear_simulation_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include "solve/linear_simulation.h"

namespace {

using railstab::ActuatorModel;
using railstab::ControllerConfig;
using railstab::LinearSimulationCase;
using railstab::LinearSimulationConfig;

LinearSimulationConfig PaperCase(double duration, ActuatorModel model) {
  LinearSimulationConfig c;
  c.duration = duration;
  ControllerConfig k;
  k.lateral = {188.627, 42.933, 0.730};
  k.delay = 0.03;
  c.controller = k;
  c.actuator.model = model;
  return c;
}

void Objectives(benchmark::State& state, ActuatorModel model) {
  const double duration = static_cast<double>(state.range(0));
  const LinearSimulationCase sim(PaperCase(duration, model));
  ControllerConfig k = *sim.config().controller;
  for (auto _ : state) {
    k.lateral.kp += 1e-9;  // a new candidate each time, as in the optimiser
    benchmark::DoNotOptimize(sim.Objectives(k));
  }
  const double samples = duration * 1000 + 1;
  // Printed in seconds per sample with an SI prefix (e.g. 53n = 53 ns).
  state.counters["time_per_sample"] = benchmark::Counter(
      samples * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_ObjectivesIdeal(benchmark::State& state) { Objectives(state, ActuatorModel::kIdeal); }
void BM_ObjectivesInertial(benchmark::State& state) {
  Objectives(state, ActuatorModel::kInertial);
}
BENCHMARK(BM_ObjectivesIdeal)->Arg(2)->Arg(8)->Arg(32)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ObjectivesInertial)->Arg(2)->Arg(8)->Arg(32)->Unit(benchmark::kMicrosecond);

void BM_StabilityCheck(benchmark::State& state) {
  const LinearSimulationCase sim(PaperCase(8, ActuatorModel::kIdeal));
  for (auto _ : state) benchmark::DoNotOptimize(sim.Stability(sim.config().controller));
}
BENCHMARK(BM_StabilityCheck)->Unit(benchmark::kMicrosecond);

// The exact stability check as the delay grows: arg = whole samples of delay
// at 1 kHz; each adds two closed-loop states (250 is the server's bound).
void BM_StabilityCheckDelay(benchmark::State& state) {
  LinearSimulationConfig c = PaperCase(1, ActuatorModel::kIdeal);
  c.controller->delay = 0.001 * static_cast<double>(state.range(0));
  const LinearSimulationCase sim(c);
  for (auto _ : state) benchmark::DoNotOptimize(sim.Stability(sim.config().controller));
}
BENCHMARK(BM_StabilityCheckDelay)->Arg(30)->Arg(100)->Arg(250)->Unit(benchmark::kMillisecond);

void BM_FullRunWithSeries(benchmark::State& state) {
  const LinearSimulationCase sim(PaperCase(8, ActuatorModel::kIdeal));
  for (auto _ : state) benchmark::DoNotOptimize(sim.Run(true));
}
BENCHMARK(BM_FullRunWithSeries)->Unit(benchmark::kMillisecond);

void BM_CaseSetup(benchmark::State& state) {
  const LinearSimulationConfig c = PaperCase(8, ActuatorModel::kIdeal);
  for (auto _ : state) {
    LinearSimulationCase sim(c);
    benchmark::DoNotOptimize(&sim);
  }
}
BENCHMARK(BM_CaseSetup)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
