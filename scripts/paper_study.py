#!/usr/bin/env python3
"""Figures and the results page of the paper's optimisation study (paper
section 4.2-4.3, Tables 1 and 2) from the result files that
scripts/paper-study.sh leaves in STUDY (default out/paper-study):

  STUDY/specs/optimisation_tau{0,30}.json      the optimisation specs run
  STUDY/optimisation_tau{0,30}/                summary.json, pareto.csv, generations.csv
  STUDY/<comparison case>/summary.json         the Table 2 linear_simulation runs

writes

  DOCS/figures/pareto_fronts.svg   both final fronts, y_s [mm] vs phi_s [mrad]
  DOCS/figures/hypervolume.svg     hypervolume per generation of both runs
  DOCS/paper-study-results.md      Tables 1 and 2, the command, the scale, the date

DOCS defaults to docs/ when both runs had the examples' population and
generations, else to STUDY/report/, so a quick try never replaces the
published figures. The SVGs are deterministic (fixed hash salt, no date).
Summaries are in SI (m, rad, N); the tables show mm, mrad and N.
"""
import argparse
import csv
import datetime
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
from matplotlib.ticker import MaxNLocator  # noqa: E402

from paper_study_specs import COMPARISON, DELAYS, EXAMPLES, ROOT, load  # noqa: E402

LABELS = {"tau0": "τ = 0", "tau30": "τ = 30 ms"}
COLOURS = {"tau0": "tab:blue", "tau30": "tab:red"}
CASE_TEXT = {
    "passive": ("passive (no controller)", "—"),
    "opt_tau0_run_tau0": ("optimised with τ = 0", "0 ms"),
    "opt_tau0_run_tau30": ("optimised with τ = 0", "30 ms"),
    "opt_tau30_run_tau30": ("optimised with τ = 30 ms", "30 ms"),
    "table1_run_tau30": ("paper Table 1", "30 ms"),
}


def read_csv(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


class Study:
    def __init__(self, folder):
        self.folder = folder
        self.specs = {t: load(folder / "specs" / f"optimisation_{t}.json")["optimisation"]
                      for t in DELAYS}
        self.opt = {t: load(folder / f"optimisation_{t}" / "summary.json") for t in DELAYS}
        self.front = {t: read_csv(folder / f"optimisation_{t}" / "pareto.csv") for t in DELAYS}
        self.history = {t: read_csv(folder / f"optimisation_{t}" / "generations.csv")
                        for t in DELAYS}
        self.runs = {case: load(folder / case / "summary.json") for case, _, _ in COMPARISON}
        blocks = {case: load(folder / "specs" / f"{case}.json")["linear_simulation"]
                  for case, _, _ in COMPARISON}
        self.gains = {c: b.get("controller", {}).get("lateral") for c, b in blocks.items()}
        self.sample_time = {c: b.get("sample_time", 0.001) for c, b in blocks.items()}

    def scale(self):
        """(population, generations) of the runs, or None if they differ."""
        sizes = {(s["population"], s["generations"]) for s in self.specs.values()}
        return sizes.pop() if len(sizes) == 1 else None

    def at_example_scale(self):
        for tau, spec in self.specs.items():
            example = load(EXAMPLES / f"paper_optimisation_{tau}.json")["optimisation"]
            if (spec["population"], spec["generations"]) != (example["population"],
                                                             example["generations"]):
                return False
        return True


def save_svg(fig, path):
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, format="svg", dpi=150, metadata={"Date": None, "Creator": None})
    plt.close(fig)


def scale_text(study):
    scale = study.scale()
    return f"{scale[0]} x {scale[1]}" if scale else "mixed sizes"


