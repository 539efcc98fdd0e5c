#include "reference_integrator.h"

#include <cmath>
#include <deque>
#include <numbers>
#include <stdexcept>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace railstab::testing {

namespace {

struct Rhs {
  const LinearBogie* bogie;
  bool inertial;
  double mp, kp, cp, lm;
  double hd = 0, hi = 0;  // H(s) = hd + hi / s of the inner force loop
  // Inputs over the current interval.
  double t0 = 0, T = 0;
  double e0[2] = {0, 0}, e1[2] = {0, 0};
  double split = 0;                       // command switches at t0 + split
  double f_old[2] = {0, 0}, f_new[2] = {0, 0};

  void Eval(double t, const double* y, double* ydot) const {
    const double s = t - t0;
    Eigen::Vector2d e, ed;
    for (int i = 0; i < 2; ++i) {
      ed(i) = (e1[i] - e0[i]) / T;
      e(i) = e0[i] + ed(i) * s;
    }
    Eigen::Vector2d fc = s < split ? Eigen::Vector2d(f_old[0], f_old[1])
                                   : Eigen::Vector2d(f_new[0], f_new[1]);
    Eigen::Map<const Eigen::Matrix<double, 6, 1>> x(y), xd(y + 6);
    Eigen::Vector2d ft = fc, fa = Eigen::Vector2d::Zero(), z, zd;
    if (inertial) {
      z << y[12], y[13];
      zd << y[14], y[15];
      // F_t = c z' + k z - F_a and F_a = -hd (F_c - F_t) - hi xi, xi the
      // integral of F_c - F_t, solved as a 2x2 system.
      for (int j = 0; j < 2; ++j) {
        Eigen::Matrix2d A;
        A << 1, 1, -hd, 1;  // [F_t + F_a = c z' + k z ; F_a - hd F_t = -hd F_c - hi xi]
        const double xi = hi != 0 ? y[16 + j] : 0.0;
        const Eigen::Vector2d rhs(cp * zd(j) + kp * z(j), -hd * fc(j) - hi * xi);
        const Eigen::Vector2d sol = A.lu().solve(rhs);
        ft(j) = sol(0);
        fa(j) = sol(1);
      }
    }
    const Eigen::Matrix<double, 6, 1> xdd =
        bogie->M().diagonal().cwiseInverse().asDiagonal() *
        (bogie->E_d() * e + bogie->E_v() * ed + bogie->B() * ft - bogie->C() * xd -
         bogie->K() * x);
    for (int i = 0; i < 6; ++i) {
      ydot[i] = xd(i);
      ydot[6 + i] = xdd(i);
    }
    if (inertial) {
      // m_p (z'' + y_m'') + c_p z' + k_p z = F_a, y_m = y_f +- l_m psi_f.
      const double ym_dd[2] = {xdd(4) + lm * xdd(5), xdd(4) - lm * xdd(5)};
      for (int j = 0; j < 2; ++j) {
        ydot[12 + j] = zd(j);
        ydot[14 + j] = (fa(j) - cp * zd(j) - kp * z(j)) / mp - ym_dd[j];
        if (hi != 0) ydot[16 + j] = fc(j) - ft(j);
      }
    }
  }
};

int CvRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  static_cast<const Rhs*>(data)->Eval(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  return 0;
}

void Check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(what);
}

}  // namespace

