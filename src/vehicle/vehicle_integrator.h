// Time integration of the vehicle (docs/vehicle.md, "Integration"), both
// through SUNDIALS:
//  - CVODE: BDF with Newton iteration and a dense direct solver (Eigen's
//    partial-pivoting LU behind SUNDIALS' linear solver interface), for
//    offline runs, max step 1 ms. While the held command stays the same the
//    solver steps freely and the state at the sample's end is CVODE's
//    interpolant; a sample whose command changed ends on a stop time and the
//    next continues the multistep history across the jump (CVODE's error
//    test takes the jump). The solver restarts (CVodeReInit, order 1) only
//    when a command changes after it stepped past the sample's end, or at
//    every change with reinitialise_on_command_change (the former strategy).
//  - RK4: ARKODE's ERKStep with the classical fourth-order table at a fixed
//    step (default 0.5 ms), for real time.
// The right-hand side never throws across the solver: a physical fault or a
// solver failure is reported by Advance() as a VehicleRunError after the
// solver has returned.
#pragma once

#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "vehicle/vehicle_model.h"

namespace railstab {

enum class VehicleIntegratorKind { kCvode, kRk4 };

struct IntegratorSettings {
  VehicleIntegratorKind kind = VehicleIntegratorKind::kCvode;
  double relative_tolerance = 1e-6;  // CVODE
  double tolerance_scale = 1;        // multiplies the absolute tolerances (CVODE)
  double max_step = 1e-3;            // s (CVODE)
  double fixed_step = 5e-4;          // s (RK4)
  // CVODE: restart at order 1 whenever the held command changes (the
  // strategy before the history was carried across; slower, for comparison).
  bool reinitialise_on_command_change = false;
};

// CVODE's counters since construction (summed over restarts).
struct IntegratorStatistics {
  long steps = 0;
  long rhs_evaluations = 0;        // every right-hand side call, Jacobian columns included
  long jacobian_evaluations = 0;   // CVODE: finite-difference Jacobians
  long linear_setups = 0;          // CVODE: factorisations of I - gamma J
  long error_test_failures = 0;
  long restarts = 0;               // CVodeReInit calls
};

// A run ended by physics or by the solver: what, where and when.
class VehicleRunError : public std::runtime_error {
 public:
  VehicleRunError(const std::string& what, double time) : std::runtime_error(what), time_(time) {}
  double time() const { return time_; }

 private:
  double time_;
};

class VehicleIntegrator {
 public:
  VehicleIntegrator(const VehicleModel& model, const IntegratorSettings& settings,
                    const Eigen::VectorXd& initial, double t0 = 0);
  ~VehicleIntegrator();
  VehicleIntegrator(const VehicleIntegrator&) = delete;
  VehicleIntegrator& operator=(const VehicleIntegrator&) = delete;

  // Integrates to t_end with `commands` held; throws VehicleRunError.
  void Advance(double t_end, const std::array<double, kActuators>& commands);
  const Eigen::VectorXd& state() const { return state_; }
  double time() const { return t_; }
  long steps() const;           // internal solver steps so far
  long rhs_evaluations() const; // right-hand side calls so far
  IntegratorStatistics statistics() const;

  struct Context;  // shared with the C callbacks

 private:
  std::unique_ptr<Context> context_;
  Eigen::VectorXd state_;
  double t_;
};

// h |lambda_max| of the linearised vehicle at the equilibrium, the RK4
// stability measure (stable for < 2.78 on the real axis; docs/vehicle.md).
double Rk4StabilityMeasure(const VehicleModel& model, double step);

}  // namespace railstab
