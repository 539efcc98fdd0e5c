#!/usr/bin/env python3
"""Runs the paper's HIL cases on the emulator and writes docs/paper-hil.md
(see scripts/paper-hil.sh)."""
import argparse
import csv
import json
import pathlib
import subprocess
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The same gain sets as the co-simulation (scripts/paper_cosim.py): this
# project's study (docs/paper-study.md) and the paper's printed Table 1.
CASES = [
    ("passive", "passive", None),
    ("tau0_gains", "gains optimised without delay", (200.000, 97.913, 200.000)),
    ("tau30_gains", "gains optimised with 30 ms", (0.000, 0.005, 100.249)),
    ("paper_gains", "the paper's Table 1 gains", (188.627, 42.933, 0.730)),
]
PAPER_RIDE = {"passive": 2.16, "tau0_gains": 1.96, "tau30_gains": 1.81}

EMULATOR_COMMON = ["--channels", "2", "--delay-cmd", "0.010", "--delay-meas", "0.010", "--jitter", "0.0005",
                   "--noise-N", "5"]
# The adapter watchdog is 100 cycles, not the default 20: this shared VM
# stalls a process for up to ~35 ms now and then (lateness_us_max), which
# trips a 20 ms watchdog without any fault of the loop (docs/paper-hil.md).
RIGS = {"rigs": [
    {"id": "paper-inertial", "kind": "EMULATOR",
     "emulator_args": EMULATOR_COMMON + ["--actuator", "inertial", "--inner", "direct", "--h", "10"],
     "limits": {"force_max": 3000, "rate_max": 2e5, "stroke_trip": 0.025},
     "watchdog": {"meas_timeout_cycles": 50, "adapter_watchdog_cycles": 100}},
    {"id": "paper-ideal", "kind": "EMULATOR",
     "emulator_args": EMULATOR_COMMON + ["--actuator", "ideal"],
     "limits": {"force_max": 3000, "rate_max": 2e5, "stroke_trip": 0.025},
     "watchdog": {"meas_timeout_cycles": 50, "adapter_watchdog_cycles": 100}},
]}
RIG_TEXT = {"paper-inertial": "emulated inertial actuators (direct force feedback, h_f = 10, 25 mm stroke)",
            "paper-ideal": "emulated ideal actuators (F_t = F_c, the link's delay only)"}


def spec(name, gains, rig, amplitude, location):
    s = {"name": f"paper HIL: {name} on {rig}", "hil_session": {
        "rig": rig, "plant": "VEHICLE", "preset": "cheng_full", "speed": 100.0,
        "duration": 11.0, "settle_time": 2.0, "ramp_in": 2.0, "ramp_out": 2.0,
        "model_step": 0.001, "substeps": 2, "exchange_period": 0.001,
        "track": {"spectrum": "GERMAN_LOW", "seed": 1, "amplitude_scale": amplitude},
        "watchdog": {"meas_timeout_cycles": 50, "max_meas_age": 50},
        # A shared development machine: late wakes are counted and reported,
        # only a long stall faults.
        "overruns": {"max_lag_periods": 50, "max_consecutive": 50, "max_ratio": 0.2},
        "channels": [
            {"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0, "inner_loop": "DIRECT", "gain": 10},
            {"position": "B2_FRONT", "mode": "HARDWARE", "adapter_channel": 1, "inner_loop": "DIRECT", "gain": 10},
            {"position": "B1_REAR", "mode": "IDEAL_DELAYED", "delay": 0.030},
            {"position": "B2_REAR", "mode": "IDEAL_DELAYED", "delay": 0.030}]}}
    if gains:
        kp, ki, kd = gains
        s["hil_session"]["controller"] = {"location": location, "lateral": {"kp": kp, "ki": ki, "kd": kd}}
    return s


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) if r[k] != "" else float("nan") for r in rows] for k in rows[0]}


