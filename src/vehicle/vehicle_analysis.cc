#include "vehicle/vehicle_analysis.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <fmt/format.h>

#include "contact/conicity.h"
#include "core/errors.h"
#include "core/validate.h"
#include "optimise/parallel_for.h"
#include "vehicle/vehicle_integrator.h"
#include "vehicle/vehicle_simulation.h"

namespace railstab {

namespace {

// The amplitude of the leading wheelset, max |y_w1| over the last `window`
// seconds of a passive run at constant speed from `x0`.
struct Segment {
  Eigen::VectorXd final_state;
  double amplitude = 0;
};

// The same with the controller on: the loop of a vehicle simulation on a
// straight track (the controller starts afresh at each segment).
Segment RunControlledSegment(const VehicleModelConfig& config, const ControllerConfig& controller, double speed,
                             const Eigen::VectorXd& x0, double duration, double window, const RunControl& control) {
  VehicleSimulationConfig run;
  run.model = config;
  run.speed = speed;
  run.duration = duration;
  run.settle_time = duration - window;
  run.track.source = TrackConfig::Source::kNone;
  run.controller = controller;
  run.initial_state = x0;
  const VehicleSimulationResult r = RunVehicleSimulation(run, control);
  if (!r.failure.empty()) throw NumericalError(fmt::format("bifurcation at {:.3f} m/s: {}", speed, r.failure));
  if (!r.complete) throw Cancelled();
  Segment s;
  s.final_state = r.final_state;
  for (std::size_t c = 0; c < r.series.columns.size(); ++c) {
    if (r.series.columns[c] != "y_wheelset1") continue;
    const auto& y = r.series.values[c];
    const std::size_t from = static_cast<std::size_t>(std::llround(run.settle_time / run.output_sample_time));
    for (std::size_t k = from; k < y.size(); ++k) s.amplitude = std::max(s.amplitude, std::abs(y[k]));
  }
  return s;
}

Segment RunSegment(const VehicleModelConfig& config, double speed, const Eigen::VectorXd& x0, double duration,
                   double window, const RunControl& control) {
  VehicleModel model(config, speed);
  VehicleIntegrator integrator(model, IntegratorSettings{}, x0);
  const int iy = model.Index(Body::kWheelset1, Coordinate::kY);
  const double T = 1e-3;
  const std::size_t steps = static_cast<std::size_t>(std::llround(duration / T));
  const std::size_t from = steps - static_cast<std::size_t>(std::llround(window / T));
  Segment s;
  for (std::size_t k = 0; k < steps; ++k) {
    if (k % 1000 == 0) control.ThrowIfCancelled();
    integrator.Advance(static_cast<double>(k + 1) * T, {});
    if (k + 1 >= from) s.amplitude = std::max(s.amplitude, std::abs(integrator.state()(iy)));
  }
  s.final_state = integrator.state();
  return s;
}

// The disturbed start: 5 mm lateral offset of every wheelset and frame.
Eigen::VectorXd Offset(const VehicleModel& model, double offset) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.states());
  for (Body b : {Body::kFrame1, Body::kFrame2, Body::kWheelset1, Body::kWheelset2, Body::kWheelset3,
                 Body::kWheelset4}) {
    const int i = model.Index(b, Coordinate::kY);
    if (i >= 0) x(i) = offset;
  }
  return x;
}

constexpr double kLimitCycle = 0.5e-3;  // m: an amplitude above this is a limit cycle

}  // namespace

