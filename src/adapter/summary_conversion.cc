#include "adapter/summary_conversion.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace railstab::jobs {

namespace {

// Sets the field named like the channel, through the descriptor so that the
// channel names live in one place (the simulation's columns).
void SetChannelFigure(v1::ChannelFigures& figures, const std::string& channel, double value) {
  const auto* field = figures.GetDescriptor()->FindFieldByName(channel);
  if (field == nullptr) return;
  figures.GetReflection()->SetDouble(&figures, field, value);
}

}  // namespace

v1::LinearSimulationSummary ToProto(const LinearSimulationSummary& s) {
  v1::LinearSimulationSummary out;
  out.set_y_s(s.y_s);
  out.set_phi_s(s.phi_s);
  out.set_stable(s.stability.stable);
  for (const ChannelStats& c : s.channels) {
    v1::ChannelStats* channel = out.add_channels();
    channel->set_name(c.name);
    channel->set_unit(c.unit);
    channel->set_rms(c.rms);
    channel->set_max_abs(c.max_abs);
    SetChannelFigure(*out.mutable_rms(), c.name, c.rms);
    SetChannelFigure(*out.mutable_max_abs(), c.name, c.max_abs);
  }
  out.set_actuator_force_rms(s.actuator_force_rms);
  out.set_actuator_force_peak(s.actuator_force_peak);
  v1::LimitReport* limits = out.mutable_limits();
  limits->set_stroke_exceedances(static_cast<uint32_t>(s.limits.stroke_exceedances));
  limits->set_max_stroke(s.limits.max_stroke);
  limits->set_coil_force_exceedances(static_cast<uint32_t>(s.limits.coil_force_exceedances));
  limits->set_max_coil_force(s.limits.max_coil_force);
  v1::StabilityReport* stability = out.mutable_stability();
  stability->set_stable(s.stability.stable);
  stability->set_spectral_radius(s.stability.spectral_radius);
  stability->set_structural_modes(s.stability.structural_modes);
  stability->set_note(s.stability.note);
  out.set_samples(static_cast<uint32_t>(s.samples));
  return out;
}

v1::LinearAnalysisSummary ToProto(const LinearAnalysisResult& r) {
  v1::LinearAnalysisSummary out;
  if (r.critical_speed_passive) out.set_critical_speed_passive(*r.critical_speed_passive);
  if (r.critical_speed_controlled) {
    out.set_critical_speed_controlled(*r.critical_speed_controlled);
  }
  out.set_least_damping_passive(r.least_damping_passive);
  out.set_eigenvalue_rows(static_cast<uint32_t>(r.eigenvalues.size()));
  out.set_frequency_response_rows(static_cast<uint32_t>(r.frequency_response.size()));
  return out;
}

namespace {

v1::ObjectivePoint ToProto(const std::array<double, 2>& point) {
  v1::ObjectivePoint out;
  out.set_y_s(point[0]);
  out.set_phi_s(point[1]);
  return out;
}

}  // namespace

