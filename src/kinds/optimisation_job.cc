// The optimisation kind: PidOptimisation (src/optimise/) one generation per
// step. Each generation ends with one transaction holding its ParetoFront
// and Progress events and the checkpoint after it, so a restarted server
// continues from the last stored generation with the same events and the
// same final front as an uninterrupted run. A cancel keeps the last complete
// generation: pareto.csv, generations.csv and summary.json (complete: false)
// are written from it before the job ends CANCELLED.
#include <optional>

#include <fmt/format.h>

#include "adapter/result_csv.h"
#include "adapter/spec_conversion.h"
#include "adapter/summary_conversion.h"
#include "core/errors.h"
#include "kinds/job_kinds.h"
#include "optimise/pid_optimisation.h"

namespace railstab::jobs {
namespace {

constexpr std::string_view kOptimisation = "optimisation";

std::vector<v1::JobEvent> GenerationEvents(const GenerationReport& report, int generations) {
  std::vector<v1::JobEvent> events(2);
  *events[0].mutable_pareto_front() = ToProto(report);
  const double fraction = (report.generation + 1.0) / (generations + 1.0);
  v1::Progress* progress = events[1].mutable_progress();
  progress->set_fraction(fraction);
  progress->set_elapsed_s(report.elapsed_s);
  progress->set_eta_s(report.elapsed_s * (1 - fraction) / fraction);
  return events;
}

void WriteResults(const PidOptimisation& run, const OptimisationConfig& config,
                  JobContext& context) {
  const FinalReport result = run.Result();
  context.WriteResultFile("pareto.csv",
                          [&](std::ostream& out) { WriteParetoCsv(out, result.pareto); });
  context.WriteResultFile("generations.csv", [&](std::ostream& out) {
    WriteGenerationsCsv(out, result.generations);
  });
  if (result.validation) {
    context.WriteResultFile("validation.csv", [&](std::ostream& out) {
      WriteValidationCsv(out, result.validation->runs);
    });
  }
  v1::Summary summary;
  *summary.mutable_optimisation() =
      ToProto(result, config.objective_mode, run.generation(), run.Done());
  context.SetSummary(summary);
  context.Log("info", fmt::format("generation {} of {}: {} front points, hypervolume {:.6g}, {} "
                                  "evaluations; {} exact checks, {} screen fallbacks, {} "
                                  "screen errors caught",
                                  run.generation(), config.generations, result.pareto.size(),
                                  result.hypervolume, result.evaluations, result.exact_checks,
                                  result.screen_fallbacks, result.screen_errors_caught));
  if (result.has_least_violation) context.Log("warn", summary.optimisation().note());
  if (result.validation) {
    const ValidationReport& v = *result.validation;
    context.Log("info", fmt::format("selected design on {} validation seed(s): y_s {:.4g} +- "
                                    "{:.2g} mm (training {:.4g}), phi_s {:.4g} +- {:.2g} mrad "
                                    "(training {:.4g})",
                                    v.runs.size(), 1e3 * v.mean_y_s, 1e3 * v.std_y_s,
                                    1e3 * v.training_y_s, 1e3 * v.mean_phi_s,
                                    1e3 * v.std_phi_s, 1e3 * v.training_phi_s));
  }
}

class OptimisationJob final : public JobKind {
 public:
  explicit OptimisationJob(KindOptions options) : options_(std::move(options)) {}

  std::string_view name() const override { return kOptimisation; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    ValidatedOptimisation(kOptimisation, spec.optimisation(), limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits,
           JobContext& context) const override {
    const OptimisationConfig config =
        ValidatedOptimisation(kOptimisation, spec.optimisation(), limits);
    const OptimisationLimits run_limits = ToOptimisationLimits(limits);
    std::optional<PidOptimisation> run;
    if (const auto text = context.LoadCheckpoint()) {
      run.emplace(PidOptimisation::Resume(config, Checkpoint::Parse(*text), run_limits));
      context.Log("info", fmt::format("resumed from the checkpoint after generation {}",
                                      run->generation()));
    } else {
      run.emplace(config, run_limits);
      // Resumable from the start: a restart during generation 0 begins again.
      context.SaveCheckpoint(-1, run->Save().Serialise(), {});
    }
    std::shared_ptr<BatchEvaluation> batches;
    if (options_.fanout) {
      batches = options_.fanout(spec.optimisation());
      run->SetBatchEvaluation(batches);
    }
    auto log_fanout = [&] {
      if (batches) context.Log("info", batches->description());
    };
    try {
      while (!run->Done()) {
        const GenerationReport report = run->Step(context.control());
        context.SaveCheckpoint(report.generation, run->Save().Serialise(),
                               GenerationEvents(report, config.generations));
      }
    } catch (const Cancelled&) {
      log_fanout();
      if (run->generation() >= 0) WriteResults(*run, config, context);
      throw;
    }
    log_fanout();
    WriteResults(*run, config, context);
  }

 private:
  const KindOptions options_;
};

}  // namespace

std::unique_ptr<JobKind> MakeOptimisationJob(const KindOptions& options) {
  return std::make_unique<OptimisationJob>(options);
}

}  // namespace railstab::jobs
