#include "hil/session/session_plant.h"

#include <cmath>

#include <fmt/format.h>

#include "core/errors.h"
#include "model/linear_bogie.h"
#include "solve/continuous_plant.h"
#include "solve/sampled_data.h"
#include "vehicle/vehicle_integrator.h"
#include "vehicle/vehicle_model.h"

namespace railstab::hil {

double RaisedCosine(double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  return 0.5 * (1 - std::cos(M_PI * x));
}

namespace {

// Samples of the model steps the whole session may take: the run, the
// ramp-out and a safe phase of at most 1 s, plus one.
std::size_t SessionSteps(const SessionConfig& c) {
  const double cycles = static_cast<double>(c.Cycles() + c.RampOutCycles()) + std::ceil(1.0 / c.period()) + 2;
  return static_cast<std::size_t>(cycles) * static_cast<std::size_t>(c.exchange_steps) + 2;
}

double Fade(const SessionConfig& c, double distance_from_start, double speed) {
  const double length = speed * c.ramp_in;
  return length > 0 ? RaisedCosine(distance_from_start / length) : 1.0;
}

class LinearBogiePlant final : public SessionPlantModel {
 public:
  explicit LinearBogiePlant(const SessionConfig& c) {
    const LinearSimulationConfig& lc = c.linear;
    LinearBogie bogie(lc.bogie, lc.speed, lc.input_model, "hil_session.bogie");
    const ContinuousPlant plant = MakePlant(bogie, ActuatorConfig{});
    const DiscretePlant d = Discretise(plant, c.model_step, 0.0);
    n_ = plant.n;
    W_.resize(n_, n_ + 6);
    W_ << d.Phi, d.H0, d.H1, d.G_new;
    q_ = Eigen::VectorXd::Zero(n_);
    v_ = Eigen::VectorXd::Zero(n_ + 6);
    next_ = Eigen::VectorXd::Zero(n_);
    const auto track = lc.track.Build("hil_session.track");
    const double b = lc.bogie.half_wheelbase;
    const double ds = lc.speed * c.model_step;
    const std::size_t n = SessionSteps(c);
    if (lc.track.source == TrackConfig::Source::kTable) {
      static_cast<const TabulatedIrregularity&>(*track).RequireCovers(-b, b + ds * static_cast<double>(n),
                                                                      "hil_session.track.file");
    }
    e1_ = track->Sample(b, ds, n);
    e2_ = track->Sample(-b, ds, n);
    // The fade over distance from the leading wheelset's start.
    for (std::size_t i = 0; i < n; ++i) {
      e1_[i] *= Fade(c, static_cast<double>(i) * ds, lc.speed);
      e2_[i] *= Fade(c, static_cast<double>(i) * ds - 2 * b, lc.speed);
    }
    describe_ = fmt::format("LINEAR_BOGIE ({} states, exact discretisation at h = {} s)", n_, c.model_step);
  }
  PlantMeasure Measure() const override {
    PlantMeasure m;
    m.frame[0] = q_(ContinuousPlant::kFrameLateral);
    m.frame[1] = q_(ContinuousPlant::kFrameYaw);
    m.carbody_acc = m.carbody_acc_rear = std::nan("");
    return m;
  }
  bool Step(const std::array<double, 4>& f, const char** fault) override {
    if (j_ + 1 >= e1_.size()) {
      *fault = "plant: past the end of the sampled track";
      return false;
    }
    v_.head(n_) = q_;
    v_(n_) = e1_[j_];
    v_(n_ + 1) = e2_[j_];
    v_(n_ + 2) = e1_[j_ + 1];
    v_(n_ + 3) = e2_[j_ + 1];
    v_(n_ + 4) = f[0];
    v_(n_ + 5) = f[1];
    next_.noalias() = W_ * v_;
    q_.swap(next_);
    ++j_;
    if (!q_.allFinite()) {
      *fault = "plant: non-finite state";
      return false;
    }
    return true;
  }
  int bogies() const override { return 1; }
  bool has_carbody() const override { return false; }
  std::uint64_t steps() const override { return j_; }
  std::string Describe() const override { return describe_; }

