// The sampled-data time loop shared by every linear run: at each control
// instant t_k the PID reads the frame, its command enters the delay line, the
// outputs at t_k are recorded, and the exact discrete step advances the plant
// to t_{k+1} (solve/sampled_data.h).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "control/controller_config.h"
#include "core/run_control.h"
#include "solve/continuous_plant.h"
#include "solve/linear_simulation.h"
#include "solve/sampled_data.h"

namespace railstab {

struct LoopSetup {
  const ContinuousPlant* plant = nullptr;
  const DiscretePlant* discrete = nullptr;
  std::optional<ControllerConfig> controller;
  ActuatorConfig actuator;
  double lever_arm = 0;
  double sample_time = 0;
  std::size_t steps = 0;         // N: samples k = 0..N
  std::size_t settle_index = 0;  // statistics from this sample on
  const std::vector<double>* track1 = nullptr;  // e_1 at t_k, N + 1 values
  const std::vector<double>* track2 = nullptr;
};

// Full run: summary statistics (not stability) and optionally the series.
LinearSimulationResult RunSimulationLoop(const LoopSetup& setup, bool keep_series,
                                         const RunControl& control);

// y_s and phi_s only.
std::array<double, 2> RunObjectiveLoop(const LoopSetup& setup);

}  // namespace railstab
