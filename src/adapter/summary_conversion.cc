#include "adapter/summary_conversion.h"

#include <algorithm>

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
  }
  out.set_evaluations(r.evaluations);
  out.set_hypervolume(r.hypervolume);
  *out.mutable_reference_point() = ToProto(r.reference_point);
  out.set_elapsed_s(r.elapsed_s);
  out.set_exact_verified(r.exact_verified);
  return out;
}

}  // namespace railstab::jobs
