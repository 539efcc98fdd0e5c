#!/usr/bin/env bash
# The paper's co-simulation (section 5, Tables 2 and 3, Figure 10) on the
# nonlinear vehicle, through `railstab run` (embedded server): the `cheng_full`
# vehicle at 360 km/h for 9 s,
#   1. passive;
#   2. the gains this project's study optimised without delay, run with 30 ms;
#   3. the gains it optimised with 30 ms delay, run with 30 ms;
#   4. the paper's printed Table 1 gains, run with 30 ms;
# then Table 3 beside the paper's numbers, Figure 10-style plots and
# docs/paper-cosim.md (scripts/paper_cosim.py).
#
#   scripts/paper-cosim.sh [BUILD_DIR]      (default: build)
#   DOCS=DIR scripts/paper-cosim.sh         where the figures and the page go (default: docs/)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
python=${PYTHON:-/usr/bin/python3}

bash "$root/scripts/paper-prepare.sh" "$build" railstab
"$python" "$root/scripts/paper_cosim.py" --railstab "$build/client/railstab" --out "$root/out/paper-cosim" \
  --docs "${DOCS:-$root/docs}"
