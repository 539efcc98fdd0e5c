#include "analysis/frequency_response.h"

#include <numbers>

#include <Eigen/Dense>

#include "model/linear_bogie.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"

namespace railstab {

std::complex<double> ContinuousPid(const PidGains& g, double filter_time,
                                   std::complex<double> s) {
  return g.kp + g.ki / s + g.kd * s / (filter_time * s + 1.0);
}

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
  Eigen::MatrixXcd E = Eigen::MatrixXcd::Zero(2, n);
  Eigen::Matrix2cd alloc = Eigen::Matrix2cd::Zero();
  if (controller != nullptr) {
    E(0, ContinuousPlant::kFrameLateral) = -controller->measurement_scale_y;
    E(1, ContinuousPlant::kFrameYaw) = -controller->measurement_scale_psi;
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
    if (controller != nullptr) {
      const Complex delay = std::exp(-s * controller->delay);
      const double tf = controller->derivative_filter_time;
      const Eigen::Vector2cd k(ContinuousPid(controller->lateral, tf, s),
                               ContinuousPid(controller->yaw_gains(), tf, s));
      feedback = alloc * (delay * k).asDiagonal() * E;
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