def draw_front(ax, study, tau, annotate):
    front = sorted(study.front[tau], key=lambda p: p["y_s"])
    ax.plot([p["y_s"] * 1e3 for p in front], [p["phi_s"] * 1e3 for p in front], ".-",
            color=COLOURS[tau], markersize=3, linewidth=0.8, rasterized=True,
            label=f"front, optimised with {LABELS[tau]} ({len(front)} "
                  f"point{'' if len(front) == 1 else 's'})")
    s = study.opt[tau].get("selected")
    if not s:
        return
    ax.plot(s["y_s"] * 1e3, s["phi_s"] * 1e3, "*", color=COLOURS[tau], markersize=14,
            markeredgecolor="black", label=f"selected, {LABELS[tau]}")
    if annotate:
        ax.annotate(f"selected: kp {s['kp']:.2f}, ki {s['ki']:.2f}, kd {s['kd']:.3f}\n"
                    f"y_s {s['y_s'] * 1e3:.3f} mm, phi_s {s['phi_s'] * 1e3:.3f} mrad",
                    (s["y_s"] * 1e3, s["phi_s"] * 1e3), xytext=(0.97, 0.97),
                    textcoords="axes fraction", ha="right", va="top", fontsize=7.5,
                    bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85,
                          "linewidth": 0.4},
                    arrowprops={"arrowstyle": "-", "linewidth": 0.6})


def label_axes(ax):
    ax.set_xlabel("$y_s$ [mm]")
    ax.set_ylabel(r"$\varphi_s$ [mrad]")
    ax.ticklabel_format(useOffset=False)  # a narrow front: whole values, not "+1.168"
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.grid(True, linewidth=0.3)


def plot_fronts(study, path):
    """One panel per front (its own scale: a front can be narrow beside the
    passive bogie) and an overview with the reference runs."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 5))
    for ax, tau in zip(axes, DELAYS):
        draw_front(ax, study, tau, annotate=True)
        ax.set_title(f"front optimised with {LABELS[tau]}", fontsize=9)
        label_axes(ax)
    overview = axes[2]
    for tau in DELAYS:
        draw_front(overview, study, tau, annotate=False)
    for case, marker, text in (("passive", "s", "passive bogie"),
                               ("table1_run_tau30", "D", "paper Table 1 gains at 30 ms"),
                               ("opt_tau0_run_tau30", "X", "τ = 0 gains run at 30 ms")):
        run = study.runs[case]
        if not run["stable"]:  # diverged: its figures would only stretch the axes
            overview.plot([], [], marker, color="black", markerfacecolor="none",
                          label=f"{text}: unstable, not shown")
            continue
        overview.plot(run["y_s"] * 1e3, run["phi_s"] * 1e3, marker, color="black",
                      markersize=8, markerfacecolor="black" if marker == "X" else "none",
                      label=f"{text} (our model)")
    overview.set_title("both fronts, passive and reference gains", fontsize=9)
    label_axes(overview)
    overview.legend(fontsize=7, loc="best")
    fig.suptitle(f"Pareto fronts of the shared PID gains, NSGA-II {scale_text(study)}: "
                 "y_s, phi_s = mean + 3 std of frame lateral displacement and yaw\n"
                 "100 m/s, German low-interference track, 8 s at 1 kHz, IDEAL actuators",
                 fontsize=10)
    save_svg(fig, path)


def plot_hypervolume(study, path):
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for tau in DELAYS:
        rows = study.history[tau]
        ref = study.opt[tau]["reference_point"]
        ax.plot([r["generation"] for r in rows], [r["hypervolume"] for r in rows], ".-",
                color=COLOURS[tau], markersize=3,
                label=f"{LABELS[tau]} (reference {ref['y_s'] * 1e3:.2f} mm, "
                      f"{ref['phi_s'] * 1e3:.2f} mrad)")
    ax.set_xlabel("generation (0 = initial population)")
    ax.set_ylabel("hypervolume [m rad]")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
    ax.set_title(f"Hypervolume of the non-dominated set per generation, NSGA-II "
                 f"{scale_text(study)}", fontsize=10)
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=8)
    save_svg(fig, path)


def mm(x):
    """m -> mm (rad -> mrad); a diverged run's figures in powers of ten."""
    return f"{x * 1e3:.3f}" if abs(x) < 1e3 else f"{x * 1e3:.2e}"


def newton(x):
    return f"{x:.1f}" if abs(x) < 1e6 else f"{x:.2e}"


def decay_rate(radius, sample_time):
    """-ln(r) / T in 1/s: the decay rate of the slowest sampled mode (< 0 grows)."""
    return -math.log(radius) / sample_time if radius > 0 else float("inf")


