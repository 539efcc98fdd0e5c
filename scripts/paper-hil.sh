#!/usr/bin/env bash
# The paper's HIL test (section 6) on the emulator, through `railstab run`
# (embedded server): the nonlinear cheng_full vehicle at 360 km/h, in the
# paper's topology (two HARDWARE channels on the front end beams through
# railstab-actuator-emulator, two IDEAL_DELAYED positions at 30 ms on the
# rear), at a reduced excitation, for the cases
#   1. passive; 2. the gains optimised without delay; 3. the gains optimised
#   with 30 ms; 4. the paper's printed Table 1 gains;
# once with the emulator's inertial actuators (direct force feedback, h_f 10)
# and once with ideal ones (the link's transport delay only); then the ride
# indexes beside the paper's 2.16 / 1.96 / 1.81, force plots and
# docs/paper-hil.md (scripts/paper_hil.py).
#
#   scripts/paper-hil.sh [BUILD_DIR]      (default: build)
#   DOCS=DIR scripts/paper-hil.sh         where the figure and the page go (default: docs/)
#   AMPLITUDE=0.1 scripts/paper-hil.sh    the track's amplitude_scale (default 0.1)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
python=${PYTHON:-/usr/bin/python3}

bash "$root/scripts/paper-prepare.sh" "$build" railstab railstab-actuator-emulator
"$python" "$root/scripts/paper_hil.py" --railstab "$build/client/railstab" --out "$root/out/paper-hil" \
  --docs "${DOCS:-$root/docs}" --amplitude "${AMPLITUDE:-0.1}"
