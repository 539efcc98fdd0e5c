#!/usr/bin/env bash
# The paper's linear case in one command: passive bogie, Table 1 gains without
# delay and with the 30 ms loop delay, at 360 km/h on the German low-interference
# spectrum, each through `railstab run` (embedded server). Builds if needed.
#
#   scripts/paper-linear.sh [BUILD_DIR]    (default: build)
# Results land in out/paper-linear/<case>/; the job store in out/paper-linear/data.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
railstab=$build/client/railstab
bash "$root/scripts/install-deps.sh"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target railstab
out=$root/out/paper-linear
mkdir -p "$out"
for case in paper_passive paper_table1_tau0 paper_table1_tau30; do
  echo "== $case"
  "$railstab" run "$root/examples/$case.json" --data "$out/data" --out "$out/$case"
done
echo "== analysis_200_450kmh"
"$railstab" run "$root/examples/analysis_200_450kmh.json" --data "$out/data" \
  --out "$out/analysis_200_450kmh"