ReferenceRun IntegrateWithCvode(const LinearBogie& bogie, const ActuatorConfig& actuator,
                                const std::optional<ControllerConfig>& controller,
                                double T, std::size_t steps,
                                const std::vector<double>& track1,
                                const std::vector<double>& track2) {
  Rhs rhs;
  rhs.bogie = &bogie;
  rhs.inertial = actuator.model == ActuatorModel::kInertial;
  const double wp = 2 * std::numbers::pi * actuator.natural_frequency_hz;
  rhs.mp = actuator.moving_mass;
  rhs.kp = rhs.mp * wp * wp;
  rhs.cp = 2 * actuator.damping_ratio * rhs.mp * wp;
  switch (actuator.inner_loop) {
    case InnerLoop::kDirect: rhs.hd = actuator.force_feedback_gain; break;
    case InnerLoop::kIntegral: rhs.hi = actuator.integral_gain; break;
    case InnerLoop::kPhaseLag:
      rhs.hd = actuator.phase_lag_gain;
      rhs.hi = actuator.phase_lag_gain * actuator.phase_lag_omega1;
      break;
  }
  rhs.lm = bogie.parameters().actuator_lever_arm;
  rhs.T = T;
  const int n = rhs.inertial ? (rhs.hi != 0 ? 18 : 16) : 12;

  SUNContext ctx;
  Check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  N_Vector y = N_VNew_Serial(n, ctx);
  N_VConst(0.0, y);
  void* mem = CVodeCreate(CV_BDF, ctx);
  Check(CVodeInit(mem, CvRhs, 0.0, y), "CVodeInit");
  Check(CVodeSStolerances(mem, 1e-12, 1e-16), "tolerances");
  SUNMatrix A = SUNDenseMatrix(n, n, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  Check(CVodeSetLinearSolver(mem, LS, A), "linear solver");
  Check(CVodeSetUserData(mem, &rhs), "user data");
  Check(CVodeSetMaxNumSteps(mem, 100000), "max steps");

  // PID and delay line as docs/model.md writes them.
  const int d = controller ? static_cast<int>(std::floor(controller->delay / T + 1e-9)) : 0;
  const double delta = controller ? controller->delay - d * T : 0;
  const bool split = delta > 1e-9 * T;
  std::vector<Eigen::Vector2d> u;  // u_k
  double I[2] = {0, 0}, D[2] = {0, 0}, eprev[2] = {0, 0};
  auto command = [&](long j) -> Eigen::Vector2d {
    return j >= 0 ? u[j] : Eigen::Vector2d::Zero();
  };

  ReferenceRun out;
  double t = 0;
  for (std::size_t k = 0; k <= steps; ++k) {
    const double* q = N_VGetArrayPointer(y);
    Eigen::Vector2d now = Eigen::Vector2d::Zero();
    if (controller) {
      const auto& c = *controller;
      const double e[2] = {-c.measurement_scale_y * q[4], -c.measurement_scale_psi * q[5]};
      const PidGains g[2] = {c.lateral, c.yaw_gains()};
      double out_ch[2];
      for (int ch = 0; ch < 2; ++ch) {
        const double Tf = c.derivative_filter_time;
        if (k == 0) {
          I[ch] = T * e[ch];
          D[ch] = 0;
        } else {
          I[ch] += T * e[ch];
          D[ch] = (Tf * D[ch] + e[ch] - eprev[ch]) / (Tf + T);
        }
        eprev[ch] = e[ch];
        out_ch[ch] = g[ch].kp * e[ch] + g[ch].ki * I[ch] + g[ch].kd * D[ch];
      }
      const double lm = rhs.lm;
      now << out_ch[0] / 2 + out_ch[1] / (2 * lm), out_ch[0] / 2 - out_ch[1] / (2 * lm);
    }
    u.push_back(now);
    const Eigen::Vector2d newer = command(static_cast<long>(k) - d);
    const Eigen::Vector2d older = command(static_cast<long>(k) - d - 1);
    out.y_f.push_back(q[4]);
    out.psi_f.push_back(q[5]);
    out.F_front.push_back(split ? older(0) : newer(0));
    if (k == steps) break;
    rhs.t0 = t;
    rhs.e0[0] = track1[k];
    rhs.e0[1] = track2[k];
    rhs.e1[0] = track1[k + 1];
    rhs.e1[1] = track2[k + 1];
    rhs.split = split ? delta : 0;
    for (int j = 0; j < 2; ++j) {
      rhs.f_old[j] = older(j);
      rhs.f_new[j] = newer(j);
    }
    // Restart at every discontinuity of the input: t_k and t_k + delta.
    double tret = t;
    if (split) {
      Check(CVodeReInit(mem, t, y), "reinit");
      Check(CVodeSetStopTime(mem, t + delta), "stop");
      Check(CVode(mem, t + delta, y, &tret, CV_NORMAL), "CVode");
    }
    Check(CVodeReInit(mem, tret, y), "reinit");
    const double t_next = static_cast<double>(k + 1) * T;
    Check(CVodeSetStopTime(mem, t_next), "stop");
    Check(CVode(mem, t_next, y, &tret, CV_NORMAL), "CVode");
    t = t_next;
  }
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  CVodeFree(&mem);
  SUNContext_Free(&ctx);
  return out;
}

}  // namespace railstab::testing
