#include "vehicle/vehicle_integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <arkode/arkode_butcher.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <fmt/format.h>

#include "core/errors.h"
#include "vehicle/vehicle_linearise.h"

namespace railstab {

struct VehicleIntegrator::Context {
  const VehicleModel* model = nullptr;
  IntegratorSettings settings;
  std::array<double, kActuators> commands{};
  VehicleFault fault;
  double fault_time = 0;
  SUNContext sun = nullptr;
  N_Vector y = nullptr;
  N_Vector atol = nullptr;
  void* mem = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver solver = nullptr;
  ARKodeButcherTable table = nullptr;
  bool commands_set = false;
  // CVODE's internal time may lie beyond the last sample's end (it stepped
  // freely and interpolated there): a command change then needs a restart.
  bool past_sample_end = false;
  long rhs_calls = 0;
  IntegratorStatistics before_restarts;  // CVODE's counters of the runs before the last restart
};

namespace {

int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* c = static_cast<VehicleIntegrator::Context*>(user);
  ++c->rhs_calls;
  const VehicleFault f = c->model->Derivative(t, N_VGetArrayPointer(y), c->commands, N_VGetArrayPointer(ydot));
  if (f) {
    // A trial state of the solver may overshoot into a fault (a lifted
    // wheel, a shift beyond the tables) that the accepted solution never
    // reaches: let the solver retry with a smaller step. Accepted states are
    // checked by the caller at every sample; a fault that persists ends the
    // solve and is reported from here.
    c->fault = f;
    c->fault_time = t;
    return 1;
  }
  c->fault = {};
  return 0;
}

void Check(int flag, const char* what) {
  if (flag < 0) throw NumericalError(fmt::format("SUNDIALS {} failed with flag {}", what, flag));
}

// A Jacobian is re-evaluated at most every this many steps (CVODE's default:
// 51) or when Newton fails to converge with the current one; I - gamma J is
// still refactorised whenever gamma moves (CVODE's default rules). The
// vehicle's Jacobian changes slowly against its 0.1-1 ms steps, so an older
// one costs a few Newton iterations where a new one costs 34-46 right-hand
// sides.
constexpr long kJacobianEvalFrequency = 200;

// CVODE's direct linear solver for its dense Newton matrix I - gamma J,
// with Eigen's partial-pivoting LU doing the work: SUNDIALS' own dense
// solver (SUNLinSol_Dense) factors and solves with unblocked loops over
// column pointers, which cost about a third of a run at the vehicle's 34-50
// states, and Debian's SUNDIALS ships no LAPACK solver. CVODE still forms
// the matrix (its finite-difference Jacobian, I - gamma J) in a
// SUNDenseMatrix; only the factorisation and the solves are Eigen's.
struct EigenDenseSolver {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd solution;
  sunindextype last_flag = 0;
};

EigenDenseSolver& Content(SUNLinearSolver s) { return *static_cast<EigenDenseSolver*>(s->content); }

SUNLinearSolver NewEigenDenseSolver(int n, SUNContext sun) {
  SUNLinearSolver s = SUNLinSolNewEmpty(sun);
  if (!s) throw NumericalError("SUNDIALS SUNLinSolNewEmpty failed");
  s->content = new EigenDenseSolver{Eigen::PartialPivLU<Eigen::MatrixXd>(n), Eigen::VectorXd(n), 0};
  s->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  s->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  s->ops->initialize = [](SUNLinearSolver) { return SUNLS_SUCCESS; };
  s->ops->setup = [](SUNLinearSolver ls, SUNMatrix a) {
    EigenDenseSolver& c = Content(ls);
    const auto n = SM_ROWS_D(a);
    c.lu.compute(Eigen::Map<const Eigen::MatrixXd>(SM_DATA_D(a), n, n));  // column-major, as SUNDenseMatrix
    // A zero pivot: singular, recoverable (CVODE retries with a smaller step).
    Eigen::Index zero = 0;
    const bool singular = !(c.lu.matrixLU().diagonal().cwiseAbs().minCoeff(&zero) > 0);
    c.last_flag = singular ? zero + 1 : 0;
    return singular ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
  };
  s->ops->solve = [](SUNLinearSolver ls, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
    EigenDenseSolver& c = Content(ls);
    const auto n = c.solution.size();
    c.solution = c.lu.solve(Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n));  // x may alias b
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), n) = c.solution;
    c.last_flag = 0;
    return SUNLS_SUCCESS;
  };
  s->ops->lastflag = [](SUNLinearSolver ls) { return Content(ls).last_flag; };
  s->ops->free = [](SUNLinearSolver ls) {
    if (!ls) return SUNLS_SUCCESS;
    delete static_cast<EigenDenseSolver*>(ls->content);
    ls->content = nullptr;
    SUNLinSolFreeEmpty(ls);
    return SUNLS_SUCCESS;
  };
  return s;
}

