#include "adapter/design_export.h"

#include <fmt/format.h>

#include "core/errors.h"

namespace railstab::jobs {

namespace {

v1::VehicleSimulation ToVehicle(const v1::Optimisation& o, const v1::SelectedGains& g) {
  const v1::LinearSimulation& c = o.case_();
  v1::VehicleSimulation v;
  v.set_preset("cheng_full");
  if (c.has_speed()) v.set_speed(c.speed());
  v.set_duration(9);
  v.set_settle_time(1);
  if (c.has_track()) {
    const v1::Track& t = c.track();
    v1::Track* out = v.mutable_track();
    if (t.has_spectrum()) out->set_spectrum(t.spectrum());
    if (t.has_seed()) out->set_seed(t.seed());
    if (t.has_min_wavelength()) out->set_min_wavelength(t.min_wavelength());
    if (t.has_max_wavelength()) out->set_max_wavelength(t.max_wavelength());
    if (t.has_amplitude_scale()) out->set_amplitude_scale(t.amplitude_scale());
    if (t.has_harmonics()) out->set_harmonics(t.harmonics());
  }
  const v1::Controller& k = c.controller();
  v1::VehicleController* out = v.mutable_controller();
  const bool separate = o.separate_gains();
  out->set_shared_gains(!separate);
  out->mutable_lateral()->set_kp(g.kp());
  out->mutable_lateral()->set_ki(g.ki());
  out->mutable_lateral()->set_kd(g.kd());
  if (separate) {
    out->mutable_yaw()->set_kp(g.kp_yaw());
    out->mutable_yaw()->set_ki(g.ki_yaw());
    out->mutable_yaw()->set_kd(g.kd_yaw());
  } else if (k.has_shared_gains() && !k.shared_gains()) {
    // The case's fixed yaw gains (the optimisation varied lateral only).
    out->set_shared_gains(false);
    *out->mutable_yaw() = k.yaw();
  }
  if (k.has_measurement_scale_y()) out->set_measurement_scale_y(k.measurement_scale_y());
  if (k.has_measurement_scale_psi()) out->set_measurement_scale_psi(k.measurement_scale_psi());
  if (k.has_derivative_filter_time()) out->set_derivative_filter_time(k.derivative_filter_time());
  out->set_delay(k.has_delay() ? k.delay() : 0.03);
  if (c.has_sample_time()) out->set_sample_time(c.sample_time());
  const v1::Actuator& a = c.actuator();
  v1::VehicleActuator* act = v.mutable_actuator();
  if (a.model() == v1::INERTIAL) {
    act->set_model(v1::VehicleActuator::INERTIAL);
    if (a.has_moving_mass()) act->set_moving_mass(a.moving_mass());
    if (a.has_natural_frequency_hz()) act->set_natural_frequency_hz(a.natural_frequency_hz());
    if (a.has_damping_ratio()) act->set_damping_ratio(a.damping_ratio());
    if (a.has_force_feedback_gain()) act->set_force_feedback_gain(a.force_feedback_gain());
    if (a.has_stroke_limit()) act->set_stroke_limit(a.stroke_limit());
    if (a.has_coil_force_limit()) act->set_coil_force_limit(a.coil_force_limit());
    if (a.has_inner_loop()) act->set_inner_loop(a.inner_loop());
    if (a.has_integral_gain()) act->set_integral_gain(a.integral_gain());
    if (a.has_phase_lag_gain()) act->set_phase_lag_gain(a.phase_lag_gain());
    if (a.has_phase_lag_omega1()) act->set_phase_lag_omega1(a.phase_lag_omega1());
  } else {
    act->set_model(v1::VehicleActuator::IDEAL_BODY_FRAME);
  }
  return v;
}

// The session in the paper's topology, from the vehicle spec of the design.
v1::HilSession ToHilSession(const v1::Optimisation& o, const v1::VehicleSimulation& v, std::string_view rig) {
  v1::HilSession h;
  h.set_rig(std::string(rig));
  h.set_plant(v1::HilSession::VEHICLE);
  h.set_preset(v.preset());
  if (v.has_speed()) h.set_speed(v.speed());
  *h.mutable_track() = v.track();
  h.set_duration(11);
  h.set_settle_time(2);
  h.set_ramp_in(2);
  h.set_ramp_out(2);
  v1::VehicleController k = v.controller();
  const double delay = k.has_delay() ? k.delay() : 0.03;
  k.clear_delay();
  k.clear_sample_time();
  if (!(k.has_derivative_filter_time() && k.derivative_filter_time() > 0)) k.set_location(v1::ADAPTER);
  *h.mutable_controller() = k;
  const double P = o.case_().has_sample_time() ? o.case_().sample_time() : 0.001;
  h.set_model_step(P);
  h.set_exchange_period(P);
  int adapter_channel = 0;
  for (const auto position : {v1::HilSession::Channel::B1_FRONT, v1::HilSession::Channel::B2_FRONT}) {
    auto* ch = h.add_channels();
    ch->set_position(position);
    ch->set_mode(v1::HilSession::Channel::HARDWARE);
    ch->set_adapter_channel(static_cast<std::uint32_t>(adapter_channel++));
    ch->set_inner_loop(v1::DIRECT);
    ch->set_gain(10);
  }
  for (const auto position : {v1::HilSession::Channel::B1_REAR, v1::HilSession::Channel::B2_REAR}) {
    auto* ch = h.add_channels();
    ch->set_position(position);
    ch->set_mode(v1::HilSession::Channel::IDEAL_DELAYED);
    ch->set_delay(delay);
  }
  return h;
}

}  // namespace

v1::JobSpec ExportDesign(const v1::Job& job, std::string_view as, std::string_view rig) {
  if (as != "vehicle_simulation" && as != "hil_session") {
    throw InvalidArgument(fmt::format("--as must be one of: {}; got \"{}\"", kExportKinds, as));
  }
  if (job.kind() != "optimisation" || !job.spec().has_optimisation()) {
    throw InvalidArgument(fmt::format(
        "job {} is a {} job: only an optimisation's selected design can be exported", job.id(),
        job.kind().empty() ? "unknown" : job.kind()));
  }
  if (job.state() != v1::SUCCEEDED) {
    throw InvalidArgument(fmt::format("job {} is {}, not SUCCEEDED: it has no final design",
                                      job.id(), v1::JobState_Name(job.state())));
  }
  const v1::OptimisationSummary& summary = job.summary().optimisation();
  if (!summary.has_selected()) {
    throw InvalidArgument(fmt::format(
        "job {} has no selected design (empty front{}{})", job.id(),
        summary.note().empty() ? "" : ": ", summary.note()));
  }
  const v1::SelectedGains& g = summary.selected();
  v1::JobSpec spec;
  const v1::VehicleSimulation vehicle = ToVehicle(job.spec().optimisation(), g);
  if (as == "hil_session") {
    if (rig.empty()) {
      throw InvalidArgument("--as hil_session needs --rig ID: a rig of the server's --hil-rigs (docs/hil.md, \"Rigs\")");
    }
    spec.set_name(fmt::format("HIL verification of {} on rig {}: kp {:.6g}, ki {:.6g}, kd {:.6g}", job.id(), rig,
                              g.kp(), g.ki(), g.kd()));
    *spec.mutable_hil_session() = ToHilSession(job.spec().optimisation(), vehicle, rig);
    return spec;
  }
  spec.set_name(fmt::format("verification of {} on the vehicle: kp {:.6g}, ki {:.6g}, kd {:.6g}",
                            job.id(), g.kp(), g.ki(), g.kd()));
  *spec.mutable_vehicle_simulation() = vehicle;
  return spec;
}

}  // namespace railstab::jobs