 private:
  int n_ = 12;
  Eigen::MatrixXd W_;
  Eigen::VectorXd q_, v_, next_;
  std::vector<double> e1_, e2_;
  std::size_t j_ = 0;
  std::string describe_;
};

class VehiclePlant final : public SessionPlantModel {
 public:
  explicit VehiclePlant(const SessionConfig& c) : h_(c.model_step) {
    VehicleSimulationConfig vc = c.vehicle;
    vc.duration = static_cast<double>(SessionSteps(c)) * c.model_step;
    vc.integrator.kind = VehicleIntegratorKind::kRk4;
    vc.integrator.fixed_step = c.model_step / c.substeps;
    model_ = std::make_unique<VehicleModel>(vc.model, vc.speed);
    auto track = BuildVehicleTrack(vc, *model_);
    if (c.ramp_in > 0) {
      // The fade from the leading wheelset's position at t = 0.
      const double lead = vc.model.parameters.bogie_pivot_half_distance + vc.model.parameters.half_wheelbase;
      auto faded = std::make_shared<VehicleTrack>(*track);
      faded->ApplyEnvelope([&](double s) { return Fade(c, s - lead, vc.speed); });
      track = faded;
    }
    model_->set_track(track);
    const double measure = Rk4StabilityMeasure(*model_, vc.integrator.fixed_step);
    if (measure >= 2.5) {
      throw InvalidArgument(fmt::format(
          "hil_session.substeps: RK4 with a {} s step is unstable for this case (h |lambda_max| = {:.2f}, "
          "needs < 2.5); use more substeps",
          vc.integrator.fixed_step, measure));
    }
    integrator_ = std::make_unique<VehicleIntegrator>(*model_, vc.integrator, Eigen::VectorXd::Zero(model_->states()));
    xdot_.resize(model_->states());
    const VehicleParameters& p = vc.model.parameters;
    floor_x_ = p.bogie_pivot_half_distance;
    floor_z_ = p.floor_height - p.carbody_cg_height;
    gravity_ = vc.gravity_in_ride_index;
    describe_ = fmt::format("VEHICLE ({} DOF, {} states, RK4 at {} s)", model_->dof(), model_->states(),
                            vc.integrator.fixed_step);
    UpdateOutputs();
  }
  PlantMeasure Measure() const override {
    PlantMeasure m;
    const double* x = integrator_->state().data();
    const Eigen::Vector2d a = model_->Measure(0, x);
    m.frame[0] = a(0);
    m.frame[1] = a(1);
    if (model_->bogies() > 1) {
      const Eigen::Vector2d b = model_->Measure(1, x);
      m.frame[2] = b(0);
      m.frame[3] = b(1);
    }
    m.carbody_acc = carbody_acc_[0];
    m.carbody_acc_rear = carbody_acc_[1];
    return m;
  }
  bool Step(const std::array<double, 4>& f, const char** fault) override {
    for (int i = 0; i < kActuators; ++i) commands_[i] = f[i];
    try {
      integrator_->Advance(static_cast<double>(j_ + 1) * h_, commands_);
    } catch (const VehicleRunError&) {
      *fault = "plant: the vehicle model failed (outside the contact table, wheel lift or a solver failure)";
      return false;
    }
    ++j_;
    if (!integrator_->state().allFinite()) {
      *fault = "plant: non-finite state";
      return false;
    }
    UpdateOutputs();
    return true;
  }
  int bogies() const override { return model_->bogies(); }
  bool has_carbody() const override { return true; }
  std::uint64_t steps() const override { return j_; }
  std::string Describe() const override { return describe_; }

 private:
  void UpdateOutputs() {
    model_->Derivative(integrator_->time(), integrator_->state().data(), commands_, xdot_.data(), &outputs_);
    for (int j = 0; j < 2; ++j) {
      const double x = j == 0 ? floor_x_ : -floor_x_;
      double a = outputs_.acceleration(0, 0) + x * outputs_.acceleration(0, 4) - floor_z_ * outputs_.acceleration(0, 2);
      if (gravity_) a += 9.81 * outputs_.position(0, 2);
      carbody_acc_[j] = a;
    }
  }

  double h_;
  std::unique_ptr<VehicleModel> model_;
  std::unique_ptr<VehicleIntegrator> integrator_;
  std::array<double, kActuators> commands_{};
  Eigen::VectorXd xdot_;
  VehicleOutputs outputs_;
  double floor_x_ = 0, floor_z_ = 0;
  std::array<double, 2> carbody_acc_{};
  bool gravity_ = true;
  std::uint64_t j_ = 0;
  std::string describe_;
};

}  // namespace

std::unique_ptr<SessionPlantModel> MakeSessionPlant(const SessionConfig& config) {
  if (config.plant == SessionPlant::kLinearBogie) return std::make_unique<LinearBogiePlant>(config);
  return std::make_unique<VehiclePlant>(config);
}

}  // namespace railstab::hil
