#!/usr/bin/python3
"""Plots a railstab job's main results (`railstab plot`, docs/api.md).

  plot_results.py RESULT_FOLDER OUT.png|OUT.svg [TITLE]

The folder holds the job's result files (as `railstab fetch` writes them);
the first of these found is plotted:
  timeseries.csv          the first lateral signals against t
  pareto.csv              the Pareto front, phi_s against y_s
  bifurcation.csv, eigenvalues.csv, frequency_response.csv, force_psd.csv,
  generations.csv, tracking.csv
                          up to four columns against the first
Exit 2 when the folder has none of them (message names the files looked for).
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PREFERRED = ["timeseries.csv", "pareto.csv", "bifurcation.csv", "eigenvalues.csv",
             "frequency_response.csv", "force_psd.csv", "generations.csv", "tracking.csv"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    header, data = rows[0], rows[1:]
    columns = {name: [] for name in header}
    for row in data:
        for name, value in zip(header, row):
            try:
                columns[name].append(float(value))
            except ValueError:
                columns[name].append(float("nan"))
    numeric = [n for n in header if columns[n] and
               any(v == v for v in columns[n])]  # some value not NaN
    return header, columns, numeric


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    folder, out = Path(sys.argv[1]), Path(sys.argv[2])
    title = sys.argv[3] if len(sys.argv) > 3 else folder.name
    if out.suffix.lower() not in (".png", ".svg"):
        print(f"--out {out}: must end in .png or .svg", file=sys.stderr)
        return 2
    found = next((folder / n for n in PREFERRED if (folder / n).is_file()), None)
    if found is None:
        print(f"no plottable result file in {folder} (looked for {', '.join(PREFERRED)})",
              file=sys.stderr)
        return 2
    header, columns, numeric = read_csv(found)
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    if found.name == "pareto.csv" and {"y_s", "phi_s"} <= set(header):
        ax.plot([v * 1e3 for v in columns["y_s"]], [v * 1e3 for v in columns["phi_s"]], "o-")
        ax.set_xlabel("y_s (mm)")
        ax.set_ylabel("phi_s (mrad)")
    else:
        x = numeric[0]
        lateral = [n for n in numeric[1:] if n.startswith("y_")]
        ys = (lateral or numeric[1:])[:4]
        for name in ys:
            ax.plot(columns[x], columns[name], label=name, linewidth=0.8)
        ax.set_xlabel(x + (" (s)" if x == "t" else ""))
        if lateral:
            ax.set_ylabel("lateral displacement (m)")
        if ys:
            ax.legend(loc="best", fontsize="small")
    ax.set_title(f"{title}: {found.name}")
    ax.grid(True, alpha=0.3)
    fig.savefig(out)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
