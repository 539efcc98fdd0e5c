// Eigenvalues of the bogie at one speed for linear_analysis
// (docs/analysis.md):
//  - passive: continuous eigenvalues s (1/s) of the bare bogie, the 12-state
//    A of MakePlant with IDEAL actuators and no command;
//  - controlled: eigenvalues z of the exact sampled-data closed loop at the
//    sample time T, delay as shift states, structural modes flagged
//    (INERTIAL actuator with an integrating PID channel), mapped s = ln(z) / T.
// Unstable means max Re(s) > 0 (passive) or a spectral radius >= 1 over the
// non-structural modes (controlled, the rule of JudgeStability).
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "analysis/linear_analysis.h"
#include "solve/sampled_data.h"

namespace railstab {

// |z| below this is a pure delay-line state (z = 0): it has no finite s.
inline constexpr double kDelayLineEigenvalue = 1e-12;

Eigen::VectorXcd PassiveEigenvalues(const LinearAnalysisConfig& config, double speed);
bool PassiveUnstable(const Eigen::VectorXcd& s);

// Least damping ratio over the oscillatory modes (Im s != 0); over all modes
// when there is none.
double LeastDamping(const Eigen::VectorXcd& s);

struct ControlledEigenvalues {
  ClassifiedEigenvalues z;
  bool unstable = false;
};
// Requires config.controller.
ControlledEigenvalues ControlledEigenvaluesAt(const LinearAnalysisConfig& config, double speed);

EigenvalueRow MakeEigenvalueRow(const char* system, double speed, std::complex<double> s,
                                bool structural);
void AppendPassiveRows(double speed, const Eigen::VectorXcd& s,
                       std::vector<EigenvalueRow>& rows);
// Returns how many eigenvalues were left out as delay-line states.
int AppendControlledRows(double speed, double sample_time, const ControlledEigenvalues& e,
                         std::vector<EigenvalueRow>& rows);

}  // namespace railstab
