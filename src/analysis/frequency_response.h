// Frequency response of the bogie to track alignment (docs/analysis.md), per metre of alignment at the leading wheelset; the
// trailing wheelset sees the same track 2b/v later, so with s = i 2 pi f
//
//   q' = A q + B_e e + B_v e' + B_c F_c,   e = [1, e^{-s 2b/v}]^T e^{s t}
//   b(s) = (B_e + s B_v) [1, e^{-s 2b/v}]^T          (the job's input model)
//
// Passive: the bare bogie, q = (sI - A)^{-1} b(s).
// Controlled: the continuous PID of each channel
//   K(s) = kp + ki / s + kd s / (T_f s + 1)
// (the limit T -> 0 of the sampled law of control/pid_channel.h, through the
// same controller block as the sampled loop, control/sampled_controller.h)
// acts on the error e_c = E q, E = [-scale_y at y_f; -scale_psi at psi_f],
// and its output reaches the actuators after the exact delay and the
// allocation (control/delay_line.h, control/allocation.h):
//   F_c = Alloc diag(K_lat, K_yaw) e^{-s tau} E q =: G(s) E q
//   (sI - A - B_c G(s) E) q = b(s),   F_t = (C_f + D_f G(s) E) q.
#pragma once

#include <complex>
#include <vector>

#include "analysis/linear_analysis.h"
#include "control/controller_config.h"

namespace railstab {

// Rows "y_f", "psi_f" (passive), and also "F_front", "F_rear" (controlled,
// when config.controller is set), frequency by frequency, at config.speed.
void AppendFrequencyResponse(const LinearAnalysisConfig& config,
                             const std::vector<double>& frequencies_hz,
                             const RunControl& control,
                             std::vector<FrequencyResponseRow>& rows);

}  // namespace railstab
