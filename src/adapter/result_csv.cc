#include "adapter/result_csv.h"

#include <iterator>

#include <fmt/format.h>

namespace railstab::jobs {
namespace {

void Put(std::ostream& out, const fmt::memory_buffer& buffer) {
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace

void WriteEigenvaluesCsv(std::ostream& out, const std::vector<EigenvalueRow>& rows) {
  out << "system,speed,real,imag,frequency_hz,damping_ratio,structural\n";
  fmt::memory_buffer line;
  for (const EigenvalueRow& r : rows) {
    line.clear();
    fmt::format_to(std::back_inserter(line), "{},{},{},{},{},{},{}\n", r.system, r.speed,
                   r.s.real(), r.s.imag(), r.frequency_hz, r.damping_ratio, r.structural ? 1 : 0);
    Put(out, line);
  }
}

void WriteFrequencyResponseCsv(std::ostream& out, const std::vector<FrequencyResponseRow>& rows) {
  out << "system,frequency_hz,output,magnitude,phase_deg\n";
  fmt::memory_buffer line;
  for (const FrequencyResponseRow& r : rows) {
    line.clear();
    fmt::format_to(std::back_inserter(line), "{},{},{},{},{}\n", r.system, r.frequency_hz,
                   r.output, r.magnitude(), r.phase_deg());
    Put(out, line);
  }
}

void WriteParetoCsv(std::ostream& out, const std::vector<ParetoPoint>& points) {
  out << "kp,ki,kd,y_s,phi_s,kp_yaw,ki_yaw,kd_yaw,least_damping_ratio,least_damping_hz,"
         "spectral_radius,max_stroke,max_coil_force\n";
  fmt::memory_buffer line;
  for (const ParetoPoint& p : points) {
    line.clear();
    fmt::format_to(std::back_inserter(line), "{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.kp,
                   p.ki, p.kd, p.y_s, p.phi_s, p.kp_yaw, p.ki_yaw, p.kd_yaw,
                   p.least_damping_ratio, p.least_damping_hz, p.spectral_radius, p.max_stroke,
                   p.max_coil_force);
    Put(out, line);
  }
}

void WriteValidationCsv(std::ostream& out, const std::vector<SeedRun>& runs) {
  out << "seed,y_s,phi_s,max_stroke,max_coil_force,actuator_force_rms\n";
  fmt::memory_buffer line;
  for (const SeedRun& r : runs) {
    line.clear();
    fmt::format_to(std::back_inserter(line), "{},{},{},{},{},{}\n", r.seed, r.y_s, r.phi_s,
                   r.max_stroke, r.max_coil_force, r.actuator_force_rms);
    Put(out, line);
  }
}

void WriteGenerationsCsv(std::ostream& out, const std::vector<GenerationRow>& rows) {
  out << "generation,evaluations,hypervolume,best_y_s,best_phi_s,elapsed_s\n";
  fmt::memory_buffer line;
  for (const GenerationRow& r : rows) {
    line.clear();
    fmt::format_to(std::back_inserter(line), "{},{},{},{},{},{}\n", r.generation, r.evaluations,
                   r.hypervolume, r.best_y_s, r.best_phi_s, r.elapsed_s);
    Put(out, line);
  }
}

}  // namespace railstab::jobs
