#!/usr/bin/env bash
# The paper's optimisation study (section 4.2-4.3, Tables 1 and 2) in one
# command, through `railstab run` (embedded server):
#   1. NSGA-II over the shared PID gains with 0 and with 30 ms loop delay
#      (examples/paper_optimisation_tau{0,30}.json);
#   2. the Table 2 comparison in the linear model with the selected gains:
#      passive; tau-0 gains at 0 and at 30 ms; tau-30 gains at 30 ms; the
#      paper's Table 1 gains at 30 ms;
#   3. figures and a results page (scripts/paper_study.py).
#
#   scripts/paper-study.sh [BUILD_DIR]          (default: build)
#   POP=200 GEN=10 scripts/paper-study.sh       a quick try (default: the examples' 2000 x 100)
#   DOCS=DIR scripts/paper-study.sh             where the figures and the page go
#
# Results: out/paper-study/<run>/ (result files and the --json outcome), specs
# in out/paper-study/specs/, the job store in out/paper-study/data/. The
# figures and docs/paper-study-results.md go to docs/ for a run at the
# examples' scale, else to out/paper-study/report/ (so that a quick try never
# overwrites the published ones), unless DOCS says otherwise.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
railstab=$build/client/railstab
# Debian's interpreter: python3-matplotlib installs for it, not for another
# python3 that may come first on PATH.
python=${PYTHON:-/usr/bin/python3}

bash "$root/scripts/install-deps.sh"
if ! dpkg-query -W -f='${Status}' python3-matplotlib 2>/dev/null | grep -q "install ok installed"; then
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  echo "paper-study: installing python3-matplotlib"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends python3-matplotlib
fi
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target railstab

out=$root/out/paper-study
specs=$out/specs
mkdir -p "$out"
size=()
[ -n "${POP:-}" ] && size+=(--population "$POP")
[ -n "${GEN:-}" ] && size+=(--generations "$GEN")

run() {  # run NAME SPEC: result files and the --json outcome in $out/NAME/
  local name=$1 spec=$2 start=$SECONDS
  echo "== $name"
  rm -rf "${out:?}/$name"
  "$railstab" run "$spec" --data "$out/data" --out "$out/$name" --json >"$out/$name.json"
  mv "$out/$name.json" "$out/$name/outcome.json"
  echo "   $((SECONDS - start)) s"
}

started=$SECONDS
"$python" "$root/scripts/paper_study_specs.py" optimisation --out "$specs" "${size[@]}" >/dev/null
for tau in tau0 tau30; do
  run "optimisation_$tau" "$specs/optimisation_$tau.json"
done
# A plain assignment, so that set -e stops on a failure of the generator.
written=$("$python" "$root/scripts/paper_study_specs.py" comparison --study "$out" --out "$specs")
mapfile -t comparison <<<"$written"
for spec in "${comparison[@]}"; do
  run "$(basename "$spec" .json)" "$spec"
done
elapsed=$((SECONDS - started))

command="bash scripts/paper-study.sh"
[ -n "${GEN:-}" ] && command="GEN=$GEN $command"
[ -n "${POP:-}" ] && command="POP=$POP $command"
docs=()
[ -n "${DOCS:-}" ] && docs=(--docs "$DOCS")
"$python" "$root/scripts/paper_study.py" --study "$out" "${docs[@]}" \
  --command "$command" --elapsed "$elapsed"
echo "paper-study: $elapsed s of runs; results in $out"
