#include "analysis/frequency_response.h"

#include <numbers>
#include <optional>

#include <Eigen/Dense>

#include "control/allocation.h"
#include "control/delay_line.h"
#include "control/sampled_controller.h"
#include "model/linear_bogie.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"

namespace railstab {

namespace {

using Complex = std::complex<double>;

void AppendSystem(const char* system, const ContinuousPlant& plant, double lag,
                  const ControllerConfig* controller, double lever_arm,
                  const std::vector<double>& frequencies_hz, const RunControl& control,
                  std::vector<FrequencyResponseRow>& rows) {
  const int n = plant.n;
  const Eigen::MatrixXcd A = plant.A.cast<Complex>();
  const Eigen::MatrixXcd Be = plant.B_e.cast<Complex>();
  const Eigen::MatrixXcd Bv = plant.B_v.cast<Complex>();
  const Eigen::MatrixXcd Bc = plant.B_c.cast<Complex>();
  const Eigen::MatrixXcd Cf = plant.C_f.cast<Complex>();
  const Eigen::MatrixXcd Df = plant.D_f.cast<Complex>();
  // y = Cm q, the measured [y_f, psi_f].
  Eigen::MatrixXcd Cm = Eigen::MatrixXcd::Zero(2, n);
  Cm(0, ContinuousPlant::kFrameLateral) = 1;
  Cm(1, ContinuousPlant::kFrameYaw) = 1;
  std::optional<SampledController> pid;
  Eigen::Matrix2cd alloc = Eigen::Matrix2cd::Zero();
  if (controller != nullptr) {
    // The sample time does not enter the continuous responses.
    pid.emplace(*controller, 1.0);
    alloc = AllocationMatrix(lever_arm).cast<Complex>();
  }
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(n, n);

  for (std::size_t i = 0; i < frequencies_hz.size(); ++i) {
    if ((i & 255) == 255) control.ThrowIfCancelled();
    const double f = frequencies_hz[i];
    const Complex s(0, 2 * std::numbers::pi * f);
    const Eigen::Vector2cd w(1.0, std::exp(-s * lag));
    const Eigen::VectorXcd b = (Be + s * Bv) * w;
    Eigen::MatrixXcd system_matrix = s * I - A;
    Eigen::MatrixXcd feedback = Eigen::MatrixXcd::Zero(2, n);  // F_c = feedback q
    if (pid) {
      const Complex delay = ContinuousDelayResponse(controller->delay, s);
      const Eigen::Vector2cd k = pid->ContinuousResponse(s);
      feedback = alloc * (delay * k).asDiagonal() * Cm;
      system_matrix -= Bc * feedback;
    }
    const Eigen::VectorXcd q = system_matrix.partialPivLu().solve(b);
    auto add = [&](const char* output, Complex value) {
      rows.push_back({system, output, f, value});
    };
    add("y_f", q(ContinuousPlant::kFrameLateral));
    add("psi_f", q(ContinuousPlant::kFrameYaw));
    if (controller != nullptr) {
      const Eigen::Vector2cd ft = (Cf + Df * feedback) * q;
      add("F_front", ft(0));
      add("F_rear", ft(1));
    }
  }
}

}  // namespace

void AppendFrequencyResponse(const LinearAnalysisConfig& c,
                             const std::vector<double>& frequencies_hz,
                             const RunControl& control,
                             std::vector<FrequencyResponseRow>& rows) {
  const LinearBogie bogie(c.bogie, c.speed, c.input_model, "linear_analysis.bogie");
  const double lag = bogie.TrailingLag();
  const double lm = c.bogie.actuator_lever_arm;
  AppendSystem("passive", MakePlant(bogie, ActuatorConfig{}), lag, nullptr, lm,
               frequencies_hz, control, rows);
  if (c.controller) {
    AppendSystem("controlled", MakePlant(bogie, c.actuator), lag, &*c.controller, lm,
                 frequencies_hz, control, rows);
  }
}

}  // namespace railstab
