// The two linear job kinds: a time-domain simulation and an analysis.
#include <fmt/format.h>

#include "adapter/result_csv.h"
#include "adapter/spec_conversion.h"
#include "adapter/summary_conversion.h"
#include "adapter/time_series_csv.h"
#include "analysis/linear_analysis.h"
#include "core/errors.h"
#include "kinds/job_kinds.h"
#include "solve/linear_simulation.h"

namespace railstab::jobs {
namespace {

constexpr std::string_view kSimulation = "linear_simulation";
constexpr std::string_view kAnalysis = "linear_analysis";

class LinearSimulationJob final : public JobKind {
 public:
  std::string_view name() const override { return kSimulation; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    ValidatedLinearSimulation(kSimulation, spec.linear_simulation(), limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits,
           JobContext& context) const override {
    const LinearSimulationConfig config =
        ValidatedLinearSimulation(kSimulation, spec.linear_simulation(), limits);
    SimulationLimits run_limits;
    run_limits.max_samples = limits.max_samples;
    // The CSV is written and the series streamed while the run goes, so a
    // cancelled run has its rows on disk the moment it stops.
    LinearSimulationResult result;
    context.WriteResultFile("timeseries.csv", [&](std::ostream& out) {
      TimeSeriesCsvWriter csv(out);
      RunControl control = context.control();
      control.on_series = [&](const TimeSeries& series, std::size_t total_rows) {
        csv.Append(series);
        context.control().on_series(series, total_rows);
      };
      result = SimulateLinear(config, /*keep_series=*/true, control, run_limits);
    });
    const StabilityReport& stability = result.summary.stability;
    context.Log(stability.stable ? "info" : "warn",
                fmt::format("closed loop {} (spectral radius {:.6f}, {} structural modes "
                            "excluded){}{}",
                            stability.stable ? "stable" : "UNSTABLE", stability.spectral_radius,
                            stability.structural_modes, stability.note.empty() ? "" : ": ",
                            stability.note));
    v1::Summary summary;
    *summary.mutable_linear_simulation() = ToProto(result.summary);
    context.SetSummary(summary);
    if (!result.complete) throw Cancelled();
  }
};

class LinearAnalysisJob final : public JobKind {
 public:
  std::string_view name() const override { return kAnalysis; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    ValidatedLinearAnalysis(kAnalysis, spec.linear_analysis(), limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits,
           JobContext& context) const override {
    const LinearAnalysisConfig config =
        ValidatedLinearAnalysis(kAnalysis, spec.linear_analysis(), limits);
    const LinearAnalysisResult result = AnalyseLinear(config, context.control());
    context.WriteResultFile("eigenvalues.csv", [&](std::ostream& out) {
      WriteEigenvaluesCsv(out, result.eigenvalues);
    });
    context.WriteResultFile("frequency_response.csv", [&](std::ostream& out) {
      WriteFrequencyResponseCsv(out, result.frequency_response);
    });
    v1::Summary summary;
    *summary.mutable_linear_analysis() = ToProto(result);
    context.SetSummary(summary);
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeLinearSimulationJob() {
  return std::make_unique<LinearSimulationJob>();
}

std::unique_ptr<JobKind> MakeLinearAnalysisJob() { return std::make_unique<LinearAnalysisJob>(); }

}  // namespace railstab::jobs
