#!/usr/bin/env bash
# The HIL test plan's T4 (docs/hil.md, "Checking a machine"): a 60 s session
# at 1 kHz against railstab-actuator-emulator on loopback, the real-time
# thread on CPU 1, overrun policy COUNT_ONLY; prints lateness p99 / p99.9 /
# max, the overrun ratio, loss and RTT p99 beside the plan's thresholds
# (p99 < 200 us, p99.9 < 1 ms, overrun ratio < 0.1 %, no loss, RTT p99 < 300 us;
# with SCHED_FIFO granted, p99 < 100 us). Also runs `railstab hil
# latency-check` for the same time, the pacing alone. Not a CI gate.
#
#   bench/hil_latency.sh [BUILD_DIR] [SECONDS]      (default: build, 60)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
seconds=${2:-60}
python=${PYTHON:-/usr/bin/python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --build "$build" --target railstab railstab-actuator-emulator >/dev/null
cat > "$work/rigs.json" <<JSON
{"rigs": [{"id": "t4", "kind": "EMULATOR",
  "emulator_args": ["--channels", "2", "--actuator", "ideal", "--delay-cmd", "0", "--delay-meas", "0",
                    "--jitter", "0", "--noise-N", "0"],
  "limits": {"force_max": 3000, "rate_max": 2e5}}]}
JSON
cat > "$work/t4.json" <<JSON
{"name": "T4", "hil_session": {"rig": "t4", "plant": "LINEAR_BOGIE", "bogie": {"preset": "paper"},
  "speed": 100, "duration": $seconds, "ramp_in": 1, "ramp_out": 0.5, "track": {"seed": 1},
  "controller": {"lateral": {"kp": 188.627, "ki": 42.933, "kd": 0.730}},
  "realtime": {"cpu": 1}, "overruns": {"policy": "COUNT_ONLY"},
  "channels": [{"position": "B1_FRONT", "mode": "HARDWARE", "adapter_channel": 0},
               {"position": "B1_REAR", "mode": "HARDWARE", "adapter_channel": 1}]}}
JSON
echo "machine: $(nproc) cores, $(uname -r), load $(cut -d' ' -f1-3 /proc/loadavg)"
"$build/client/railstab" run --hil-rigs "$work/rigs.json" --data "$work/data" --out "$work/out" "$work/t4.json" >/dev/null
"$python" - "$work/out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
fifo = s["rt_policy"].startswith("SCHED_FIFO")
rows = [("lateness p99 (us)", s["lateness_us_p99"], 100 if fifo else 200),
        ("lateness p99.9 (us)", s["lateness_us_p999"], 1000),
        ("lateness max (us)", s["lateness_us_max"], None),
        ("overrun ratio", s["overrun_ratio"], 0.001),
        ("rx lost", s["rx_lost"], 0),
        ("RTT p99 (us)", s["rtt_us_p99"], 300)]
print(f"session: {s['cycles']:.0f} cycles, {s['rt_policy']}, CPU {s['cpu']:.0f}, mlockall {s['mlockall']}")
for name, value, limit in rows:
    verdict = "" if limit is None else ("pass" if value <= limit else "FAIL")
    print(f"  {name:22s} {value:10.4g}   limit {limit if limit is not None else '-':>8}  {verdict}")
PY
echo "pacing alone:"
"$build/client/railstab" hil latency-check --duration "$seconds" --cpu 1 | sed -n '/^lateness/,/^period/p'
