#include "output.h"

#include <google/protobuf/struct.pb.h>
#include <fmt/format.h>

#include "jobs/spec_json.h"

namespace railstab::client {
namespace {

std::string Speed(const char* label, bool present, double speed) {
  if (!present) return fmt::format("{}: none in the range", label);
  return fmt::format("{}: {:.2f} m/s ({:.1f} km/h)", label, speed, speed * 3.6);
}

}  // namespace

std::string HumanSummary(const v1::Job& job) {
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
