#include "output.h"

#include <google/protobuf/struct.pb.h>
#include <fmt/format.h>

#include "adapter/spec_json.h"
#include "optimise/optimisation_config.h"

namespace railstab::client {
namespace {

std::string Speed(const char* label, bool present, double speed) {
  if (!present) return fmt::format("{}: none in the range", label);
  return fmt::format("{}: {:.2f} m/s ({:.1f} km/h)", label, speed, speed * 3.6);
}

// The library words its rule in full (summary.json keeps that); on screen the
// known rule gets a short form and any other is shown as it is.
std::string ShortRule(const std::string& rule) {
  if (rule.find("utopia") != std::string::npos && rule.find("normalised") != std::string::npos) {
    return "nearest to utopia, objectives normalised by the front's range";
  }
  return rule;
}

std::string OptimisationSummary(const v1::Job& job, const std::filesystem::path& results) {
  const v1::OptimisationSummary& s = job.summary().optimisation();
  std::optional<int> requested;
  if (job.has_spec()) requested = RequestedGenerations(job.spec());
  if (!requested && s.complete()) requested = static_cast<int>(s.generations());
  std::string text = fmt::format(
      "optimisation ({}): {}{} generations{}, {} evaluations, Pareto front {} point{}\n"
      "hypervolume {:.4e} m rad, reference point y_s = {:.5g} m, phi_s = {:.5g} rad\n",
      s.objective_mode(), s.generations(), requested ? fmt::format("/{}", *requested) : "",
      s.complete() ? "" : " (stopped: results of the last complete generation)",
      s.evaluations(), s.pareto_points(), s.pareto_points() == 1 ? "" : "s", s.hypervolume(),
      s.reference_point().y_s(), s.reference_point().phi_s());
  if (s.has_selected()) {
    const v1::SelectedGains& g = s.selected();
    text += fmt::format(
        "selected: kp = {:.3f}, ki = {:.3f}, kd = {:.3f}; y_s = {:.4f} mm, phi_s = {:.4f} mrad\n"
        "  rule: {}\n",
        g.kp(), g.ki(), g.kd(), g.y_s() * 1e3, g.phi_s() * 1e3, ShortRule(g.rule()));
    if (g.kp_yaw() != g.kp() || g.ki_yaw() != g.ki() || g.kd_yaw() != g.kd()) {
      text += fmt::format("  yaw: kp = {:.3f}, ki = {:.3f}, kd = {:.3f}\n", g.kp_yaw(),
                          g.ki_yaw(), g.kd_yaw());
    }
    if (s.exact_verified()) {
      text += fmt::format(
          "  least damping ratio {:.4f} at {:.2f} Hz, spectral radius {:.7f}\n",
          g.least_damping_ratio(), g.least_damping_hz(), g.spectral_radius());
    }
    if (g.max_stroke() > 0) {
      text += fmt::format("  peak stroke {:.2f} mm, peak coil force {:.0f} N\n",
                          g.max_stroke() * 1e3, g.max_coil_force());
    }
  } else {
    text += fmt::format("selected: none ({})\n",
                        s.note().empty() ? "the front has no feasible point" : s.note());
  }
  if (s.has_validation()) {
    const v1::OptimisationValidation& v = s.validation();
    text += fmt::format(
        "validation on {} other seed(s): y_s = {:.4f} +- {:.4f} mm (training {:.4f}), "
        "phi_s = {:.4f} +- {:.4f} mrad (training {:.4f})\n",
        v.seeds(), v.mean_y_s() * 1e3, v.std_y_s() * 1e3, v.training_y_s() * 1e3,
        v.mean_phi_s() * 1e3, v.std_phi_s() * 1e3, v.training_phi_s() * 1e3);
  }
  text += fmt::format("stability of the front: {}\n",
                      s.exact_verified() ? "every point passed the exact eigenvalue check"
                                         : "Nyquist screen only (not exact-verified)");
  text += fmt::format("wall time {:.1f} s", s.wall_time_s());
  if (!job.result_files().empty()) {
    std::string names;
    for (const v1::ResultFile& file : job.result_files()) {
      names += (names.empty() ? "" : ", ") + file.name();
    }
    text += results.empty() ? fmt::format("\nresult files: {}", names)
                            : fmt::format("\nresult files in {}: {}", results.string(), names);
  }
  return text;
}

}  // namespace

std::optional<int> RequestedGenerations(const v1::JobSpec& spec) {
  if (!spec.has_optimisation()) return std::nullopt;
  const v1::Optimisation& o = spec.optimisation();
  return o.has_generations() ? o.generations() : OptimisationConfig{}.generations;
}

std::string GenerationLine(const v1::ParetoFront& front, std::optional<int> requested) {
  return fmt::format("generation {}{}, {} evaluations, front {}, hv {:.3e}, {:.1f} s",
                     front.generation(), requested ? fmt::format("/{}", *requested) : "",
                     front.evaluations(), front.points_size(), front.hypervolume(),
                     front.elapsed_s());
}

std::string HumanSummary(const v1::Job& job, const std::filesystem::path& results) {
  const v1::Summary& summary = job.summary();
  if (summary.has_linear_simulation()) {
    const auto& s = summary.linear_simulation();
    std::string text = fmt::format(
        "y_s = {:.4f} mm, phi_s = {:.4f} mrad, stable: {}\n"
        "actuator force rms {:.1f} N, peak {:.1f} N; stroke exceedances {}, coil-force "
        "exceedances {}; {} samples",
        s.y_s() * 1e3, s.phi_s() * 1e3, s.stable() ? "yes" : "NO", s.actuator_force_rms(),
        s.actuator_force_peak(), s.limits().stroke_exceedances(),
        s.limits().coil_force_exceedances(), s.samples());
    if (!s.stability().note().empty()) text += "\nstability: " + s.stability().note();
    return text;
  }
  if (summary.has_linear_analysis()) {
    const auto& a = summary.linear_analysis();
    return fmt::format("{}\n{}\nleast damping ratio (passive, at the analysis speed): {:.4f}",
                       Speed("critical speed passive", a.has_critical_speed_passive(),
                             a.critical_speed_passive()),
                       Speed("critical speed controlled", a.has_critical_speed_controlled(),
                             a.critical_speed_controlled()),
                       a.least_damping_passive());
  }
  if (summary.has_optimisation()) return OptimisationSummary(job, results);
  return {};
}

std::string OutcomeJson(const v1::Job& job) {
  // Assembled from protobuf-printed pieces so that the keys keep this order.
  const auto quoted = [](const std::string& text) {
    google::protobuf::Value value;
    value.set_string_value(text);
    return jobs::ToJson(value, false);
  };
  std::string out = "{\"job_id\":" + quoted(job.id()) + ",\"kind\":" + quoted(job.kind()) +
                    ",\"state\":" + quoted(v1::JobState_Name(job.state()));
  if (!job.message().empty()) out += ",\"message\":" + quoted(job.message());
  const auto* oneof = v1::Summary::descriptor()->FindOneofByName("kind");
  const auto* field = job.summary().GetReflection()->GetOneofFieldDescriptor(job.summary(), oneof);
  out += ",\"summary\":";
  out += field ? jobs::ToJson(job.summary().GetReflection()->GetMessage(job.summary(), field), false)
               : std::string("null");
  return out + "}";
}

std::string JobLine(const v1::Job& job) {
  return fmt::format("{}  {:<11}  {:<17}  {:>4.0f}%  {}", job.id(),
                     v1::JobState_Name(job.state()), job.kind(), job.progress() * 100,
                     job.name());
}

}  // namespace railstab::client
