#!/usr/bin/env python3
"""Runs the paper's Table 3 cases on the nonlinear vehicle and writes the
comparison page (see scripts/paper-cosim.sh)."""
import argparse
import csv
import json
import pathlib
import subprocess
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Gains (kp, ki, kd), shared by the lateral and yaw channels, or a pair
# (lateral, yaw) for separate gains. The first two sets are the compromise
# points of this project's own study (docs/paper-study.md, Table 1 at the
# paper's scale); the third is the paper's printed Table 1; the last is the
# study's design with a 5 % minimum damping ratio and separate gains
# (docs/paper-study.md, "With a stability margin and over several track
# seeds").
CASES = [
    ("passive", "passive", None),
    ("tau0_gains", "gains optimised without delay, run with 30 ms", (200.000, 97.913, 200.000)),
    ("tau30_gains", "gains optimised with 30 ms, run with 30 ms", (0.000, 0.005, 100.249)),
    ("paper_gains", "the paper's Table 1 gains, run with 30 ms", (188.627, 42.933, 0.730)),
    ("margin_gains", "optimised with 30 ms, 5 % damping margin, separate gains",
     ((72.678, 0.0237, 54.873), (0.007, 0.0404, 200.000))),
]

# The paper's Table 3 (co-simulation): passive, tau = 0 gains, tau = 30 ms gains.
PAPER = {
    "rms_bogie_lateral_acceleration": ("bogie lateral acceleration (m/s²)", 7.92, 7.72, 6.07),
    "ride_index_lateral": ("car body lateral ride index (Sperling)", 2.20, 2.05, 1.90),
    "rms_bogie_yaw_acceleration": ("bogie yaw acceleration (rad/s²)", 5.34, 4.73, 3.82),
    "rms_carbody_yaw_acceleration": ("car body yaw acceleration (rad/s²)", 0.0219, 0.0197, 0.0170),
    "rms_bogie_lateral_displacement": ("bogie lateral displacement (mm)", 3.54, 2.80, 2.51),
    "rms_carbody_lateral_displacement": ("car body lateral displacement (mm)", 2.62, 2.35, 1.92),
}
MM = {"rms_bogie_lateral_displacement", "rms_carbody_lateral_displacement"}


def spec(name, gains):
    s = {"name": f"paper co-simulation: {name}",
         "vehicle_simulation": {"preset": "cheng_full", "speed": 100.0, "duration": 9.0, "settle_time": 1.0}}
    if gains:
        pid = lambda g: {"kp": g[0], "ki": g[1], "kd": g[2]}  # noqa: E731
        if isinstance(gains[0], tuple):
            c = {"shared_gains": False, "lateral": pid(gains[0]), "yaw": pid(gains[1])}
        else:
            c = {"lateral": pid(gains)}
        c["delay"] = 0.03
        s["vehicle_simulation"]["controller"] = c
    return s


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--railstab", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--docs", required=True)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    docs = pathlib.Path(a.docs)
    (docs / "figures").mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for name, _, gains in CASES:
        spec_path = out / f"{name}.json"
        spec_path.write_text(json.dumps(spec(name, gains), indent=2))
        started = time.time()
        run = subprocess.run([a.railstab, "run", str(spec_path), "--data", str(out / "data"),
                              "--out", str(out / name), "--json"], capture_output=True, text=True)
        outcome = json.loads(run.stdout)
        outcome["seconds"] = time.time() - started
        results[name] = outcome
        print(f"{name}: {outcome['state']} in {outcome['seconds']:.1f} s")

    def value(name, key):
        s = results[name].get("summary") or {}
        v = s.get(key)
        if v is None:
            return None
        return v * 1e3 if key in MM else v

    # Table 3 beside the paper.
    lines = ["| index | paper passive | ours passive | paper τ=0 gains | ours τ=0 gains | paper τ=30 ms gains "
             "| ours τ=30 ms gains | ours, paper's gains | ours, 5 % margin | ordering 3 < 2 < 1 (ours) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    agree = 0
    for key, (label, p1, p2, p3) in PAPER.items():
        o = [value(n, key) for n, _, _ in CASES]
        ordered = all(v is not None for v in o[:3]) and o[2] < o[1] < o[0]
        agree += ordered
        fmt = (lambda v: "—" if v is None else (f"{v:.4f}" if abs(v) < 0.1 else f"{v:.2f}"))
        lines.append(f"| {label} | {p1} | {fmt(o[0])} | {p2} | {fmt(o[1])} | {p3} | {fmt(o[2])} | {fmt(o[3])} | "
                     f"{fmt(o[4])} | {'yes' if ordered else 'no'} |")
    table = "\n".join(lines)

    # Figure 10 style: frame lateral acceleration and actuator force spectra.
    fig, ax = plt.subplots(2, 1, figsize=(9, 7))
    for index, (name, label, _) in enumerate(CASES):
        color = f"C{index}"
        folder = out / name
        if not (folder / "timeseries.csv").exists():
            continue
        ts = read_csv(folder / "timeseries.csv")
        ax[0].plot(ts["t"], ts["acc_y_frame1"], lw=0.6, color=color, label=label)
        if (folder / "force_psd.csv").exists() and name != "passive":
            psd = read_csv(folder / "force_psd.csv")
            ax[1].semilogy(psd["frequency_hz"], psd["F_front1"], lw=0.8, color=color, label=label)
    ax[0].set_xlabel("t (s)")
    ax[0].set_ylabel("front frame lateral acc. (m/s²)")
    ax[0].legend(fontsize=7)
    ax[1].set_xlim(0, 30)
    ax[1].set_xlabel("f (Hz)")
    ax[1].set_ylabel("front actuator force PSD (N²/Hz)")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(docs / "figures" / "paper-cosim.png", dpi=110)

    runs = "\n".join(f"- `{n}` ({label}): {results[n]['state']}, {results[n]['seconds']:.1f} s wall"
                     + (f" — {results[n].get('message')}" if results[n].get("message") else "")
                     for n, label, _ in CASES)
    (docs / "paper-cosim-results.md").write_text(f"""# Paper co-simulation: generated results

Generated by `scripts/paper-cosim.sh`; docs/paper-cosim.md reads them.
Vehicle `cheng_full`, 360 km/h, 9 s, GERMAN_LOW seed 1, statistics from 1 s,
ideal actuators between frame and car body, 30 ms loop delay for every
controlled case, measurement relative to the car body.

{runs}

{table}

Orderings that agree with the paper's (case 3 < case 2 < case 1): {agree} of {len(PAPER)}.

![frame acceleration and actuator force spectra](figures/paper-cosim.png)
""")


if __name__ == "__main__":
    main()
