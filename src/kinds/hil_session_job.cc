// The hil_session job kind (docs/hil.md, "Sessions"): the rig from the
// server's profiles (one session per rig), an EMULATOR rig's emulator
// spawned on loopback, the session run (hil/session/), and its result files
// and events.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>

#include "adapter/hil_conversion.h"
#include "adapter/json_text.h"
#include "adapter/struct_value.h"
#include "adapter/time_series_csv.h"
#include "core/errors.h"
#include "core/read_file.h"
#include "hil/session/hil_session.h"
#include "kinds/job_kinds.h"
#include "kinds/rig_session.h"
#include "runner/job_errors.h"

namespace railstab::jobs {
namespace {

constexpr std::string_view kKind = "hil_session";

// One session per rig, process-wide.
class RigLocks {
 public:
  static RigLocks& Instance() {
    static RigLocks locks;
    return locks;
  }
  void Acquire(const std::string& rig, const std::string& job) {
    std::lock_guard lock(mutex_);
    if (auto it = owner_.find(rig); it != owner_.end()) {
      throw FailedPrecondition(fmt::format("rig '{}' is in use by job {}", rig, it->second));
    }
    owner_[rig] = job;
    spdlog::info("job {}: rig '{}' acquired", job, rig);
  }
  void Release(const std::string& rig) {
    std::lock_guard lock(mutex_);
    owner_.erase(rig);
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::string> owner_;
};

struct RigLease {
  std::string rig;
  ~RigLease() {
    if (!rig.empty()) RigLocks::Instance().Release(rig);
  }
};

std::filesystem::path FindEmulator(const std::string& configured) {
  if (!configured.empty()) return configured;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const char* name = "railstab-actuator-emulator";
  if (!ec) {
    for (const auto& dir : {self.parent_path(), self.parent_path().parent_path() / "emulator"}) {
      if (std::filesystem::exists(dir / name)) return dir / name;
    }
  }
  return name;  // from PATH
}

// railstab-actuator-emulator spawned for an EMULATOR rig: loopback, a
// port file, its log in the job's folder. It dies with the server.
class EmulatorProcess {
 public:
  EmulatorProcess(const std::filesystem::path& binary, std::vector<std::string> args,
                  const std::filesystem::path& folder) {
    const auto port_file = folder / "emulator.port";
    const auto log = folder / "emulator.log";
    std::filesystem::remove(port_file);
    std::vector<std::string> argv = {binary.string(), "--listen", "127.0.0.1:0", "--port-file", port_file.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> raw;
    for (auto& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("cannot start the emulator: fork failed");
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(127);
      if (log_fd >= 0) {
        dup2(log_fd, STDOUT_FILENO);
        dup2(log_fd, STDERR_FILENO);
      }
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      execv(raw[0], raw.data());
      execvp(raw[0], raw.data());
      _exit(127);
    }
    if (log_fd >= 0) close(log_fd);
    // The emulator writes its port once it is bound.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw FailedPrecondition(fmt::format("the emulator {} exited before listening (status {}); see emulator.log",
                                             binary.string(), status));
      }
      std::ifstream in(port_file);
      if (in >> port_ && port_ > 0) return;
      port_ = 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    Stop();
    throw FailedPrecondition(fmt::format("the emulator {} did not listen within 10 s; see emulator.log",
                                         binary.string()));
  }
  ~EmulatorProcess() { Stop(); }
  int port() const { return port_; }
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 200; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

// The identified delay of a finished hil_delay_identification job, from
// its delay.json (the peak-interval estimate, the paper's measure).
double DelayFromJob(const std::filesystem::path& own_folder, const std::string& job, const std::string& field) {
  const auto path = own_folder.parent_path() / job / "delay.json";
  const auto text = ReadFileBytes(path);
  if (!text) {
    throw FailedPrecondition(fmt::format("{}: job {} has no delay.json (is it a finished hil_delay_identification?)",
                                         field, job));
  }
  google::protobuf::Struct s;
  if (!google::protobuf::util::JsonStringToMessage(*text, &s).ok()) {
    throw FailedPrecondition(fmt::format("{}: job {}'s delay.json cannot be read", field, job));
  }
  const auto& f = s.fields();
  auto it = f.find("peak_interval");
  if (it == f.end() || !it->second.has_struct_value()) {
    throw FailedPrecondition(fmt::format("{}: job {}'s delay.json has no peak_interval", field, job));
  }
  const auto& pf = it->second.struct_value().fields();
  auto v = pf.find("value_s");
  if (v == pf.end() || !v->second.has_number_value()) {
    throw FailedPrecondition(fmt::format("{}: job {} found no delay (peak_interval is null)", field, job));
  }
  return v->second.number_value();
}

TimeSeries SessionSeries(const hil::SessionConfig& c, const std::vector<hil::CycleRecord>& records) {
  TimeSeries s;
  const bool vehicle = c.plant == hil::SessionPlant::kVehicle;
  std::vector<std::function<double(const hil::CycleRecord&)>> get;
  auto add = [&](std::string name, std::function<double(const hil::CycleRecord&)> f) {
    s.columns.push_back(std::move(name));
    get.push_back(std::move(f));
  };
  add("t", [](const hil::CycleRecord& r) { return r.t; });
  add("state", [](const hil::CycleRecord& r) { return r.state; });
  add("excitation", [](const hil::CycleRecord& r) { return r.excitation; });
  add("y_b1", [](const hil::CycleRecord& r) { return r.y_b1; });
  add("psi_b1", [](const hil::CycleRecord& r) { return r.psi_b1; });
  if (vehicle) {
    add("y_b2", [](const hil::CycleRecord& r) { return r.y_b2; });
    add("psi_b2", [](const hil::CycleRecord& r) { return r.psi_b2; });
    add("floor_acc_front", [](const hil::CycleRecord& r) { return r.carbody_acc; });
    add("floor_acc_rear", [](const hil::CycleRecord& r) { return r.carbody_acc_rear; });
  }
  for (int p = 0; p < hil::kPositions; ++p) {
    if (c.channels[p].mode == hil::ChannelMode::kOff) continue;
    const std::string n = hil::PositionName(p);
    add("F_c_" + n, [p](const hil::CycleRecord& r) { return r.position[p].f_c; });
    add("F_applied_" + n, [p](const hil::CycleRecord& r) { return r.position[p].f_applied; });
    if (c.channels[p].mode == hil::ChannelMode::kHardware || c.channels[p].mode == hil::ChannelMode::kEmulated) {
      add("F_t_" + n, [p](const hil::CycleRecord& r) { return r.position[p].f_t; });
      add("z_" + n, [p](const hil::CycleRecord& r) { return r.position[p].z; });
    }
  }
  if (c.uses_link()) {
    add("meas_age", [](const hil::CycleRecord& r) { return static_cast<double>(r.meas_age); });
    add("rtt_us", [](const hil::CycleRecord& r) { return r.rtt_ns * 1e-3; });
  }
  add("lateness_us", [](const hil::CycleRecord& r) { return (r.wake_ns - r.target_ns) * 1e-3; });
  add("exec_us", [](const hil::CycleRecord& r) { return (r.done_ns - r.wake_ns) * 1e-3; });
  s.values.assign(get.size(), {});
  for (auto& col : s.values) col.reserve(records.size());
  for (const hil::CycleRecord& r : records)
    for (std::size_t i = 0; i < get.size(); ++i) s.values[i].push_back(get[i](r));
  return s;
}

void WriteHistogram(std::ostream& out, const char* name, const hil::LogHistogram& h, bool last) {
  out << fmt::format("    \"{}\": {{\"count\": {}, \"p50\": {}, \"p99\": {}, \"p999\": {}, \"max\": {}}}{}\n", name,
                     h.count(), JsonNumber(h.QuantileUs(0.5)), JsonNumber(h.QuantileUs(0.99)),
                     JsonNumber(h.QuantileUs(0.999)), JsonNumber(h.QuantileUs(1)), last ? "" : ",");
}

}  // namespace

RigSession RunRigSession(std::string_view prefix, const v1::HilSession& spec, const ServiceLimits& limits,
                         const KindOptions& options, JobContext& context, const std::vector<double>* inject,
                         int inject_position) {
  HilSessionJobConfig config = ValidatedHilSession(prefix, spec, limits);
  const v1::HilRig* rig = ApplyRig(prefix, options.hil_rigs, spec, config);
  hil::SessionConfig& c = config.session;
  const std::filesystem::path folder = context.ResultPath("");
  for (int p = 0; p < hil::kPositions; ++p) {
    if (config.delay_from_job[p].empty()) continue;
    const std::string field = fmt::format("hil_session.channels[{}].delay_from_job", hil::PositionName(p));
    const double d = DelayFromJob(folder, config.delay_from_job[p], field);
    const double P = c.period();
    c.channels[p].delay = std::round(d / P) * P;
    context.Log("info", fmt::format("{}: {:.2f} ms from job {}, applied as {} cycles ({:.1f} ms)",
                                    hil::PositionName(p), d * 1e3, config.delay_from_job[p],
                                    std::lround(d / P), c.channels[p].delay * 1e3));
  }
  c.Validate("hil_session");

  RigLease lease;
  std::optional<EmulatorProcess> emulator;
  std::unique_ptr<hil::ActuatorLink> link;
  if (rig) {
    RigLocks::Instance().Acquire(rig->id(), context.job_id());
    lease.rig = rig->id();
    if (rig->kind() == v1::HilRig::EMULATOR) {
      std::vector<std::string> args = {"--rig-id", rig->id()};
      args.insert(args.end(), rig->emulator_args().begin(), rig->emulator_args().end());
      args.insert(args.end(), config.emulator_args.begin(), config.emulator_args.end());
      emulator.emplace(FindEmulator(options.emulator_path), args, folder);
      link = std::make_unique<hil::UdpActuatorLink>(fmt::format("127.0.0.1:{}", emulator->port()));
    } else {
      link = std::make_unique<hil::UdpActuatorLink>(rig->endpoint(),
                                                    rig->local().empty() ? "0.0.0.0:0" : rig->local());
    }
  }
  context.WriteResultFile("cycles.schema.json", [](std::ostream& out) { out << hil::CycleRecordSchemaJson(); });

  hil::SessionIo io;
  io.link = link.get();
  io.rig_id = rig ? rig->id() : "";
  io.cycles_path = context.ResultPath("cycles.bin").string();
  io.cancel = context.control().cancel;
  io.inject = inject;
  io.inject_position = inject_position;
  io.estop = context.control().emergency_stop;
  if (config.stall_at >= 0) {
    io.stall_at_cycle = std::llround(config.stall_at / c.period());
    io.stall_s = config.stall;
  }
  std::ofstream events_file(context.ResultPath("events.jsonl"));
  const auto start = std::chrono::system_clock::now();
  auto log_event = [&](const std::string& type, const std::string& fields) {
    const double t = std::chrono::duration<double>(std::chrono::system_clock::now() - start).count();
    events_file << fmt::format("{{\"wall_s\": {:.6f}, \"type\": \"{}\"{}}}\n", t, type, fields);
    events_file.flush();
  };
  hil::SessionEvents events;
  events.on_state = [&](const std::string& state, const std::string& detail) {
    v1::JobEvent e;
    e.mutable_hil_state()->set_state(state);
    e.mutable_hil_state()->set_detail(detail);
    context.Publish(std::move(e));
    log_event("state", fmt::format(", \"state\": {}, \"detail\": {}", JsonString(state), JsonString(detail)));
  };
  events.on_fault = [&](const std::string& reason) {
    v1::JobEvent e;
    e.mutable_hil_fault()->set_reason(reason);
    context.Publish(std::move(e));
    log_event("fault", fmt::format(", \"reason\": {}", JsonString(reason)));
  };
  events.on_telemetry = [&](const hil::TelemetryWindow& w) {
    v1::JobEvent e;
    auto* t = e.mutable_hil_telemetry();
    t->set_t_start(w.t_start);
    t->set_t_end(w.t_end);
    t->set_first_cycle(w.first_cycle);
    t->set_cycles(w.cycles);
    for (const auto& n : w.names) t->add_names(n);
    for (const auto& s : w.signals) {
      t->add_min(s.min);
      t->add_max(s.max);
      t->add_last(s.last);
    }
    context.Publish(std::move(e));
  };
  events.on_timing = [&](const hil::TimingSnapshot& s) {
    v1::JobEvent e;
    auto* t = e.mutable_hil_timing();
    t->set_t(s.t);
    t->set_cycles(s.cycles);
    t->set_lateness_p50_us(s.lateness_p50_us);
    t->set_lateness_p99_us(s.lateness_p99_us);
    t->set_lateness_max_us(s.lateness_max_us);
    t->set_exec_p99_us(s.exec_p99_us);
    t->set_overruns(s.overruns);
    t->set_rx_missed(s.rx_missed);
    t->set_rtt_p50_us(s.rtt_p50_us);
    t->set_rtt_p99_us(s.rtt_p99_us);
    context.Publish(std::move(e));
    log_event("timing", fmt::format(", \"t\": {}, \"lateness_p99_us\": {}, \"overruns\": {}", JsonNumber(s.t),
                                    JsonNumber(s.lateness_p99_us), s.overruns));
  };
  events.on_progress = [&](double f) { context.control().ReportProgress(f); };

  hil::SessionResult result;
  try {
    result = hil::RunHilSession(c, io, events);
  } catch (const hil::SessionRefused& e) {
    log_event("refused", fmt::format(", \"reason\": {}", JsonString(e.what())));
    throw FailedPrecondition(e.what());
  }
  if (emulator) emulator->Stop();
  return {std::move(c), std::move(result), rig};
}

namespace {

class HilSessionJob final : public JobKind {
 public:
  explicit HilSessionJob(const KindOptions& options) : options_(options) {}
  std::string_view name() const override { return kKind; }