// CVODE's counters since its last (re)initialisation.
IntegratorStatistics CvodeCounters(void* mem) {
  IntegratorStatistics s;
  CVodeGetNumSteps(mem, &s.steps);
  CVodeGetNumJacEvals(mem, &s.jacobian_evaluations);
  CVodeGetNumLinSolvSetups(mem, &s.linear_setups);
  CVodeGetNumErrTestFails(mem, &s.error_test_failures);
  return s;
}

}  // namespace

VehicleIntegrator::VehicleIntegrator(const VehicleModel& model, const IntegratorSettings& settings,
                                     const Eigen::VectorXd& initial, double t0)
    : context_(std::make_unique<Context>()), state_(initial), t_(t0) {
  Context& c = *context_;
  c.model = &model;
  c.settings = settings;
  const int n = model.states();
  Check(SUNContext_Create(nullptr, &c.sun), "SUNContext_Create");
  c.y = N_VNew_Serial(n, c.sun);
  std::copy(initial.data(), initial.data() + n, N_VGetArrayPointer(c.y));
  if (settings.kind == VehicleIntegratorKind::kCvode) {
    c.mem = CVodeCreate(CV_BDF, c.sun);
    Check(CVodeInit(c.mem, Rhs, t0, c.y), "CVodeInit");
    c.atol = N_VNew_Serial(n, c.sun);
    const Eigen::VectorXd atol = model.AbsoluteTolerances() * settings.tolerance_scale;
    std::copy(atol.data(), atol.data() + n, N_VGetArrayPointer(c.atol));
    Check(CVodeSVtolerances(c.mem, settings.relative_tolerance, c.atol), "CVodeSVtolerances");
    c.matrix = SUNDenseMatrix(n, n, c.sun);
    c.solver = NewEigenDenseSolver(n, c.sun);
    Check(CVodeSetLinearSolver(c.mem, c.solver, c.matrix), "CVodeSetLinearSolver");
    Check(CVodeSetUserData(c.mem, &c), "CVodeSetUserData");
    Check(CVodeSetMaxStep(c.mem, settings.max_step), "CVodeSetMaxStep");
    Check(CVodeSetMaxNumSteps(c.mem, 100000), "CVodeSetMaxNumSteps");
    Check(CVodeSetJacEvalFrequency(c.mem, kJacobianEvalFrequency), "CVodeSetJacEvalFrequency");
  } else {
    c.mem = ERKStepCreate(Rhs, t0, c.y, c.sun);
    // The classical fourth-order Runge-Kutta table.
    sunrealtype ct[4] = {0, 0.5, 0.5, 1};
    sunrealtype A[16] = {0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1, 0};
    sunrealtype b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
    c.table = ARKodeButcherTable_Create(4, 4, 0, ct, A, b, nullptr);
    Check(ERKStepSetTable(c.mem, c.table), "ERKStepSetTable");
    Check(ERKStepSetFixedStep(c.mem, settings.fixed_step), "ERKStepSetFixedStep");
    Check(ERKStepSetUserData(c.mem, &c), "ERKStepSetUserData");
    Check(ERKStepSetMaxNumSteps(c.mem, 100000), "ERKStepSetMaxNumSteps");
  }
}

VehicleIntegrator::~VehicleIntegrator() {
  Context& c = *context_;
  if (c.settings.kind == VehicleIntegratorKind::kCvode) {
    CVodeFree(&c.mem);
  } else {
    ERKStepFree(&c.mem);
  }
  if (c.table) ARKodeButcherTable_Free(c.table);
  if (c.solver) SUNLinSolFree(c.solver);
  if (c.matrix) SUNMatDestroy(c.matrix);
  if (c.atol) N_VDestroy(c.atol);
  if (c.y) N_VDestroy(c.y);
  if (c.sun) SUNContext_Free(&c.sun);
}

