#!/usr/bin/env bash
# The paper study again with a designer's constraints (docs/paper-study.md,
# "With a stability margin and over several track seeds"): the 30 ms delay
# case of examples/paper_optimisation_tau30.json, 2000 x 100, TIME_DOMAIN,
#   baseline         as the paper (no margin), validated on track seeds 101-110;
#   margin           every closed-loop mode damped >= 5 % (..._tau30_margin.json);
#   robust           the margin, and y_s, phi_s averaged over track seeds 1, 2, 3
#                    (..._tau30_robust.json);
#   separate         the margin, separate lateral and yaw gains
#                    (..._tau30_margin_separate.json);
#   radius           the margin and a spectral radius <= 0.9999
#                    (..._tau30_margin_radius.json);
#   radius_loose     the margin and a spectral radius <= 0.999999
#                    (..._tau30_margin_radius_loose.json);
#   inertial         inertial actuators (direct force feedback), no constraints
#                    (..._tau30_inertial.json);
#   inertial_limits  inertial actuators, stroke <= 25 mm, coil force <= 3000 N
#                    (..._tau30_inertial_limits.json);
#   inertial_limits_margin  the same limits and the margin
#                    (..._tau30_inertial_limits_margin.json);
# each through `railstab run` (embedded server), then markdown tables of the
# selected designs in training and out of sample (stdout and
# out/paper-study-margin/table.md).
#
#   scripts/paper-study-margin.sh [BUILD_DIR] [RUN ...]   (default: build, every run)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
runs=("$@")
[ ${#runs[@]} -gt 0 ] || runs=(baseline margin robust separate radius radius_loose inertial inertial_limits
                            inertial_limits_margin)
railstab=$build/client/railstab
out=$root/out/paper-study-margin
bash "$root/scripts/install-deps.sh"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target railstab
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
ex=$root/examples/paper_optimisation_tau30
cp "${ex}_margin.json" "$out/specs/margin.json"
cp "${ex}_robust.json" "$out/specs/robust.json"
cp "${ex}_margin_separate.json" "$out/specs/separate.json"
cp "${ex}_margin_radius.json" "$out/specs/radius.json"
cp "${ex}_margin_radius_loose.json" "$out/specs/radius_loose.json"
cp "${ex}_inertial.json" "$out/specs/inertial.json"
cp "${ex}_inertial_limits.json" "$out/specs/inertial_limits.json"
cp "${ex}_inertial_limits_margin.json" "$out/specs/inertial_limits_margin.json"
for run in "${runs[@]}"; do
  [ -f "$out/specs/$run.json" ] || { echo "paper-study-margin: no run named $run" >&2; exit 2; }
  echo "paper-study-margin: $run"
  rm -rf "$out/$run"
  "$railstab" run "$out/specs/$run.json" --data "$out/data" --out "$out/$run" --json \
    > "$out/$run.outcome.json"
done
# The passive bogie on the validation seeds, for comparison (a sweep).
echo "paper-study-margin: passive on seeds 101-110"
rm -rf "$out/passive_seeds"
"$railstab" run "$root/examples/paper_passive_seeds.json" --data "$out/data" \
  --out "$out/passive_seeds" --json > "$out/passive_seeds.outcome.json"
# The tables cover every run whose results are there.
python3 - "$out" <<'PY' | tee "$out/table.md"
import csv, json, os, sys
out = sys.argv[1]
order = ("baseline", "margin", "robust", "separate", "radius", "radius_loose", "inertial",
         "inertial_limits", "inertial_limits_margin")
done = [r for r in order if os.path.exists(f"{out}/{r}/summary.json")]
def summary(run):
    return json.load(open(f"{out}/{run}/summary.json"))
def gains(g):
    lat = f"{g['kp']:.3f}, {g['ki']:.4f}, {g['kd']:.3f}"
    yaw = (g.get("kp_yaw", g["kp"]), g.get("ki_yaw", g["ki"]), g.get("kd_yaw", g["kd"]))
    if yaw == (g["kp"], g["ki"], g["kd"]):
        return lat, "(the same)"
    return lat, f"{yaw[0]:.3f}, {yaw[1]:.4f}, {yaw[2]:.3f}"
print("| run | lateral kp, ki, kd | yaw kp, ki, kd | y_s train (mm) | phi_s train (mrad) "
      "| least damping | at (Hz) | spectral radius | y_s 10 other seeds (mm) "
      "| phi_s 10 other seeds (mrad) | front | optimisation s |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for run in done:
    s = summary(run)
    if "selected" not in s:
        print(f"| {run} | no feasible design: {s.get('note', '')} |||||||||||")
        continue
    g, v = s["selected"], s["validation"]
    lat, yaw = gains(g)
    print(f"| {run} | {lat} | {yaw} | {1e3*g['y_s']:.3f} | {1e3*g['phi_s']:.3f} | "
          f"{100*g['least_damping_ratio']:.2f} % | {g['least_damping_hz']:.2f} | "
          f"{g['spectral_radius']:.10f} | "
          f"{1e3*v['mean_y_s']:.3f} ± {1e3*v['std_y_s']:.3f} | "
          f"{1e3*v['mean_phi_s']:.3f} ± {1e3*v['std_phi_s']:.3f} | {s['pareto_points']} | "
          f"{s['wall_time_s']:.0f} |")
if os.path.exists(f"{out}/passive_seeds/sweep.csv"):
    rows = list(csv.DictReader(open(f"{out}/passive_seeds/sweep.csv")))
    def spread(name):
        x = [1e3 * float(r[name]) for r in rows]
        m = sum(x) / len(x)
        sd = (sum((v - m) ** 2 for v in x) / (len(x) - 1)) ** 0.5
        return f"{m:.3f} ± {sd:.3f}"
    print()
    print(f"passive bogie on seeds 101-110: y_s {spread('y_s')} mm, phi_s {spread('phi_s')} mrad")
inertial = [r for r in done if r.startswith("inertial") and "selected" in summary(r)]
if inertial:
    print()
    print("| run | peak stroke train (mm) | peak coil force train (N) "
          "| peak stroke, 10 other seeds, max (mm) | peak coil force, 10 other seeds, max (N) "
          "| actuator force RMS, 10 other seeds, mean (N) |")
    print("|---|---|---|---|---|---|")
    for run in inertial:
        g = summary(run)["selected"]
        spec = json.load(open(f"{out}/specs/{run}.json"))["optimisation"]
        limited = "max_stroke" in spec or "max_coil_force" in spec
        rows = list(csv.DictReader(open(f"{out}/{run}/validation.csv")))
        stroke = max(float(r["max_stroke"]) for r in rows)
        coil = max(float(r["max_coil_force"]) for r in rows)
        rms = sum(float(r["actuator_force_rms"]) for r in rows) / len(rows)
        # The optimiser takes the peaks only when a limit is set.
        train_stroke = f"{1e3*g['max_stroke']:.2f}" if limited else "not taken"
        train_coil = f"{g['max_coil_force']:.0f}" if limited else "not taken"
        print(f"| {run} | {train_stroke} | {train_coil} | "
              f"{1e3*stroke:.2f} | {coil:.0f} | {rms:.0f} |")
PY