def fmt(v, digits=2):
    return "—" if v is None else f"{v:.{digits}f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--railstab", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--docs", required=True)
    ap.add_argument("--amplitude", type=float, default=0.1)
    # ADAPTER: the paper's lower computer runs the PID (docs/hil.md, "The PID
    # in the adapter"); SIMULATOR: the demands cross the link.
    ap.add_argument("--location", choices=("ADAPTER", "SIMULATOR"), default="ADAPTER")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    docs = pathlib.Path(a.docs)
    (docs / "figures").mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    rigs = out / "rigs.json"
    rigs.write_text(json.dumps(RIGS, indent=2))
    results = {}
    for rig in ("paper-inertial", "paper-ideal"):
        for name, _, gains in CASES:
            key = f"{rig}/{name}"
            spec_path = out / f"{rig}-{name}.json"
            spec_path.write_text(json.dumps(spec(name, gains, rig, a.amplitude, a.location), indent=2))
            started = time.time()
            run = subprocess.run([a.railstab, "run", str(spec_path), "--data", str(out / "data"), "--hil-rigs",
                                  str(rigs), "--out", str(out / rig / name), "--json"], capture_output=True, text=True)
            try:
                outcome = json.loads(run.stdout)
            except json.JSONDecodeError:
                outcome = {"state": "ERROR", "message": run.stderr.strip()}
            outcome["seconds"] = time.time() - started
            summary_path = out / rig / name / "summary.json"
            outcome["summary"] = json.loads(summary_path.read_text()) if summary_path.exists() else {}
            results[key] = outcome
            print(f"{key}: {outcome['state']} in {outcome['seconds']:.1f} s {outcome.get('message', '')}")

    def value(key, field, always=False):
        # Indices only from a run that ended normally; timing from any.
        if results[key]["state"] != "SUCCEEDED" and not always:
            return None
        if field == "identified_delay_s" and key.endswith("/passive"):
            return None  # no command to correlate
        s = results[key]["summary"]
        v = s.get(field)
        return v if isinstance(v, (int, float)) else None

    lines = []
    for rig in ("paper-inertial", "paper-ideal"):
        lines += [f"**{RIG_TEXT[rig]}**", "",
                  "| case | state | ride index W_z (GB) | ride index (UIC) | y_s (mm) | actuator force RMS (N) | "
                  "F_t − F_c RMS (N) | identified delay (ms) | rear effective delay (ms) | force clamps | "
                  "lateness p99 (µs) | overruns | paper W_z |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for name, text, _ in CASES:
            key = f"{rig}/{name}"
            r = results[key]
            state = r["state"] if r["state"] == "SUCCEEDED" else f"{r['state']}: {r.get('message', '')}"
            ys = value(key, "y_s")
            delay = value(key, "identified_delay_s")
            rear = value(key, "delay_effective_B1_REAR_s")
            lines.append(
                f"| {text} | {state} | {fmt(value(key, 'ride_index_lateral'))} | "
                f"{fmt(value(key, 'ride_index_lateral_uic'))} | {fmt(ys * 1e3 if ys is not None else None)} | "
                f"{fmt(value(key, 'actuator_force_rms'), 0)} | {fmt(value(key, 'force_tracking_error_rms'), 0)} | "
                f"{fmt(delay * 1e3 if delay is not None else None, 1)} | "
                f"{fmt(rear * 1e3 if rear is not None else None, 1)} | {fmt(value(key, 'force_clamps'), 0)} | "
                f"{fmt(value(key, 'lateness_us_p99', True), 0)} | "
                f"{fmt(value(key, 'overruns', True), 0)} | {PAPER_RIDE.get(name, '—')} |")
        # Ordering and ratios against the paper's.
        ride = {n: value(f"{rig}/{n}", "ride_index_lateral") for n, _, _ in CASES}
        if all(ride[n] is not None for n in PAPER_RIDE):
            ours = [ride["passive"], ride["tau0_gains"], ride["tau30_gains"]]
            paper = [PAPER_RIDE["passive"], PAPER_RIDE["tau0_gains"], PAPER_RIDE["tau30_gains"]]
            order = "yes" if ours[2] < ours[1] < ours[0] else "no"
            lines += ["", f"Ordering 3 < 2 < 1 (ours): {order}. Ratios to passive: ours "
                      f"{ours[1] / ours[0]:.3f} and {ours[2] / ours[0]:.3f}; the paper's "
                      f"{paper[1] / paper[0]:.3f} and {paper[2] / paper[0]:.3f}."]
        else:
            lines += ["", "Not every case ran to its end, so there is no ordering to compare; the states say why "
                      "(indices are shown only for runs that ended normally)."]
        lines.append("")

    # Figure: the front actuator's demand and measured force, and the floor
    # acceleration, for each case that ran (inertial rig).
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5))
    for name, text, _ in CASES:
        path = out / "paper-inertial" / name / "timeseries.csv"
        if not path.exists():
            continue
        d = read_csv(path)
        axes[0].plot(d["t"], d["floor_acc_front"], lw=0.6, label=text)
        if "F_t_B1_FRONT" in d and name != "passive":
            axes[1].plot(d["t"], d["F_t_B1_FRONT"], lw=0.6, label=f"{text}: F_t")
    axes[0].set_ylabel("floor lateral acc. over bogie 1 (m/s²)")
    axes[1].set_ylabel("B1_FRONT measured force (N)")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"HIL on the emulator (inertial actuators), amplitude_scale {a.amplitude}")
    fig.tight_layout()
    fig.savefig(docs / "figures" / "paper-hil.png", dpi=110)

    results_md = docs / "paper-hil-results.md"
    results_md.write_text(
        "# HIL results (generated by scripts/paper-hil.sh)\n\n"
        f"cheng_full vehicle, 360 km/h, GERMAN_LOW seed 1 at amplitude_scale {a.amplitude}, 11 s with a 2 s "
        f"ramp-in, indices over 2..11 s. The PID in the {a.location.lower()} (controller.location {a.location}). Emulator: 10 + 10 ms transport, 0.5 ms jitter, 5 N load-cell noise.\n\n"
        + "\n".join(lines) + "\n![HIL forces and accelerations](figures/paper-hil.png)\n")
    print(f"wrote {results_md}")


if __name__ == "__main__":
    main()
