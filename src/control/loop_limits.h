// Bounds on the inputs that drive the cost or the conditioning of a control
// loop, checked when a job is validated (docs/api.md, "Limits"). Each is far
// outside anything physical, so it only refuses input that would otherwise
// overflow the closed-loop matrices or make one job's eigenproblem hold a
// worker for seconds without a chance to cancel.
#pragma once

#include <string_view>

namespace railstab {

// |kp|, |ki|, |kd| per scaled unit (N/mm, N/(mm s), N s/mm with the default
// scales), and the inner-loop gains of an inertial actuator. The paper's
// gains are below 200; 1e8 N/mm is 1e11 N/m, still far from overflow.
inline constexpr double kMaxGain = 1e8;
// Measurement scales, 1/m and 1/rad (default 1000: mm, mrad).
inline constexpr double kMinScale = 1e-6;
inline constexpr double kMaxScale = 1e9;
// Whole samples of loop delay: each adds two states to the sampled closed
// loop, whose dense eigenproblem is solved per speed of an analysis and per
// stability check. 250 samples (0.25 s at 1 kHz, eight times the paper's
// 30 ms) give about 520 states, solved in 0.5-0.8 s on a 2-core machine
// (bench/README.md): the longest step of a job that cannot check for a
// cancel in between.
inline constexpr int kMaxDelaySamples = 250;

// ResourceExhausted naming both fields, the value and the bound when the
// delay needs more than kMaxDelaySamples commands in the line.
void RequireDelayWithinLimit(std::string_view delay_field, double delay,
                             std::string_view sample_time_field, double sample_time);

}  // namespace railstab