void VehicleAnalysisConfig::Validate(std::size_t max_speed_points) const {
  if (geometry) {
    RequireInRange("contact_geometry.y_min", geometry->y_min, -0.02, 0);
    RequireInRange("contact_geometry.y_max", geometry->y_max, 0, 0.02);
    RequireInRange("contact_geometry.y_step", geometry->y_step, 1e-6, 1e-3);
  }
  for (std::size_t i = 0; i < conicity_amplitudes.size(); ++i) {
    RequireInRange(fmt::format("conicity_amplitudes[{}]", i), conicity_amplitudes[i], 1e-4, 0.01);
  }
  if (eigen) {
    RequirePositive("eigen.speed_min", eigen->speed_min);
    if (!(eigen->speed_max > eigen->speed_min) || eigen->speed_max > 200) {
      throw InvalidArgument(fmt::format("eigen.speed_max must be in (speed_min = {}, 200] m/s, got {}",
                                        eigen->speed_min, eigen->speed_max));
    }
    RequirePositive("eigen.speed_step", eigen->speed_step);
    const double points = (eigen->speed_max - eigen->speed_min) / eigen->speed_step + 1;
    if (points > static_cast<double>(max_speed_points)) {
      throw ResourceExhausted(fmt::format("eigen: {:.0f} speeds, the server's limit is {}", points, max_speed_points));
    }
  }
  if (critical_speed) {
    const CriticalSpeed& c = *critical_speed;
    if (c.controlled && !controller) {
      throw InvalidArgument("critical_speed.controlled needs a controller block");
    }
    if (c.speed_start >= 0) RequireInRange("critical_speed.speed_start", c.speed_start, 1, 200);
    RequireInRange("critical_speed.deceleration", c.deceleration, 1e-3, 10);
    RequireInRange("critical_speed.speed_min", c.speed_min, 1, 200);
    RequireInRange("critical_speed.speed_step", c.speed_step, 0.1, 50);
    RequireInRange("critical_speed.dwell", c.dwell, 2, 100);
  }
}

