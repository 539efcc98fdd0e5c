// The nonlinear vehicle's costs (bench/README.md, "Nonlinear vehicle"): one
// right-hand side, one 1 ms RK4 step (the HIL loop's budget is 20 us), the
// track's sampling, and the paper's 9 s case at 360 km/h (cheng_full,
// GERMAN_LOW) with CVODE and with RK4, passive and with the PID at 30 ms.
// Run by hand:
//   build/bench/vehicle_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include "vehicle/vehicle_integrator.h"
#include "vehicle/vehicle_simulation.h"

namespace railstab {
namespace {

// A state a little off the equilibrium, so the contact is not centred.
Eigen::VectorXd Disturbed(const VehicleModel& m) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m.states());
  x(m.Index(Body::kWheelset1, Coordinate::kY)) = 0.002;
  x(m.Index(Body::kFrame1, Coordinate::kY)) = 0.001;
  return x;
}

void BM_RightHandSide(benchmark::State& state) {
  const VehicleModel m(VehicleModelConfig{}, 100);
  Eigen::VectorXd x = Disturbed(m), dx(m.states());
  for (auto _ : state) {
    m.Derivative(0.0, x.data(), {}, dx.data());
    benchmark::DoNotOptimize(dx.data());
  }
}
BENCHMARK(BM_RightHandSide);

void BM_Rk4MillisecondStep(benchmark::State& state) {
  const VehicleModel m(VehicleModelConfig{}, 100);
  IntegratorSettings rk4;
  rk4.kind = VehicleIntegratorKind::kRk4;
  VehicleIntegrator integrator(m, rk4, Disturbed(m));
  double t = 0;
  for (auto _ : state) {
    t += 1e-3;
    integrator.Advance(t, {});
  }
  state.counters["rhs_per_step"] =
      benchmark::Counter(static_cast<double>(integrator.rhs_evaluations()), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Rk4MillisecondStep);

VehicleSimulationConfig PaperCase() {
  VehicleSimulationConfig c;
  c.speed = 100;
  c.duration = 9;
  return c;
}

// Arg 0: CVODE, 1: RK4, 2: CVODE restarting at every command change (the
// former strategy; the same as 0 when passive). Arg 1 of the pair: 0
// passive, 1 the paper's PID with 30 ms delay.
void BM_PaperCase9s(benchmark::State& state) {
  VehicleSimulationConfig c = PaperCase();
  c.integrator.kind = state.range(0) == 1 ? VehicleIntegratorKind::kRk4 : VehicleIntegratorKind::kCvode;
  c.integrator.reinitialise_on_command_change = state.range(0) == 2;
  if (state.range(1) == 1) {
    ControllerConfig pid;
    pid.lateral = {188.627, 42.933, 0.730};
    pid.delay = 0.03;
    c.controller = pid;
  }
  RunVehicleSimulation(c, RunControl{});  // the contact table is built once per process
  for (auto _ : state) {
    const VehicleSimulationResult r = RunVehicleSimulation(c, RunControl{});
    state.counters["rhs"] = static_cast<double>(r.rhs_evaluations);
    state.counters["steps"] = static_cast<double>(r.solver_steps);
    state.counters["jac"] = static_cast<double>(r.statistics.jacobian_evaluations);
    state.counters["setups"] = static_cast<double>(r.statistics.linear_setups);
    state.counters["restarts"] = static_cast<double>(r.statistics.restarts);
  }
}
BENCHMARK(BM_PaperCase9s)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({2, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

// The part of every run that is not integration: sampling the 9 s case's
// alignment (25 mm grid, every harmonic of the spectrum).
void BM_PaperCaseTrack(benchmark::State& state) {
  const VehicleSimulationConfig c = PaperCase();
  const VehicleModel m(c.model, c.speed);
  for (auto _ : state) benchmark::DoNotOptimize(BuildVehicleTrack(c, m));
}
BENCHMARK(BM_PaperCaseTrack)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace railstab

BENCHMARK_MAIN();
