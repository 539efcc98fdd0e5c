// The actuator job kinds: the inertial actuator's force tracking under its
// three inner loops (docs/actuator.md) and the loop delay identification
// (docs/hil.md, "Delay identification").
#include <cmath>
#include <numbers>
#include <ostream>
#include <string>

#include <fmt/format.h>

#include "adapter/actuator_conversion.h"
#include "adapter/json_text.h"
#include "adapter/time_series_csv.h"
#include "control/actuator_path.h"
#include "core/errors.h"
#include "adapter/struct_value.h"
#include "kinds/job_kinds.h"

namespace railstab::jobs {
namespace {

constexpr std::string_view kStudy = "actuator_study";
constexpr std::string_view kDelay = "hil_delay_identification";


std::string Cell(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string(); }

double PhaseDegrees(std::complex<double> h) { return std::arg(h) * 180 / std::numbers::pi; }

TimeSeries StudySeries(const ActuatorStudyResult& r) {
  TimeSeries series;
  series.columns = {"t", "F_c"};
  series.values = {r.time, r.f_c};
  for (const StrategyRun& run : r.runs) {
    const std::string name(StrategyName(run.loop));
    series.columns.insert(series.columns.end(), {"F_t_" + name, "z_" + name, "F_a_" + name});
    series.values.insert(series.values.end(), {run.f_t, run.z, run.f_a});
  }
  return series;
}

void WriteResponse(std::ostream& out, const ActuatorStudyConfig& c, const ActuatorStudyResult& r) {
  out << "frequency_hz";
  for (InnerLoop loop : c.strategies) out << ",magnitude_" << StrategyName(loop) << ",phase_deg_" << StrategyName(loop);
  out << "\n";
  for (const ResponsePoint& p : r.frequency_response) {
    out << Cell(p.frequency_hz);
    for (std::complex<double> h : p.response) out << "," << Cell(std::abs(h)) << "," << Cell(PhaseDegrees(h));
    out << "\n";
  }
}

// The time-domain fit beside the state-space response at the same
// frequency, so that the file shows the two agree.
void WriteTracking(std::ostream& out, const ActuatorStudyConfig& c, const ActuatorStudyResult& r) {
  out << "strategy,frequency_hz,rms_error,amplitude_ratio,phase_lag_deg,model_amplitude_ratio,model_phase_lag_deg\n";
  for (const TrackingRow& row : r.tracking) {
    const ActuatorPath path = MakeActuatorPath(StrategyActuator(c.actuator, row.loop), 1);
    const std::complex<double> h = BlockedForceResponse(path, {0.0, 2 * std::numbers::pi * row.frequency_hz});
    out << StrategyName(row.loop) << "," << Cell(row.frequency_hz) << "," << Cell(row.rms_error) << ","
        << Cell(row.amplitude_ratio) << "," << Cell(row.phase_lag_deg) << "," << Cell(std::abs(h)) << ","
        << Cell(-PhaseDegrees(h)) << "\n";
  }
}

void StudySummary(v1::Summary& summary, const ActuatorStudyResult& r) {
  auto& f = *summary.mutable_actuator_study()->mutable_fields();
  const StrategyRun* best = nullptr;
  for (const StrategyRun& run : r.runs) {
    const std::string s(StrategyName(run.loop));
    f["force_tracking_error_rms_" + s] = StructNumber(run.rms_error);
    f["force_tracking_error_rms_aligned_" + s] = StructNumber(run.rms_error_aligned);
    f["force_tracking_lag_s_" + s] = StructNumber(run.aligned_lag);
    f["actuator_force_rms_" + s] = StructNumber(run.rms_force);
    f["actuator_force_peak_" + s] = StructNumber(run.peak_force);
    f["max_stroke_" + s] = StructNumber(run.max_stroke);
    f["max_coil_force_" + s] = StructNumber(run.max_coil_force);
    f["stroke_limit_exceedances_" + s] = StructNumber(static_cast<double>(run.stroke_exceedances));
    f["coil_limit_exceedances_" + s] = StructNumber(static_cast<double>(run.coil_exceedances));
    if (best == nullptr || run.rms_error < best->rms_error) best = &run;
  }
  if (best != nullptr) f["best_strategy"].set_string_value(std::string(StrategyName(best->loop)));
  // The study is of the linear block: limits are counted, not applied.
  f["limits_enforced"].set_bool_value(false);
}

class ActuatorStudyJob final : public JobKind {
 public:
  std::string_view name() const override { return kStudy; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    ValidatedActuatorStudy(kStudy, spec.actuator_study(), limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits, JobContext& context) const override {
    const ActuatorStudyConfig config = ValidatedActuatorStudy(kStudy, spec.actuator_study(), limits);
    const ActuatorStudyResult result = RunActuatorStudy(config, context.control());
    const TimeSeries series = StudySeries(result);
    context.StreamTimeSeries(series, series.rows());
    context.WriteResultFile("timeseries.csv", [&](std::ostream& out) { TimeSeriesCsvWriter(out).Append(series); });
    context.WriteResultFile("frequency_response.csv", [&](std::ostream& out) { WriteResponse(out, config, result); });
    if (!result.tracking.empty()) {
      context.WriteResultFile("tracking.csv", [&](std::ostream& out) { WriteTracking(out, config, result); });
    }
    v1::Summary summary;
    StudySummary(summary, result);
    context.SetSummary(summary);
    for (const StrategyRun& run : result.runs) {
      if (run.stroke_exceedances > 0 || run.coil_exceedances > 0) {
        context.Log("warn", fmt::format("{}: {} samples beyond the stroke limit, {} beyond the coil limit "
                                        "(reported, not enforced)",
                                        StrategyName(run.loop), run.stroke_exceedances, run.coil_exceedances));
      }
    }
  }
};

void WriteEstimate(std::ostream& out, std::string_view name, const DelayEstimate& e, bool last) {
  out << fmt::format("  \"{}\": {{\"value_s\": {}, \"ci95_s\": [{}, {}], \"used\": {}, \"frequencies_hz\": [", name,
                     JsonNumber(e.delay), JsonNumber(e.ci_low), JsonNumber(e.ci_high), e.used);
  for (std::size_t i = 0; i < e.frequencies_hz.size(); ++i) out << (i ? ", " : "") << JsonNumber(e.frequencies_hz[i]);
  out << "], \"delays_s\": [";
  for (std::size_t i = 0; i < e.delays.size(); ++i) out << (i ? ", " : "") << JsonNumber(e.delays[i]);
  out << "]}" << (last ? "\n" : ",\n");
}

void WriteDelayJson(std::ostream& out, const DelayIdentificationResult& r) {
  out << "{\n";
  WriteEstimate(out, "peak_interval", r.peak, false);
  WriteEstimate(out, "cross_correlation", r.xcorr, false);
  WriteEstimate(out, "frf_phase", r.frf, false);
  WriteEstimate(out, "frf_group_delay", r.group_delay, false);
  out << fmt::format("  \"cross_correlation_peak\": {},\n  \"max_disagreement_s\": {},\n  \"methods_disagree\": {}\n}}\n",
                     JsonNumber(r.xcorr_peak), JsonNumber(r.max_disagreement), r.disagree ? "true" : "false");
}

void PutEstimate(google::protobuf::Map<std::string, google::protobuf::Value>& f, const std::string& name,
                 const DelayEstimate& e) {
  f["delay_" + name + "_s"] = StructNumber(e.delay);
  f["delay_" + name + "_ci_low_s"] = StructNumber(e.ci_low);
  f["delay_" + name + "_ci_high_s"] = StructNumber(e.ci_high);
}

class DelayIdentificationJob final : public JobKind {
 public:
  std::string_view name() const override { return kDelay; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    ValidatedDelayIdentification(kDelay, spec.hil_delay_identification(), limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits, JobContext& context) const override {
    DelayIdentificationJobConfig config = ValidatedDelayIdentification(kDelay, spec.hil_delay_identification(), limits);
    bool tripped = false;
    if (config.generated) {
      hil::DelayRecord record = hil::GenerateDelayRecord(config.setup);
      config.time = std::move(record.time);
      config.command = std::move(record.command);
      config.measured = std::move(record.measured);
      tripped = record.stroke_tripped;
      if (tripped) context.Log("warn", "the emulated actuator hit its end stop: the record is not linear");
    }
    const DelayIdentificationResult r = IdentifyDelay(config.command, config.measured, config.identify, context.control());
    context.WriteResultFile("delay_raw.csv", [&](std::ostream& out) {
      out << "t,command,measured\n";
      for (std::size_t k = 0; k < config.time.size(); ++k) {
        out << Cell(config.time[k]) << "," << Cell(config.command[k]) << "," << Cell(config.measured[k]) << "\n";
      }
    });
    context.WriteResultFile("delay.json", [&](std::ostream& out) { WriteDelayJson(out, r); });
    v1::Summary summary;
    auto& f = *summary.mutable_hil_delay_identification()->mutable_fields();
    // The paper's 30 ms is a peak interval, so that is the delay a session takes.
    f["identified_delay_s"] = StructNumber(r.peak.delay);
    PutEstimate(f, "peak", r.peak);
    PutEstimate(f, "xcorr", r.xcorr);
    PutEstimate(f, "frf", r.frf);
    PutEstimate(f, "group", r.group_delay);
    f["cross_correlation_peak"] = StructNumber(r.xcorr_peak);
    f["max_disagreement_s"] = StructNumber(r.max_disagreement);
    f["methods_disagree"].set_bool_value(r.disagree);
    f["generated"].set_bool_value(config.generated);
    if (config.generated) {
      f["transport_delay_s"] = StructNumber(config.setup.transport_delay);
      f["stroke_tripped"].set_bool_value(tripped);
    }
    context.SetSummary(summary);
    if (r.disagree) {
      context.Log("warn", fmt::format("the methods disagree by {:.2f} ms (over 2 ms)", 1e3 * r.max_disagreement));
    }
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeActuatorStudyJob() { return std::make_unique<ActuatorStudyJob>(); }
std::unique_ptr<JobKind> MakeDelayIdentificationJob() { return std::make_unique<DelayIdentificationJob>(); }

}  // namespace railstab::jobs
