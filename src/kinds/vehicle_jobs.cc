// The two vehicle job kinds: a time-domain simulation (built-in or remote
// controller) and an analysis.
#include <cctype>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "adapter/time_series_csv.h"
#include "adapter/vehicle_conversion.h"
#include "core/errors.h"
#include "core/validate.h"
#include "kinds/cosim_session.h"
#include "adapter/struct_value.h"
#include "kinds/job_kinds.h"
#include "runner/job_errors.h"

namespace railstab::jobs {
namespace {

constexpr std::string_view kSimulation = "vehicle_simulation";
constexpr std::string_view kAnalysis = "vehicle_analysis";


void WriteTable(std::ostream& out, const TimeSeries& table) {
  TimeSeriesCsvWriter csv(out);
  csv.Append(table);
}

constexpr double kDefaultRemoteTimeout = 10;  // s

double RemoteTimeout(const v1::VehicleSimulation& s) {
  if (!s.has_remote_timeout()) return kDefaultRemoteTimeout;
  RequireInRange("vehicle_simulation.remote_timeout", s.remote_timeout(), 1e-3, 3600);
  return s.remote_timeout();
}

// "ALIGNMENT,CROSS_LEVEL": the track channels as a spec names them (the
// upper-case form of their column names).
std::string TrackChannelList(const std::vector<TrackChannel>& channels) {
  std::string out;
  for (TrackChannel c : channels) {
    if (!out.empty()) out += ',';
    for (const char* p = TrackChannelName(c); *p; ++p) out += static_cast<char>(std::toupper(*p));
  }
  return out;
}

// What a co-simulation peer is told before the first step: the channels in
// the order of the exchange, and the loop's timing.
v1::CosimLayout Layout(const VehicleSimulationConfig& config) {
  v1::CosimLayout layout;
  const int bogies = config.model.dof == VehicleDof::kBogie6 ? 1 : 2;
  auto channel = [](auto* list, std::string name, const char* unit) {
    v1::CosimChannel& c = *list->Add();
    c.set_name(std::move(name));
    c.set_unit(unit);
  };
  // The loop always carries both bogies' slots; a one-bogie model leaves
  // the second at zero and ignores its commands.
  for (int j = 1; j <= 2; ++j) {
    channel(layout.mutable_measured(), fmt::format("y_frame{}", j), "m");
    channel(layout.mutable_measured(), fmt::format("psi_frame{}", j), "rad");
  }
  for (int j = 1; j <= 2; ++j) {
    channel(layout.mutable_commands(), fmt::format("F_front{}", j), "N");
    channel(layout.mutable_commands(), fmt::format("F_rear{}", j), "N");
  }
  layout.set_communication_step(config.output_sample_time);
  layout.set_delay(config.controller ? config.controller->delay : ControllerConfig{}.delay);
  layout.set_actuator_lever_arm(config.model.parameters.actuator_lever_arm);
  // Samples k = 0 .. N, N = duration / T: the loop computes commands at
  // every recorded sample, the last one included.
  layout.set_steps(static_cast<std::uint64_t>(std::llround(config.duration / config.output_sample_time)) + 1);
  layout.set_bogies(bogies);
  return layout;
}

class VehicleSimulationJob final : public JobKind {
 public:
  std::string_view name() const override { return kSimulation; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    ValidatedVehicleSimulation(kSimulation, spec.vehicle_simulation(), limits);
    if (spec.vehicle_simulation().controller_endpoint() == v1::REMOTE) {
      throw FailedPrecondition(
          "vehicle_simulation.controller_endpoint REMOTE runs through the Cosimulate call, not Submit");
    }
  }

  // A Cosimulate job: REMOTE, with its session.
  void ValidateAttached(const v1::JobSpec& spec, const ServiceLimits& limits,
                        const JobAttachment* attachment) const override {
    if (!attachment) return Validate(spec, limits);
    if (!dynamic_cast<const CosimSession*>(attachment)) {
      throw FailedPrecondition("vehicle_simulation jobs take only a co-simulation peer");
    }
    const v1::VehicleSimulation& s = spec.vehicle_simulation();
    if (s.controller_endpoint() != v1::REMOTE) {
      throw InvalidArgument(
          "vehicle_simulation.controller_endpoint must be REMOTE for Cosimulate (BUILT_IN runs through SubmitJob)");
    }
    ValidatedVehicleSimulation(kSimulation, s, limits);
    RemoteTimeout(s);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits, JobContext& context) const override {
    const VehicleSimulationConfig config = ValidatedVehicleSimulation(kSimulation, spec.vehicle_simulation(), limits);
    VehicleSimulationResult result;
    context.WriteResultFile("timeseries.csv", [&](std::ostream& out) {
      TimeSeriesCsvWriter csv(out);
      RunControl control = context.control();
      control.on_series = [&](const TimeSeries& series, std::size_t total_rows) {
        csv.Append(series);
        context.control().on_series(series, total_rows);
      };
      result = Simulate(spec.vehicle_simulation(), config, control, context);
    });
    context.WriteResultFile("contact.csv", [&](std::ostream& out) { WriteTable(out, result.contact); });
    if (!result.force_psd.values.empty()) {
      context.WriteResultFile("force_psd.csv", [&](std::ostream& out) { WriteTable(out, result.force_psd); });
    }
    v1::Summary summary;
    auto& fields = *summary.mutable_vehicle_simulation()->mutable_fields();
    for (const auto& [key, value] : result.summary) {
      if (key == "stable") continue;
      fields[key] = StructNumber(value);
    }
    fields["stable"].set_bool_value(result.stable);
    fields["track_channels"].set_string_value(TrackChannelList(EffectiveTrackChannels(config)));
    fields["wall_time_s"] = StructNumber(result.wall_time_s);
    if (!result.failure.empty()) fields["failure"].set_string_value(result.failure);
    context.SetSummary(summary);
    context.Log(result.stable ? "info" : "warn",
                fmt::format("vehicle run {} in {:.2f} s ({} right-hand sides){}", result.stable ? "stable" : "NOT stable",
                            result.wall_time_s, result.rhs_evaluations,
                            result.failure.empty() ? "" : ": " + result.failure));
    if (!result.failure.empty()) throw NumericalError(result.failure);
    if (!result.complete) throw Cancelled();
  }