VehicleAnalysisResult AnalyseVehicle(const VehicleAnalysisConfig& config, const RunControl& control) {
  VehicleAnalysisResult r;
  const VehicleModel model(config.model, 100);  // validates the whole set-up
  // The classical rigid geometry: the contact jumps to the flange.
  const auto rigid = VehicleModel::ProfileContactTable(config.model, contact::FlangeContact::kRigid);
  const contact::ContactTable& table = *rigid;
  const VehicleAnalysisConfig::Geometry g = config.geometry.value_or(VehicleAnalysisConfig::Geometry{});
  const int points = static_cast<int>(std::floor((g.y_max - g.y_min) / g.y_step + 1e-9)) + 1;
  for (int i = 0; i < points; ++i) {
    const double y = g.y_min + i * g.y_step;
    contact::ContactState s;
    if (!table.Evaluate(y, s)) continue;
    r.geometry.push_back({y, s.left.radius - s.right.radius, s.left.radius, s.right.radius, s.left.angle,
                          s.right.angle, s.roll});
  }
  const double limit = std::min(-table.y_min(), table.y_max());
  const contact::RadiusDifference dr = [&](double y) { return table.RollingRadiusDifference(y); };
  for (double a : config.conicity_amplitudes) {
    ConicityRow row{a, NAN, NAN, NAN};
    try {
      row.conicity = contact::ConicityHarmonic(dr, limit, a);
    } catch (const std::invalid_argument&) {
    }
    row.regression = contact::ConicityRegression(dr, limit, a);
    row.secant = contact::ConicitySecant(dr, limit, a);
    r.conicity.push_back(row);
    if (std::abs(a - 0.003) < 1e-12 && std::isfinite(row.conicity)) r.conicity_3mm = row.conicity;
  }
  if (!r.conicity_3mm) {
    try {
      r.conicity_3mm = contact::ConicityHarmonic(dr, limit, 0.003);
    } catch (const std::invalid_argument&) {
    }
  }
  control.ReportProgress(0.05);
  if (config.eigen) {
    const auto& e = *config.eigen;
    const int n = static_cast<int>(std::floor((e.speed_max - e.speed_min) / e.speed_step + 1e-9)) + 1;
    std::vector<std::vector<VehicleMode>> per(n);
    ParallelFor(n, 2, [&](std::size_t i) {
      control.ThrowIfCancelled();
      per[i] = VehicleModes(config.model, e.speed_min + static_cast<double>(i) * e.speed_step, true);
    });
    for (auto& modes : per) r.eigenvalues.insert(r.eigenvalues.end(), modes.begin(), modes.end());
    r.critical_speed_linear =
        VehicleLinearCriticalSpeed(config.model, e.speed_min, e.speed_max, e.speed_step, 1e-3, &control);
    control.ReportProgress(0.3);
  }
  if (config.critical_speed) {
    const auto& c = *config.critical_speed;
    double start = c.speed_start;
    if (start < 0) {
      if (!r.critical_speed_linear && !config.eigen) {
        r.critical_speed_linear = VehicleLinearCriticalSpeed(config.model, 30, 150, 2, 1e-3, &control);
      }
      start = r.critical_speed_linear ? 1.3 * *r.critical_speed_linear
                                      : (config.eigen ? config.eigen->speed_max : 150.0);
    }
    VehicleModel ramp_model(config.model, start);
    if (!c.bifurcation && c.controlled) {
      // Ramp-down with the controller on: the vehicle simulation's loop with
      // the speed falling, in 20 s pieces (each continues from the last
      // state; the controller starts afresh), until the leading wheelset's
      // amplitude over one second drops below 0.5 mm.
      constexpr double kPiece = 20;
      const double total = (start - c.speed_min) / c.deceleration;
      Eigen::VectorXd x = Offset(ramp_model, 0.005);
      double t0 = 0;
      while (t0 < total && !r.critical_speed_nonlinear) {
        VehicleSimulationConfig run;
        run.model = config.model;
        run.speed = start - c.deceleration * t0;
        run.deceleration = c.deceleration;
        run.duration = std::min(kPiece, total - t0);
        run.settle_time = 0;
        run.track.source = TrackConfig::Source::kNone;
        run.controller = *config.controller;
        run.initial_state = x;
        RunControl piece;
        piece.cancel = control.cancel;
        const VehicleSimulationResult sim = RunVehicleSimulation(run, piece);
        if (!sim.failure.empty())
          throw NumericalError(fmt::format("ramp-down at {:.3f} m/s: {}", run.speed, sim.failure));
        if (!sim.complete) throw Cancelled();
        const std::vector<double>* y = nullptr;
        for (std::size_t col = 0; col < sim.series.columns.size(); ++col)
          if (sim.series.columns[col] == "y_wheelset1") y = &sim.series.values[col];
        if (!y) throw NumericalError("ramp-down: no y_wheelset1 in the run's series");
        const std::size_t per_second = static_cast<std::size_t>(std::llround(1.0 / run.output_sample_time));
        for (std::size_t from = 0; from + per_second <= y->size(); from += per_second) {
          double amplitude = 0;
          for (std::size_t k = from; k < from + per_second; ++k) amplitude = std::max(amplitude, std::abs((*y)[k]));
          const double t = t0 + static_cast<double>(from + per_second) * run.output_sample_time;
          const double v = start - c.deceleration * t;
          r.ramp.emplace_back(v, amplitude);
          if (t > 1.5 && amplitude < kLimitCycle) {
            r.critical_speed_nonlinear = v;
            break;
          }
        }
        x = sim.final_state;
        t0 += run.duration;
        control.ReportProgress(0.3 + 0.7 * std::min(1.0, t0 / total));
      }
      if (!r.critical_speed_nonlinear) {
        r.critical_speed_note = fmt::format("the limit cycle persists down to {:.2f} m/s with the controller on",
                                            c.speed_min);
      } else if (r.ramp.size() < 3) {
        r.critical_speed_note = fmt::format("no limit cycle at the start speed {:.2f} m/s: start higher", start);
        r.critical_speed_nonlinear.reset();
      }
    } else if (!c.bifurcation) {
      // Ramp-down: decelerate from a disturbed start until the leading
      // wheelset's amplitude over the last second drops below 0.5 mm.
      ramp_model.set_deceleration(-c.deceleration);
      VehicleIntegrator integrator(ramp_model, IntegratorSettings{}, Offset(ramp_model, 0.005));
      const int iy = ramp_model.Index(Body::kWheelset1, Coordinate::kY);
      const double T = 1e-3;
      const double total = (start - c.speed_min) / c.deceleration;
      std::deque<double> last;
      double amplitude_window = 0;
      for (std::size_t k = 0;; ++k) {
        const double t = static_cast<double>(k + 1) * T;
        if (t > total) break;
        if (k % 1000 == 0) {
          control.ThrowIfCancelled();
          control.ReportProgress(0.3 + 0.7 * t / total);
        }
        integrator.Advance(t, {});
        amplitude_window = std::max(amplitude_window, std::abs(integrator.state()(iy)));
        if ((k + 1) % 1000 == 0) {
          const double v = ramp_model.SpeedAt(t);
          r.ramp.emplace_back(v, amplitude_window);
          if (t > 1.5 && amplitude_window < kLimitCycle) {
            r.critical_speed_nonlinear = v;
            break;
          }
          amplitude_window = 0;
        }
      }
      if (!r.critical_speed_nonlinear) {
        r.critical_speed_note = fmt::format("the limit cycle persists down to {:.2f} m/s", c.speed_min);
      } else if (r.ramp.size() < 3) {
        r.critical_speed_note = fmt::format("no limit cycle at the start speed {:.2f} m/s: start higher", start);
        r.critical_speed_nonlinear.reset();
      }
    } else {
      // Bifurcation diagram: the descending branch by continuation, the
      // ascending branch from the equilibrium + 0.1 mm at every speed.
      std::vector<double> speeds;
      for (double v = start; v >= c.speed_min - 1e-9; v -= c.speed_step) speeds.push_back(v);
      std::vector<Segment> ascending(speeds.size());
      auto segment = [&](double v, const Eigen::VectorXd& x0) {
        return c.controlled ? RunControlledSegment(config.model, *config.controller, v, x0, c.dwell, 5, control)
                            : RunSegment(config.model, v, x0, c.dwell, 5, control);
      };
      ParallelFor(speeds.size() + 1, 2, [&](std::size_t i) {
        if (i == 0) {
          Eigen::VectorXd x = Offset(ramp_model, 0.005);
          for (std::size_t j = 0; j < speeds.size(); ++j) {
            const Segment s = segment(speeds[j], x);
            r.bifurcation.push_back({speeds[j], s.amplitude, "descending"});
            x = s.final_state;
          }
          return;
        }
        ascending[i - 1] = segment(speeds[i - 1], Offset(ramp_model, 1e-4));
      });
      for (std::size_t j = speeds.size(); j-- > 0;) {
        r.bifurcation.push_back({speeds[j], ascending[j].amplitude, "ascending"});
      }
      for (const BifurcationRow& row : r.bifurcation) {
        if (row.branch == "descending" && row.amplitude > kLimitCycle) {
          r.critical_speed_nonlinear = r.critical_speed_nonlinear ? std::min(*r.critical_speed_nonlinear, row.speed)
                                                                  : row.speed;
        }
      }
      if (!r.critical_speed_nonlinear) {
        r.critical_speed_note = "no limit cycle on the descending branch";
      } else if (*r.critical_speed_nonlinear <= speeds.back() + 1e-9) {
        r.critical_speed_note = fmt::format(
            "the limit cycle persists down to the lowest speed {:.3f} m/s: the nonlinear critical speed is at "
            "or below it (lower critical_speed.speed_min)", speeds.back());
      }
    }
  }
  control.ReportProgress(1.0);
  return r;
}

}  // namespace railstab
