#!/usr/bin/env bash
# The paper study again with a designer's constraints (issue: optimisation a
# designer can trust): the 30 ms delay case of examples/paper_optimisation_tau30.json
#   baseline  as the paper (no margin), validated on track seeds 101-110;
#   margin    every closed-loop mode damped >= 5 % (..._tau30_margin.json);
#   robust    the margin, and y_s, phi_s averaged over track seeds 1, 2, 3
#             (..._tau30_robust.json);
# each through `railstab run` (embedded server), then a markdown table of the
# selected designs in training and out of sample (stdout and
# out/paper-study-margin/table.md).
#
#   scripts/paper-study-margin.sh [BUILD_DIR]     (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
railstab=$build/client/railstab
out=$root/out/paper-study-margin
bash "$root/scripts/install-deps.sh"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target railstab
rm -rf "$out"
mkdir -p "$out/specs"
# The baseline: the paper's spec with the validation seeds added.
python3 - "$root/examples/paper_optimisation_tau30.json" "$out/specs/baseline.json" <<'PY'
import json, sys
spec = json.load(open(sys.argv[1]))
spec["name"] = "paper optimisation, 30 ms, validated on seeds 101-110"
spec["optimisation"]["validation_seeds"] = list(range(101, 111))
with open(sys.argv[2], "w") as f:
    json.dump(spec, f, indent=1)
PY
cp "$root/examples/paper_optimisation_tau30_margin.json" "$out/specs/margin.json"
cp "$root/examples/paper_optimisation_tau30_robust.json" "$out/specs/robust.json"
for run in baseline margin robust; do
  echo "paper-study-margin: $run"
  "$railstab" run "$out/specs/$run.json" --data "$out/data" --out "$out/$run" --json \
    > "$out/$run.outcome.json"
done
python3 - "$out" <<'PY' | tee "$out/table.md"
import json, sys
out = sys.argv[1]
rows = []
for run in ("baseline", "margin", "robust"):
    s = json.load(open(f"{out}/{run}/summary.json"))
    g, v = s["selected"], s["validation"]
    rows.append((run, g, v, s["pareto_points"], s["wall_time_s"]))
print("| run | kp | ki | kd | y_s train (mm) | phi_s train (mrad) | least damping | at (Hz) "
      "| y_s 10 other seeds (mm) | phi_s 10 other seeds (mrad) | front | optimisation s |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for run, g, v, n, t in rows:
    print(f"| {run} | {g['kp']:.3f} | {g['ki']:.4f} | {g['kd']:.3f} | {1e3*g['y_s']:.3f} | "
          f"{1e3*g['phi_s']:.3f} | {100*g['least_damping_ratio']:.2f} % | "
          f"{g['least_damping_hz']:.2f} | {1e3*v['mean_y_s']:.3f} ± {1e3*v['std_y_s']:.3f} | "
          f"{1e3*v['mean_phi_s']:.3f} ± {1e3*v['std_phi_s']:.3f} | {n} | {t:.0f} |")
PY