 private:
  // The built-in loop, or the loop through the Cosimulate peer.
  static VehicleSimulationResult Simulate(const v1::VehicleSimulation& s, const VehicleSimulationConfig& config,
                                          const RunControl& control, JobContext& context) {
    if (s.controller_endpoint() != v1::REMOTE) return RunVehicleSimulation(config, control);
    auto* session = dynamic_cast<CosimSession*>(context.attachment());
    if (!session) {
      // Only after a restart: the stream that brought the job is gone.
      throw FailedPrecondition("vehicle_simulation.controller_endpoint REMOTE: the Cosimulate stream is gone");
    }
    const std::chrono::duration<double> timeout(RemoteTimeout(s));
    session->Begin(Layout(config));
    const RunControl& job_control = context.control();
    RemoteController remote{[&](std::size_t k, double t, const Eigen::Vector4d& measured) {
      return session->Exchange(k, t, std::span<const double>(measured.data(), 4), timeout, job_control);
    }};
    return RunVehicleSimulation(config, control, &remote);
  }
};

class VehicleAnalysisJob final : public JobKind {
 public:
  std::string_view name() const override { return kAnalysis; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    ValidatedVehicleAnalysis(kAnalysis, spec.vehicle_analysis(), limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits, JobContext& context) const override {
    const VehicleAnalysisConfig config = ValidatedVehicleAnalysis(kAnalysis, spec.vehicle_analysis(), limits);
    const VehicleAnalysisResult r = AnalyseVehicle(config, context.control());
    context.WriteResultFile("contact_geometry.csv", [&](std::ostream& out) {
      out << "y,delta_r,r_left,r_right,contact_angle_left,contact_angle_right,roll\n";
      for (const GeometryRow& g : r.geometry) {
        out << fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", g.y, g.delta_r, g.r_left,
                           g.r_right, g.angle_left, g.angle_right, g.roll);
      }
    });
    context.WriteResultFile("conicity.csv", [&](std::ostream& out) {
      out << "amplitude,conicity,conicity_regression,conicity_secant\n";
      for (const ConicityRow& c : r.conicity) {
        auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string(); };
        out << fmt::format("{:.17g},{},{},{}\n", c.amplitude, cell(c.conicity), cell(c.regression), cell(c.secant));
      }
    });
    if (!r.eigenvalues.empty()) {
      context.WriteResultFile("eigenvalues.csv", [&](std::ostream& out) {
        out << "speed,real,imag,frequency_hz,damping_ratio,dominant\n";
        for (const VehicleMode& m : r.eigenvalues) {
          out << fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n", m.speed, m.real, m.imag,
                             m.frequency_hz, m.damping_ratio, m.dominant);
        }
      });
    }
    if (!r.bifurcation.empty()) {
      context.WriteResultFile("bifurcation.csv", [&](std::ostream& out) {
        out << "speed,amplitude,branch\n";
        for (const BifurcationRow& b : r.bifurcation) {
          out << fmt::format("{:.17g},{:.17g},{}\n", b.speed, b.amplitude, b.branch);
        }
      });
    }
    if (!r.ramp.empty()) {
      context.WriteResultFile("ramp_down.csv", [&](std::ostream& out) {
        out << "speed,amplitude\n";
        for (const auto& [v, a] : r.ramp) out << fmt::format("{:.17g},{:.17g}\n", v, a);
      });
    }
    v1::Summary summary;
    auto& fields = *summary.mutable_vehicle_analysis()->mutable_fields();
    auto optional = [&](const char* key, const std::optional<double>& v) { fields[key] = StructNumber(v ? *v : NAN); };
    optional("conicity_3mm", r.conicity_3mm);
    optional("critical_speed_linear", r.critical_speed_linear);
    optional("critical_speed_nonlinear", r.critical_speed_nonlinear);
    if (!r.critical_speed_note.empty()) fields["critical_speed_note"].set_string_value(r.critical_speed_note);
    context.SetSummary(summary);
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeVehicleSimulationJob() { return std::make_unique<VehicleSimulationJob>(); }
std::unique_ptr<JobKind> MakeVehicleAnalysisJob() { return std::make_unique<VehicleAnalysisJob>(); }

}  // namespace railstab::jobs