def table1(study):
    lines = ["| optimised with | kp | ki | kd | y_s (mm) | phi_s (mrad) | front points | "
             "hypervolume (m rad) | evaluations | generations | wall time (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for tau in DELAYS:
        o = study.opt[tau]
        s = o.get("selected") or {k: float("nan") for k in ("kp", "ki", "kd", "y_s", "phi_s")}
        lines.append(f"| {LABELS[tau]} | {s['kp']:.3f} | {s['ki']:.3f} | {s['kd']:.3f} | "
                     f"{mm(s['y_s'])} | {mm(s['phi_s'])} | {o['pareto_points']} | "
                     f"{o['hypervolume']:.4e} | {o['evaluations']} | {o['generations']}"
                     f"{'' if o['complete'] else ' (incomplete)'} | {o['wall_time_s']:.1f} |")
    g, run = study.gains["table1_run_tau30"], study.runs["table1_run_tau30"]
    lines.append(f"| paper Table 1 (evaluated here with τ = 30 ms) | {g['kp']:.3f} | "
                 f"{g['ki']:.3f} | {g['kd']:.3f} | {mm(run['y_s'])} | {mm(run['phi_s'])} | "
                 "— | — | — | — | — |")
    return lines


def table2(study):
    lines = ["| case | delay in the run | kp | ki | kd | y_s (mm) | phi_s (mrad) | "
             "RMS y_f (mm) | RMS psi_f (mrad) | RMS F_front (N) | RMS F_rear (N) | "
             "RMS force, both (N) | max abs force (N) | stable | spectral radius | "
             "slowest decay (1/s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for case, _, _ in COMPARISON:
        run, g = study.runs[case], study.gains[case]
        text, delay = CASE_TEXT[case]
        gains = (f"{g['kp']:.3f} | {g['ki']:.3f} | {g['kd']:.3f}" if g else "— | — | —")
        radius = run["stability"]["spectral_radius"]
        lines.append(
            f"| {text} | {delay} | {gains} | {mm(run['y_s'])} | {mm(run['phi_s'])} | "
            f"{mm(run['rms']['y_f'])} | {mm(run['rms']['psi_f'])} | "
            f"{newton(run['rms']['F_front'])} | {newton(run['rms']['F_rear'])} | "
            f"{newton(run['actuator_force_rms'])} | {newton(run['actuator_force_peak'])} | "
            f"{'yes' if run['stable'] else 'NO'} | {radius:.7f} | "
            f"{decay_rate(radius, study.sample_time[case]):.4g} |")
    return lines


def change(a, b):
    return f"{(a / b - 1) * 100:+.1f} %"


def claim_figures(study):
    """The numbers behind the paper's claims, side by side; the verdicts are
    written by hand in docs/paper-study.md."""
    r = study.runs
    a, b = r["opt_tau0_run_tau0"], r["opt_tau0_run_tau30"]
    aware = r["opt_tau30_run_tau30"]
    s0, s30 = study.opt["tau0"].get("selected"), study.opt["tau30"].get("selected")
    lines = [
        f"- Fronts: {study.opt['tau0']['pareto_points']} (τ = 0) and "
        f"{study.opt['tau30']['pareto_points']} (τ = 30 ms) non-dominated points; "
        "see the figure for the trade-off between y_s and phi_s.",
    ]
    if s0 and s30:
        lines.append(f"- Selected gains, τ = 0 vs τ = 30 ms: kp {s0['kp']:.3f} vs "
                     f"{s30['kp']:.3f}, ki {s0['ki']:.3f} vs {s30['ki']:.3f}, kd "
                     f"{s0['kd']:.3f} vs {s30['kd']:.3f}.")
    if not b["stable"]:
        lines.append("- The τ-0 gains run with 30 ms delay give an UNSTABLE closed loop "
                     f"(spectral radius {b['stability']['spectral_radius']:.7f}); the τ-30 "
                     f"gains at 30 ms are {'stable' if aware['stable'] else 'UNSTABLE too'}.")
    else:
        lines += [
            f"- Under 30 ms, τ-30 gains vs τ-0 gains: y_s {mm(aware['y_s'])} vs {mm(b['y_s'])} "
            f"mm ({change(aware['y_s'], b['y_s'])}), phi_s {mm(aware['phi_s'])} vs "
            f"{mm(b['phi_s'])} mrad ({change(aware['phi_s'], b['phi_s'])}).",
            f"- τ-0 gains, 30 ms delay vs none: y_s {change(b['y_s'], a['y_s'])}, "
            f"phi_s {change(b['phi_s'], a['phi_s'])}.",
        ]
    for tau, case in (("tau0", "opt_tau0_run_tau0"), ("tau30", "opt_tau30_run_tau30")):
        s = study.opt[tau].get("selected")
        if s:
            same = r[case]["y_s"] == s["y_s"] and r[case]["phi_s"] == s["phi_s"]
            lines.append(f"- Re-run of the {LABELS[tau]} selection in a linear_simulation job: "
                         + ("y_s and phi_s equal the optimiser's to the last bit." if same else
                            f"y_s {r[case]['y_s'] / s['y_s'] - 1:+.2e}, phi_s "
                            f"{r[case]['phi_s'] / s['phi_s'] - 1:+.2e} relative to the "
                            "optimiser's (expected 0: the same case)."))
    return lines


def results_page(study, command, elapsed):
    scale = study.scale()
    rule = next((o["selected"]["rule"] for o in study.opt.values() if o.get("selected")), "—")
    ref = study.opt["tau0"]["reference_point"]
    text = [
        "# Paper study: results",
        "",
        "Generated by `scripts/paper_study.py`; do not edit by hand. How the study is run "
        "and how to read it: [paper-study.md](paper-study.md).",
        "",
        f"- Command: `{command}`",
        f"- Scale: population {scale[0] if scale else '?'}, generations "
        f"{scale[1] if scale else '?'} per optimisation; {elapsed} s for all runs",
        f"- Generated: {datetime.date.today().isoformat()}",
        "- Case: 100 m/s, 8 s at 1 kHz, German low-interference spectrum, seed 1, IDEAL "
        "actuators, shared gains (`examples/paper_optimisation_tau0.json`, "
        "`examples/paper_optimisation_tau30.json`)",
        "",
        "## Table 1: selected gains",
        "",
        *table1(study),
        "",
        f"Selection rule: {rule}. Hypervolume reference point: y_s {ref['y_s']:.6g} m, "
        f"phi_s {ref['phi_s']:.6g} rad (τ = 0 run; τ = 30 ms: "
        f"{study.opt['tau30']['reference_point']['y_s']:.6g} m, "
        f"{study.opt['tau30']['reference_point']['phi_s']:.6g} rad).",
        "",
        "![Pareto fronts](figures/pareto_fronts.svg)",
        "",
        "![Hypervolume per generation](figures/hypervolume.svg)",
        "",
        "## Table 2: the gains in the linear model",
        "",
        *table2(study),
        "",
        "Stable: the sampled-data closed loop's non-structural eigenvalues are inside the "
        "unit circle; spectral radius r = the largest of their moduli (per sample); slowest "
        "decay = -ln(r) / T, the decay rate of that mode (negative: it grows); with IDEAL "
        "actuators it is usually the integrator's slow mode, not the hunting mode. Diverged runs' figures are meaningless beyond their size.",
        "",
        "## Figures for the paper's claims",
        "",
        *claim_figures(study),
        "",
    ]
    return "\n".join(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--study", type=pathlib.Path, default=ROOT / "out" / "paper-study")
    parser.add_argument("--docs", type=pathlib.Path)
    parser.add_argument("--command", default="bash scripts/paper-study.sh")
    parser.add_argument("--elapsed", default="?", help="s of runs, for the page")
    args = parser.parse_args()
    matplotlib.rcParams["svg.hashsalt"] = "railstab-paper-study"
    study = Study(args.study)
    docs = args.docs or (ROOT / "docs" if study.at_example_scale() else args.study / "report")
    plot_fronts(study, docs / "figures" / "pareto_fronts.svg")
    plot_hypervolume(study, docs / "figures" / "hypervolume.svg")
    page = docs / "paper-study-results.md"
    page.write_text(results_page(study, args.command, args.elapsed))
    for path in (docs / "figures" / "pareto_fronts.svg", docs / "figures" / "hypervolume.svg",
                 page):
        print(path)


if __name__ == "__main__":
    main()
