#include "adapter/vehicle_conversion.h"

#include <fmt/format.h>

#include "adapter/spec_conversion.h"
#include "core/errors.h"
#include "core/validate.h"

namespace railstab::jobs {
namespace {

#define RAILSTAB_TAKE(from, to, field) \
  if ((from).has_##field()) (to).field = (from).field()

std::string Field(std::string_view prefix, std::string_view name) { return JoinField(prefix, name); }

// Library messages name fields relative to the block; the spec's path goes
// in front.
template <class F>
auto Prefixed(std::string_view prefix, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ResourceExhausted& e) {
    throw ResourceExhausted(fmt::format("{}.{}", prefix, e.what()));
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(fmt::format("{}.{}", prefix, e.what()));
  }
}

template <class Spec>
VehicleModelConfig ConvertModel(std::string_view prefix, const Spec& s) {
  VehicleModelConfig m;
  m.preset = s.preset().empty() ? "cheng_full" : s.preset();
  m.parameters = VehicleParameters::FromPreset(Field(prefix, "preset"), m.preset);
  for (const auto& [name, value] : s.parameters()) {
    const PresetField<VehicleParameters>* field = nullptr;
    for (const auto& f : VehiclePresetFields()) {
      if (f.name == name) field = &f;
    }
    if (!field) {
      throw InvalidArgument(fmt::format("{}: unknown parameter \"{}\" (docs/vehicle.md lists them)",
                                        Field(prefix, "parameters"), name));
    }
    m.parameters.*field->member = value;
  }
  switch (s.dof()) {
    case v1::LATERAL: m.dof = VehicleDof::kLateral; break;
    case v1::FULL: m.dof = VehicleDof::kFull; break;
    case v1::BOGIE6: m.dof = VehicleDof::kBogie6; break;
    default: throw InvalidArgument(fmt::format("{} must be LATERAL, FULL or BOGIE6", Field(prefix, "dof")));
  }
  const v1::VehicleContact& c = s.contact();
  ContactConfig& cc = m.contact;
  if (!c.wheel_profile().empty()) cc.wheel_profile = c.wheel_profile();
  if (!c.rail_profile().empty()) cc.rail_profile = c.rail_profile();
  cc.wheel_profile_text = c.wheel_profile_csv();
  cc.rail_profile_text = c.rail_profile_csv();
  RAILSTAB_TAKE(c, cc, rail_inclination);
  RAILSTAB_TAKE(c, cc, back_to_back);
  RAILSTAB_TAKE(c, cc, gauge);
  RAILSTAB_TAKE(c, cc, friction);
  RAILSTAB_TAKE(c, cc, conicity);
  if (c.has_flange_contact()) cc.flange_contact = c.flange_contact();
  switch (c.creep_model()) {
    case v1::POLACH: cc.creep_model = CreepModel::kPolach; break;
    case v1::FASTSIM: cc.creep_model = CreepModel::kFastsim; break;
    case v1::LINEAR: cc.creep_model = CreepModel::kLinear; break;
    default: throw InvalidArgument(fmt::format("{} must be POLACH, FASTSIM or LINEAR", Field(prefix, "contact.creep_model")));
  }
  cc.track_rate = c.creep_track_rate() == v1::LS ? CreepTrackRate::kLinearModel : CreepTrackRate::kPhysical;
  // The cone is the linear limit: LINEAR creep unless asked otherwise.
  if (m.parameters.cone_conicity > 0 && c.creep_model() == v1::POLACH && !s.contact().has_friction()) {
    cc.creep_model = CreepModel::kLinear;
  }
  const v1::VehicleActuator& a = s.actuator();
  switch (a.model()) {
    case v1::VehicleActuator::IDEAL_BODY_FRAME: m.actuator = VehicleActuator::kIdealBodyFrame; break;
    case v1::VehicleActuator::IDEAL_INERTIAL: m.actuator = VehicleActuator::kIdealInertial; break;
    case v1::VehicleActuator::INERTIAL: m.actuator = VehicleActuator::kInertial; break;
    default: throw InvalidArgument(fmt::format("{} must be IDEAL_BODY_FRAME, IDEAL_INERTIAL or INERTIAL",
                                               Field(prefix, "actuator.model")));
  }
  // Fields 2-11 of VehicleActuator are Actuator's: one conversion serves.
  v1::Actuator inertial;
  inertial.ParseFromString(a.SerializeAsString());
  inertial.set_model(v1::INERTIAL);
  m.inertial = ConvertActuator(Field(prefix, "actuator"), inertial);
  if (s.has_bump_stops()) m.bump_stops = s.bump_stops();
  if (s.has_controller()) {
    m.measurement = s.controller().measurement() == v1::VehicleController::ABSOLUTE ? Measurement::kAbsolute
                                                                                   : Measurement::kRelativeToBody;
  }
  return m;
}

// Fields 1-7 of VehicleController are Controller's: one conversion serves.
ControllerConfig ConvertVehicleController(std::string_view prefix, const v1::VehicleController& c) {
  if (c.location() != v1::SIMULATOR) {
    throw InvalidArgument(fmt::format("{} ADAPTER is for hil_session only: here the server runs the PID",
                                      Field(prefix, "location")));
  }
  v1::Controller linear;
  linear.ParseFromString(c.SerializeAsString());
  return ConvertController(prefix, linear);
}

}  // namespace

VehicleSimulationConfig ValidatedVehicleSimulation(std::string_view prefix, const v1::VehicleSimulation& s,
                                                   const ServiceLimits& limits) {
  VehicleSimulationConfig config;
  config.model = ConvertModel(prefix, s);
  RAILSTAB_TAKE(s, config, speed);
  RAILSTAB_TAKE(s, config, duration);
  RAILSTAB_TAKE(s, config, output_sample_time);
  RAILSTAB_TAKE(s, config, settle_time);
  config.track = ConvertTrack(Field(prefix, "track"), s.track());
  config.channels.clear();
  for (int c : s.track().channels()) {
    switch (c) {
      case v1::ALIGNMENT: config.channels.push_back(TrackChannel::kAlignment); break;
      case v1::CROSS_LEVEL: config.channels.push_back(TrackChannel::kCrossLevel); break;
      case v1::VERTICAL: config.channels.push_back(TrackChannel::kVertical); break;
      case v1::GAUGE:
        throw InvalidArgument(fmt::format("{}: GAUGE cannot be applied with profile contact tables (a 1-D table "
                                          "cannot take +/- g/2 on the rails)", Field(prefix, "track.channels")));
      default: throw InvalidArgument(fmt::format("{}: unknown channel {}", Field(prefix, "track.channels"), c));
    }
  }
  if (s.has_controller()) {
    config.controller = ConvertVehicleController(Field(prefix, "controller"), s.controller());
    if (s.controller().has_sample_time() && std::abs(s.controller().sample_time() - config.output_sample_time) > 1e-12) {
      if (s.has_output_sample_time()) {
        throw InvalidArgument(fmt::format("{} ({} s) and {} ({} s) must be equal: the loop records every step",
                                          Field(prefix, "controller.sample_time"), s.controller().sample_time(),
                                          Field(prefix, "output_sample_time"), config.output_sample_time));
      }
      config.output_sample_time = s.controller().sample_time();
    }
  }
  if (s.controller_endpoint() == v1::REMOTE && !config.controller) {
    config.controller = ControllerConfig{};  // the delay and scales of the default block
  }
  config.integrator.kind = s.integrator() == v1::RK4 ? VehicleIntegratorKind::kRk4 : VehicleIntegratorKind::kCvode;
  if (s.has_fixed_step()) {
    RequireInRange(Field(prefix, "fixed_step"), s.fixed_step(), 1e-5, 1e-3);
    config.integrator.fixed_step = s.fixed_step();
  }
  if (s.has_relative_tolerance()) {
    RequireInRange(Field(prefix, "relative_tolerance"), s.relative_tolerance(), 1e-12, 1e-2);
    config.integrator.relative_tolerance = s.relative_tolerance();
  }
  if (config.track.distance.size() > limits.max_track_rows) {
    throw ResourceExhausted(fmt::format("{} has {} rows, the server takes at most {}", Field(prefix, "track"),
                                        config.track.distance.size(), limits.max_track_rows));
  }
  Prefixed(prefix, [&] {
    config.Validate();
    return 0;
  });
  if (config.duration > limits.max_duration) {
    throw ResourceExhausted(fmt::format("{} is {} s, the server's limit is {} s", Field(prefix, "duration"),
                                        config.duration, limits.max_duration));
  }
  const double samples = config.duration / config.output_sample_time + 1;
  if (samples > static_cast<double>(limits.max_samples)) {
    throw ResourceExhausted(fmt::format("{} / {} gives {:.0f} samples, the server's limit is {}",
                                        Field(prefix, "duration"), Field(prefix, "output_sample_time"), samples,
                                        limits.max_samples));
  }
  // Build the model and the track once: profiles, set-up and track coverage
  // are checked before the job is accepted.
  Prefixed(prefix, [&] {
    VehicleModel model(config.model, config.speed);
    BuildVehicleTrack(config, model);
    return 0;
  });
  return config;
}

VehicleAnalysisConfig ValidatedVehicleAnalysis(std::string_view prefix, const v1::VehicleAnalysis& a,
                                               const ServiceLimits& limits) {
  VehicleAnalysisConfig config;
  config.model = ConvertModel(prefix, a);
  if (a.has_controller()) config.controller = ConvertVehicleController(Field(prefix, "controller"), a.controller());
  if (a.has_contact_geometry()) {
    auto& g = a.contact_geometry();
    VehicleAnalysisConfig::Geometry geometry;
    RAILSTAB_TAKE(g, geometry, y_min);
    RAILSTAB_TAKE(g, geometry, y_max);
    RAILSTAB_TAKE(g, geometry, y_step);
    config.geometry = geometry;
  }
  if (a.conicity_amplitudes_size() > 0) {
    config.conicity_amplitudes.assign(a.conicity_amplitudes().begin(), a.conicity_amplitudes().end());
  }
  if (a.has_eigen()) {
    VehicleAnalysisConfig::Eigen e;
    RAILSTAB_TAKE(a.eigen(), e, speed_min);
    RAILSTAB_TAKE(a.eigen(), e, speed_max);
    RAILSTAB_TAKE(a.eigen(), e, speed_step);
    config.eigen = e;
  }
  if (a.has_critical_speed()) {
    const auto& c = a.critical_speed();
    VehicleAnalysisConfig::CriticalSpeed cs;
    cs.bifurcation = c.method() == v1::VehicleAnalysis::CriticalSpeed::BIFURCATION;
    RAILSTAB_TAKE(c, cs, speed_start);
    RAILSTAB_TAKE(c, cs, deceleration);
    RAILSTAB_TAKE(c, cs, speed_min);
    RAILSTAB_TAKE(c, cs, speed_step);
    RAILSTAB_TAKE(c, cs, dwell);
    RAILSTAB_TAKE(c, cs, controlled);
    config.critical_speed = cs;
  }
  Prefixed(prefix, [&] {
    config.Validate(limits.max_speed_points);
    VehicleModel model(config.model, 100);
    return 0;
  });
  return config;
}

}  // namespace railstab::jobs