v1::OptimisationSummary ToProto(const FinalReport& r, ObjectiveMode mode, int generations,
                                bool complete) {
  v1::OptimisationSummary out;
  if (r.has_selected) {
    v1::SelectedGains* selected = out.mutable_selected();
    selected->set_kp(r.selected.kp);
    selected->set_ki(r.selected.ki);
    selected->set_kd(r.selected.kd);
    selected->set_y_s(r.selected.y_s);
    selected->set_phi_s(r.selected.phi_s);
    selected->set_rule(r.selection_rule);
    selected->set_kp_yaw(r.selected.kp_yaw);
    selected->set_ki_yaw(r.selected.ki_yaw);
    selected->set_kd_yaw(r.selected.kd_yaw);
    selected->set_least_damping_ratio(r.selected.least_damping_ratio);
    selected->set_least_damping_hz(r.selected.least_damping_hz);
    selected->set_spectral_radius(r.selected.spectral_radius);
    selected->set_max_stroke(r.selected.max_stroke);
    selected->set_max_coil_force(r.selected.max_coil_force);
  }
  if (r.validation) {
    const ValidationReport& v = *r.validation;
    v1::OptimisationValidation* p = out.mutable_validation();
    p->set_seeds(static_cast<uint32_t>(v.runs.size()));
    p->set_mean_y_s(v.mean_y_s);
    p->set_std_y_s(v.std_y_s);
    p->set_min_y_s(v.min_y_s);
    p->set_max_y_s(v.max_y_s);
    p->set_mean_phi_s(v.mean_phi_s);
    p->set_std_phi_s(v.std_phi_s);
    p->set_min_phi_s(v.min_phi_s);
    p->set_max_phi_s(v.max_phi_s);
    p->set_training_y_s(v.training_y_s);
    p->set_training_phi_s(v.training_phi_s);
  }
  if (r.has_least_violation) {
    const ParetoPoint& q = r.least_violation_point;
    v1::LeastViolation* p = out.mutable_least_violation();
    p->set_violation(r.least_violation);
    p->set_kp(q.kp);
    p->set_ki(q.ki);
    p->set_kd(q.kd);
    p->set_kp_yaw(q.kp_yaw);
    p->set_ki_yaw(q.ki_yaw);
    p->set_kd_yaw(q.kd_yaw);
    p->set_unstable_poles(static_cast<uint32_t>(r.least_violation_unstable_poles));
    p->set_margin_roots(static_cast<uint32_t>(r.least_violation_margin_roots));
    p->set_least_damping_ratio(q.least_damping_ratio);
    p->set_least_damping_hz(q.least_damping_hz);
    p->set_spectral_radius(q.spectral_radius);
    out.set_note(fmt::format(
        "no candidate met the constraints; the least violation found was {:.6g} ({} unstable "
        "root(s), {} root(s) outside the margin region; least damping ratio {:.4g} at {:.3g} "
        "Hz, spectral radius {:.9f})",
        r.least_violation, r.least_violation_unstable_poles, r.least_violation_margin_roots,
        q.least_damping_ratio, q.least_damping_hz, q.spectral_radius));
  }
  out.set_evaluations(static_cast<uint32_t>(r.evaluations));  // <= ServiceLimits::max_evaluations
  out.set_hypervolume(r.hypervolume);
  *out.mutable_reference_point() = ToProto(r.reference_point);
  out.set_wall_time_s(r.wall_time_s);
  out.set_generations(static_cast<uint32_t>(std::max(generations, 0)));
  out.set_complete(complete);
  out.set_pareto_points(static_cast<uint32_t>(r.pareto.size()));
  out.set_objective_mode(std::string(ObjectiveModeName(mode)));
  out.set_exact_verified(r.exact_verified);
  return out;
}

v1::ParetoFront ToProto(const GenerationReport& r) {
  v1::ParetoFront out;
  out.set_generation(static_cast<uint32_t>(r.generation));
  for (const ParetoPoint& p : r.front) {
    v1::ParetoFront::Point* point = out.add_points();
    point->set_kp(p.kp);
    point->set_ki(p.ki);
    point->set_kd(p.kd);
    point->set_y_s(p.y_s);
    point->set_phi_s(p.phi_s);
    point->set_kp_yaw(p.kp_yaw);
    point->set_ki_yaw(p.ki_yaw);
    point->set_kd_yaw(p.kd_yaw);
    if (!std::isnan(p.least_damping_ratio)) {
      point->set_least_damping_ratio(p.least_damping_ratio);
      point->set_least_damping_hz(p.least_damping_hz);
    }
  }
  out.set_evaluations(r.evaluations);
  out.set_hypervolume(r.hypervolume);
  *out.mutable_reference_point() = ToProto(r.reference_point);
  out.set_elapsed_s(r.elapsed_s);
  out.set_exact_verified(r.exact_verified);
  return out;
}

}  // namespace railstab::jobs