  void Validate(const v1::JobSpec& spec, const ServiceLimits& limits) const override {
    HilSessionJobConfig config = ValidatedHilSession(kKind, spec.hil_session(), limits);
    ApplyRig(kKind, options_.hil_rigs, spec.hil_session(), config);
  }

  void Run(const v1::JobSpec& spec, const ServiceLimits& limits, JobContext& context) const override {
    const RigSession run = RunRigSession(kKind, spec.hil_session(), limits, options_, context);
    WriteResults(run.config, run.result, run.rig, context);
    switch (run.result.stop) {
      case hil::StopKind::kEnd: break;
      case hil::StopKind::kCancel:
      case hil::StopKind::kEmergency: throw Cancelled();
      case hil::StopKind::kFault: throw std::runtime_error(run.result.reason);
    }
  }

 private:
  void WriteResults(const hil::SessionConfig& c, const hil::SessionResult& r, const v1::HilRig* rig,
                    JobContext& context) const {
    const hil::SessionIndices idx = hil::ComputeSessionIndices(c, r.records, r.full_cycles);
    context.WriteResultFile("timeseries.csv",
                            [&](std::ostream& out) { TimeSeriesCsvWriter(out).Append(SessionSeries(c, r.records)); });
    if (!idx.psd.empty()) {
      context.WriteResultFile("force_psd.csv", [&](std::ostream& out) {
        out << "frequency";
        for (const auto& n : idx.psd_names) out << ",F_" << n;
        out << "\n";
        for (std::size_t i = 0; i < idx.psd_frequency.size(); ++i) {
          out << fmt::format("{:.17g}", idx.psd_frequency[i]);
          for (const auto& col : idx.psd) out << "," << fmt::format("{:.17g}", col[i]);
          out << "\n";
        }
      });
    }
    context.WriteResultFile("timing.json", [&](std::ostream& out) {
      out << "{\n  \"unit\": \"us\",\n  \"histograms\": {\n";
      WriteHistogram(out, "lateness", r.lateness, false);
      WriteHistogram(out, "exec", r.exec, false);
      WriteHistogram(out, "period_error", r.period_error, false);
      WriteHistogram(out, "rtt", r.rtt, true);
      out << "  },\n";
      out << fmt::format(
          "  \"overruns\": {},\n  \"grace_overruns\": {},\n  \"max_consecutive_overruns\": {},\n"
          "  \"dry_run_plant_p999_us\": {},\n  \"rt_policy\": {},\n  \"mlockall\": {},\n  \"cpu\": {},\n"
          "  \"pinning\": {},\n  \"dma_latency\": {},\n  \"timer_slack\": {},\n  \"kernel\": {},\n"
          "  \"preempt_rt\": {}\n}}\n",
          r.counters.overruns, r.counters.grace_overruns, r.counters.max_consecutive_overruns,
          JsonNumber(r.dry_run_p999_us), JsonString(r.realtime.rt_policy), JsonString(r.realtime.mlockall),
          r.realtime.cpu, JsonString(r.realtime.pinning), JsonString(r.realtime.dma_latency),
          JsonString(r.realtime.timer_slack), JsonString(r.realtime.kernel), r.realtime.preempt_rt ? "true" : "false");
    });
    const double loss_ratio = r.counters.cmd_tx ? static_cast<double>(r.counters.rx_lost) / r.counters.cmd_tx : 0.0;
    if (rig) {
      context.WriteResultFile("link.json", [&](std::ostream& out) {
        const hil::Stats& s = r.adapter_stats;
        out << fmt::format(
            "{{\n  \"rig\": {},\n  \"adapter_rig_id\": {},\n  \"adapter_emulated\": {},\n  \"adapter_caps\": {},\n"
            "  \"cmd_tx\": {},\n  \"meas_rx\": {},\n  \"rx_lost\": {},\n  \"rx_duplicate\": {},\n"
            "  \"rx_reordered\": {},\n  \"rx_late\": {},\n  \"rx_missed\": {},\n  \"rx_malformed\": {},\n"
            "  \"rx_foreign\": {},\n  \"rx_stale\": {},\n  \"loss_ratio\": {},\n  \"adapter_stats\": {}\n}}\n",
            JsonString(rig->id()), JsonString(r.adapter_rig_id), r.adapter_emulated ? "true" : "false",
            r.adapter_caps, r.counters.cmd_tx, r.counters.meas_rx, r.counters.rx_lost, r.counters.rx_duplicate,
            r.counters.rx_reordered, r.counters.rx_late, r.counters.rx_missed, r.counters.rx_malformed,
            r.counters.rx_foreign, r.counters.rx_stale, JsonNumber(loss_ratio),
            r.has_adapter_stats
                ? fmt::format("{{\"cmd_rx\": {}, \"cmd_lost\": {}, \"cmd_dup\": {}, \"cmd_reordered\": {}, "
                              "\"meas_tx\": {}, \"injected_drops\": {}, \"injected_dups\": {}, "
                              "\"injected_reorders\": {}}}",
                              s.cmd_rx, s.cmd_lost, s.cmd_dup, s.cmd_reordered, s.meas_tx, s.injected_drops,
                              s.injected_dups, s.injected_reorders)
                : std::string("null"));
      });
    }
    if (auto it = idx.values.find("identified_delay_s"); it != idx.values.end()) {
      context.WriteResultFile("delay.json", [&](std::ostream& out) {
        out << fmt::format("{{\n  \"method\": \"cross_correlation of F_c and F_t in the session\",\n"
                           "  \"identified_delay_s\": {},\n  \"correlation\": {}\n}}\n",
                           JsonNumber(it->second), JsonNumber(idx.values.at("identified_delay_correlation")));
      });
    }

    v1::Summary summary;
    auto& f = *summary.mutable_hil_session()->mutable_fields();
    for (const auto& [k, v] : idx.values) f[k] = StructNumber(v);
    auto hist = [&](const std::string& name, const hil::LogHistogram& h) {
      f[name + "_p50"] = StructNumber(h.QuantileUs(0.5));
      f[name + "_p99"] = StructNumber(h.QuantileUs(0.99));
      f[name + "_p999"] = StructNumber(h.QuantileUs(0.999));
      f[name + "_max"] = StructNumber(h.QuantileUs(1));
    };
    hist("lateness_us", r.lateness);
    hist("exec_us", r.exec);
    hist("period_err_us", r.period_error);
    f["rtt_us_p50"] = StructNumber(r.rtt.QuantileUs(0.5));
    f["rtt_us_p99"] = StructNumber(r.rtt.QuantileUs(0.99));
    f["rtt_us_max"] = StructNumber(r.rtt.QuantileUs(1));
    f["meas_age_cycles_p50"] = StructNumber(r.meas_age.QuantileUs(0.5));
    f["meas_age_cycles_max"] = StructNumber(r.meas_age.QuantileUs(1));
    const auto& n = r.counters;
    f["overruns"] = StructNumber(static_cast<double>(n.overruns));
    f["overrun_ratio"] = StructNumber(r.cycles ? static_cast<double>(n.overruns) / r.cycles : 0.0);
    f["max_consecutive_overruns"] = StructNumber(static_cast<double>(n.max_consecutive_overruns));
    f["grace_overruns"] = StructNumber(static_cast<double>(n.grace_overruns));
    f["force_clamps"] = StructNumber(static_cast<double>(n.force_clamps));
    f["rate_clamps"] = StructNumber(static_cast<double>(n.rate_clamps));
    for (const auto& [name, value] :
         std::initializer_list<std::pair<const char*, std::uint64_t>>{{"rx_lost", n.rx_lost},
                                                                      {"rx_duplicate", n.rx_duplicate},
                                                                      {"rx_reordered", n.rx_reordered},
                                                                      {"rx_late", n.rx_late},
                                                                      {"rx_missed", n.rx_missed},
                                                                      {"rx_malformed", n.rx_malformed},
                                                                      {"rx_foreign", n.rx_foreign},
                                                                      {"cmd_tx", n.cmd_tx},
                                                                      {"meas_rx", n.meas_rx},
                                                                      {"log_dropped", n.log_dropped}})
      f[name] = StructNumber(static_cast<double>(value));
    f["loss_ratio"] = StructNumber(loss_ratio);
    f["cycles"] = StructNumber(static_cast<double>(r.cycles));
    f["full_cycles"] = StructNumber(static_cast<double>(r.full_cycles));
    f["model_time_s"] = StructNumber(r.model_time);
    f["exchange_period_s"] = StructNumber(c.period());
    f["amplitude_scale"] = StructNumber(c.amplitude_scale);
    f["recording_complete"].set_bool_value(r.recording_complete);
    f["stop_kind"].set_string_value(hil::StopKindName(r.stop));
    f["stop_reason"].set_string_value(r.reason);
    f["plant"].set_string_value(r.plant);
    f["rt_policy"].set_string_value(r.realtime.rt_policy);
    f["mlockall"].set_string_value(r.realtime.mlockall);
    f["cpu"] = StructNumber(r.realtime.cpu);
    f["kernel"].set_string_value(r.realtime.kernel);
    f["preempt_rt"].set_bool_value(r.realtime.preempt_rt);
    if (rig) {
      f["rig"].set_string_value(rig->id());
      f["adapter_rig_id"].set_string_value(r.adapter_rig_id);
      f["adapter_emulator"].set_bool_value(r.adapter_emulated);
      if (!r.close_error.empty()) f["close_error"].set_string_value(r.close_error);
      if (r.has_adapter_stats) {
        f["adapter_cmd_rx"] = StructNumber(static_cast<double>(r.adapter_stats.cmd_rx));
        f["adapter_meas_tx"] = StructNumber(static_cast<double>(r.adapter_stats.meas_tx));
        f["adapter_injected_drops"] = StructNumber(static_cast<double>(r.adapter_stats.injected_drops));
        f["adapter_injected_dups"] = StructNumber(static_cast<double>(r.adapter_stats.injected_dups));
        f["adapter_injected_reorders"] = StructNumber(static_cast<double>(r.adapter_stats.injected_reorders));
      }
    }
    // The delay of each position that applies F_c itself: nominal, and
    // effective from the frame to the force. With the PID in the adapter the
    // effective one adds the age of the MEAS that brought F_c (mean over the
    // full-excitation cycles); otherwise the two are equal.
    f["controller_location"].set_string_value(c.pid_in_adapter() ? "ADAPTER" : "SIMULATOR");
    double age_sum = 0;
    std::size_t age_n = 0;
    for (const hil::CycleRecord& rec : r.records) {
      if (rec.k >= r.full_cycles || rec.meas_age < 0) continue;
      age_sum += static_cast<double>(rec.meas_age);
      ++age_n;
    }
    const double mean_age = age_n ? age_sum / static_cast<double>(age_n) : 0.0;
    if (c.pid_in_adapter()) f["meas_age_cycles_mean"] = StructNumber(mean_age);
    for (int p = 0; p < hil::kPositions; ++p) {
      if (c.channels[p].mode != hil::ChannelMode::kIdealDelayed && c.channels[p].mode != hil::ChannelMode::kEmulated)
        continue;
      const double nominal = c.DelayCycles(p) * c.period();
      f[fmt::format("delay_{}_s", hil::PositionName(p))] = StructNumber(nominal);
      f[fmt::format("delay_effective_{}_s", hil::PositionName(p))] =
          StructNumber(nominal + (c.pid_in_adapter() ? mean_age * c.period() : 0.0));
    }
    context.SetSummary(summary);
  }

  KindOptions options_;
};

}  // namespace

std::unique_ptr<JobKind> MakeHilSessionJob(const KindOptions& options) {
  return std::make_unique<HilSessionJob>(options);
}

}  // namespace railstab::jobs
