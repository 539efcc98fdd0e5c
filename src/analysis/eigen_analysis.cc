#include "analysis/eigen_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "model/linear_bogie.h"
#include "solve/continuous_plant.h"

namespace railstab {

Eigen::VectorXcd PassiveEigenvalues(const LinearAnalysisConfig& c, double speed) {
  const LinearBogie bogie(c.bogie, speed, c.input_model, "linear_analysis.bogie");
  const ContinuousPlant plant = MakePlant(bogie, ActuatorConfig{});
  return Eigenvalues(plant.A, "passive eigenvalues");
}

bool PassiveUnstable(const Eigen::VectorXcd& s) { return s.real().maxCoeff() > 0; }

EigenvalueRow MakeEigenvalueRow(const char* system, double speed, std::complex<double> s,
                                bool structural) {
  EigenvalueRow r;
  r.system = system;
  r.speed = speed;
  r.s = s;
  r.frequency_hz = std::abs(s.imag()) / (2 * std::numbers::pi);
  // s = 0 exactly (a marginal real mode) has no defined ratio; 0 says
  // "undamped", which is what such a mode is.
  r.damping_ratio = std::abs(s) > 0 ? -s.real() / std::abs(s) : 0.0;
  r.structural = structural;
  return r;
}

double LeastDamping(const Eigen::VectorXcd& s) {
  double least = std::numeric_limits<double>::infinity();
  double least_any = least;
  for (const auto& si : s) {
    const double zeta = MakeEigenvalueRow("", 0, si, false).damping_ratio;
    least_any = std::min(least_any, zeta);
    // LAPACK returns real eigenvalues (1x1 Schur blocks) with an imaginary
    // part of exactly 0, so the test needs no tolerance.
    if (si.imag() != 0) least = std::min(least, zeta);
  }
  return std::isfinite(least) ? least : least_any;
}

ControlledEigenvalues ControlledEigenvaluesAt(const LinearAnalysisConfig& c, double speed) {
  const LinearBogie bogie(c.bogie, speed, c.input_model, "linear_analysis.bogie");
  const ContinuousPlant plant = MakePlant(bogie, c.actuator);
  const DiscretePlant discrete = Discretise(plant, c.sample_time, c.controller->delay);
  const ClosedLoop loop =
      MakeClosedLoop(plant, discrete, *c.controller, c.bogie.actuator_lever_arm);
  ControlledEigenvalues e;
  e.z = ClassifyEigenvalues(loop.A, loop.structural);
  // The rule of JudgeStability, applied to the eigenvalues already at hand
  // rather than solving the eigenproblem a second time.
  double radius = 0;
  for (int i = 0; i < e.z.z.size(); ++i) {
    if (e.z.structural[i]) continue;
    const double r = std::abs(e.z.z[i]);
    radius = std::isnan(r) ? std::numeric_limits<double>::infinity() : std::max(radius, r);
  }
  e.unstable = !(radius < 1.0);
  return e;
}

namespace {

// One speed's rows in a fixed order, whatever order the solver returned:
// the least stable first (largest real part), a conjugate pair with the
// positive frequency first.
void SortSpeedRows(std::vector<EigenvalueRow>& rows, std::size_t first) {
  std::stable_sort(rows.begin() + static_cast<std::ptrdiff_t>(first), rows.end(),
                   [](const EigenvalueRow& a, const EigenvalueRow& b) {
                     if (a.s.real() != b.s.real()) return a.s.real() > b.s.real();
                     return a.s.imag() > b.s.imag();
                   });
}

}  // namespace

void AppendPassiveRows(double speed, const Eigen::VectorXcd& s,
                       std::vector<EigenvalueRow>& rows) {
  const std::size_t first = rows.size();
  for (const auto& si : s) rows.push_back(MakeEigenvalueRow("passive", speed, si, false));
  SortSpeedRows(rows, first);
}

int AppendControlledRows(double speed, double T, const ControlledEigenvalues& e,
                         std::vector<EigenvalueRow>& rows) {
  int omitted = 0;
  const std::size_t first = rows.size();
  for (int i = 0; i < e.z.z.size(); ++i) {
    const std::complex<double> z = e.z.z[i];
    if (std::abs(z) < kDelayLineEigenvalue) {
      ++omitted;
      continue;
    }
    // Principal branch: |Im s| <= pi / T, the Nyquist band of the loop.
    rows.push_back(MakeEigenvalueRow("controlled", speed, std::log(z) / T, e.z.structural[i]));
  }
  SortSpeedRows(rows, first);
  return omitted;
}

}  // namespace railstab