long VehicleIntegrator::steps() const { return statistics().steps; }

IntegratorStatistics VehicleIntegrator::statistics() const {
  const Context& c = *context_;
  IntegratorStatistics s;
  if (c.settings.kind == VehicleIntegratorKind::kCvode) {
    s = CvodeCounters(c.mem);
    const IntegratorStatistics& b = c.before_restarts;
    s.steps += b.steps;
    s.jacobian_evaluations += b.jacobian_evaluations;
    s.linear_setups += b.linear_setups;
    s.error_test_failures += b.error_test_failures;
    s.restarts = b.restarts;
  } else {
    ERKStepGetNumSteps(c.mem, &s.steps);
  }
  s.rhs_evaluations = c.rhs_calls;
  return s;
}

long VehicleIntegrator::rhs_evaluations() const { return context_->rhs_calls; }

void VehicleIntegrator::Advance(double t_end, const std::array<double, kActuators>& commands) {
  Context& c = *context_;
  const bool cvode = c.settings.kind == VehicleIntegratorKind::kCvode;
  const bool changed = c.commands_set && commands != c.commands;
  if (cvode && changed && (c.past_sample_end || c.settings.reinitialise_on_command_change)) {
    // CVODE's steps beyond t_ used the old command (or the former strategy
    // asks for it): restart at t_ from the state there, at order 1.
    const IntegratorStatistics since = CvodeCounters(c.mem);
    IntegratorStatistics& b = c.before_restarts;
    b.steps += since.steps;
    b.jacobian_evaluations += since.jacobian_evaluations;
    b.linear_setups += since.linear_setups;
    b.error_test_failures += since.error_test_failures;
    ++b.restarts;
    Check(CVodeReInit(c.mem, t_, c.y), "CVodeReInit");
    c.past_sample_end = false;
  }
  c.commands = commands;
  c.commands_set = true;
  sunrealtype t = t_;
  int flag = 0;
  if (cvode) {
    // A command that changed here will likely change again at t_end: stop
    // there, so that the next sample continues from CVODE's own step. A held
    // command lets CVODE step past t_end and interpolate.
    const bool stop = changed || c.settings.reinitialise_on_command_change;
    Check(CVodeSetStopTime(c.mem, stop ? t_end : std::numeric_limits<double>::max()), "CVodeSetStopTime");
    flag = CVode(c.mem, t_end, c.y, &t, CV_NORMAL);
    if (flag >= 0) {
      sunrealtype tn = t;
      CVodeGetCurrentTime(c.mem, &tn);
      c.past_sample_end = tn > t;
    }
  } else {
    ERKStepSetStopTime(c.mem, t_end);
    flag = ERKStepEvolve(c.mem, t_end, c.y, &t, ARK_NORMAL);
  }
  const double* y = N_VGetArrayPointer(c.y);
  if (flag < 0) {
    if (c.fault) throw VehicleRunError(c.fault.Describe(), c.fault_time);
    // Name the state that moved most relative to its tolerance.
    const Eigen::VectorXd atol = c.model->AbsoluteTolerances();
    int worst = 0;
    for (int i = 0; i < c.model->states(); ++i) {
      if (!std::isfinite(y[i]) || std::abs(y[i]) / atol(i) > std::abs(y[worst]) / atol(worst)) worst = i;
      if (!std::isfinite(y[i])) break;
    }
    const char* name = cvode ? CVodeGetReturnFlagName(flag) : ERKStepGetReturnFlagName(flag);
    std::string flag_name = name ? name : fmt::format("flag {}", flag);
    free(const_cast<char*>(name));
    throw VehicleRunError(fmt::format("the {} solver failed with {} at t = {:.6f} s (state {} = {:.6g})",
                                      cvode ? "CVODE" : "RK4", flag_name, t, c.model->StateName(worst), y[worst]),
                          t);
  }
  t_ = t;
  std::copy(y, y + c.model->states(), state_.data());
}

double Rk4StabilityMeasure(const VehicleModel& model, double step) {
  const Eigen::MatrixXd J = NumericalJacobian(model, Eigen::VectorXd::Zero(model.states()), 0.0);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(J, false).eigenvalues();
  return step * ev.cwiseAbs().maxCoeff();
}

}  // namespace railstab
