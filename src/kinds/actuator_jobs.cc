// The actuator job kinds: the inertial actuator's force tracking under its
// three inner loops (docs/actuator.md) and the loop delay identification
// (docs/hil.md, "Delay identification").
#include <cmath>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>

#include <fmt/format.h>

#include "adapter/actuator_conversion.h"
#include "adapter/hil_conversion.h"
#include "adapter/json_text.h"
#include "adapter/time_series_csv.h"
#include "control/actuator_path.h"
#include "core/errors.h"
#include "core/validate.h"
#include "adapter/struct_value.h"
#include "kinds/job_kinds.h"
#include "kinds/rig_session.h"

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

// The session that measures the delay on a rig (docs/hil.md, "Delay
// identification on a rig"): open loop, no controller, the linear bogie as a
// plant that only receives the measured force, the command at B1_FRONT on
// the given adapter channel with 1 s raised-cosine ramps. An EMULATOR rig
// started with --lockstep runs LOCKSTEP.
v1::HilSession DelaySession(const v1::HilDelayIdentification& s, const DelayIdentificationJobConfig& c,
                            const v1::HilRigs& rigs) {
  v1::HilSession h;
  h.set_rig(c.rig);
  h.set_plant(v1::HilSession::LINEAR_BOGIE);
  h.mutable_bogie()->set_preset("paper");
  const double P = c.setup.sample_time;
  h.set_duration(std::max(P, (static_cast<double>(c.setup.Samples()) - 1) * P));
  h.set_model_step(P);
  h.set_exchange_period(P);
  h.set_ramp_in(1);
  h.set_ramp_out(1);
  for (const v1::HilRig& r : rigs.rigs()) {
    if (r.id() != c.rig || r.kind() != v1::HilRig::EMULATOR) continue;
    for (const std::string& a : r.emulator_args())
      if (a == "--lockstep") h.set_pace(v1::HilSession::LOCKSTEP);
  }
  auto* ch = h.add_channels();
  ch->set_position(v1::HilSession::Channel::B1_FRONT);
  ch->set_mode(v1::HilSession::Channel::HARDWARE);
  ch->set_adapter_channel(static_cast<std::uint32_t>(c.adapter_channel));
  if (s.has_overruns()) *h.mutable_overruns() = s.overruns();
  return h;
}

class DelayIdentificationJob final : public JobKind {
 public:
  explicit DelayIdentificationJob(const KindOptions& options) : options_(options) {}
  std::string_view name() const override { return kDelay; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    const auto& s = spec.hil_delay_identification();
    const DelayIdentificationJobConfig config = ValidatedDelayIdentification(kDelay, s, limits);
    if (!config.rig.empty()) CheckOnRig(s, config, limits);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits, JobContext& context) const override {
    DelayIdentificationJobConfig config = ValidatedDelayIdentification(kDelay, spec.hil_delay_identification(), limits);
    bool tripped = false;
    std::optional<RigSession> session;
    if (!config.rig.empty()) {
      CheckOnRig(spec.hil_delay_identification(), config, limits);
      const std::vector<double> command = hil::DelayCommand(config.setup);
      session.emplace(RunRigSession(kDelay, DelaySession(spec.hil_delay_identification(), config, options_.hil_rigs),
                                    limits, options_, context, &command, 0));
      const hil::SessionResult& r = session->result;
      if (r.stop != hil::StopKind::kEnd) {
        if (r.stop == hil::StopKind::kFault) throw std::runtime_error(r.reason);
        throw Cancelled();
      }
      // F_c as sent and F_t as it came back, cycle by cycle, over the full
      // cycles (the ramps included: the command's own 1 s fades).
      config.time.clear();
      config.command.clear();
      config.measured.clear();
      for (const hil::CycleRecord& rec : r.records) {
        if (rec.k >= r.full_cycles) break;
        config.time.push_back(rec.t);
        config.command.push_back(rec.position[0].f_c);
        config.measured.push_back(std::isfinite(rec.position[0].f_t) ? rec.position[0].f_t : 0.0);
      }
      if (config.command.size() < 16) throw std::runtime_error("the rig session recorded fewer than 16 cycles");
    } else if (config.generated) {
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
    f["generated"].set_bool_value(config.generated && !session);
    if (session) {
      const hil::SessionResult& r = session->result;
      f["rig"].set_string_value(config.rig);
      f["adapter_rig_id"].set_string_value(r.adapter_rig_id);
      f["adapter_emulator"].set_bool_value(r.adapter_emulated);
      f["cycles"] = StructNumber(static_cast<double>(r.cycles));
      f["rx_missed"] = StructNumber(static_cast<double>(r.counters.rx_missed));
      f["rx_lost"] = StructNumber(static_cast<double>(r.counters.rx_lost));
      f["overruns"] = StructNumber(static_cast<double>(r.counters.overruns));
      f["lateness_us_p99"] = StructNumber(r.lateness.QuantileUs(0.99));
      f["rt_policy"].set_string_value(r.realtime.rt_policy);
      f["pace"].set_string_value(session->config.pace == hil::Pace::kLockstep ? "LOCKSTEP" : "REAL_TIME");
    } else if (config.generated) {
      f["transport_delay_s"] = StructNumber(config.setup.transport_delay);
      f["stroke_tripped"].set_bool_value(tripped);
    }
    context.SetSummary(summary);
    if (r.disagree) {
      context.Log("warn", fmt::format("the methods disagree by {:.2f} ms (over 2 ms)", 1e3 * r.max_disagreement));
    }
  }

 private:
  // The derived session against the rig's profile, and the amplitude at
  // most half of the rig's force limit (the test signal stays linear).
  void CheckOnRig(const v1::HilDelayIdentification& s, const DelayIdentificationJobConfig& config,
                  const ServiceLimits& limits) const {
    const v1::HilSession session = DelaySession(s, config, options_.hil_rigs);
    HilSessionJobConfig checked = ValidatedHilSession(kDelay, session, limits);
    ApplyRig(kDelay, options_.hil_rigs, session, checked);
    const double half = 0.5 * checked.session.limits.force_max;
    if (config.setup.amplitude > half) {
      throw InvalidArgument(fmt::format("{} must be at most half the rig's force_max ({} N) on rig '{}', got {} N",
                                        JoinField(kDelay, "amplitude"), half, config.rig, config.setup.amplitude));
    }
  }

  KindOptions options_;
};

}  // namespace

std::unique_ptr<JobKind> MakeActuatorStudyJob() { return std::make_unique<ActuatorStudyJob>(); }
std::unique_ptr<JobKind> MakeDelayIdentificationJob(const KindOptions& options) {
  return std::make_unique<DelayIdentificationJob>(options);
}

}  // namespace railstab::jobs
