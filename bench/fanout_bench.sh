#!/usr/bin/env bash
# Scale-out benchmark (docs/deploy.md "Workers"), run by hand: one
# optimisation (default the paper-scale 2000 x 100,
# examples/paper_optimisation_tau0.json) on
#   A. one server, its own pool (no --fanout),
#   B. one server with --fanout to itself (every batch over loopback gRPC
#      to its own WorkerService: the RPC cost without another process),
#   C. three servers, the coordinator with --fanout to all three.
# Prints the wall time of each (the client's, and the optimisation's own
# wall_time_s), the CPU time of all the servers of the run (user + system,
# from /proc), the ratios, the batches and re-sends from the job's log, and
# the overhead per batch: (CPU B - CPU A) / batches and (CPU C - CPU A) /
# batches. All on one machine: C cannot beat the cores A already uses, so on
# a quiet 2-core machine its speedup is bounded by 1; on a machine shared
# with other work, more runnable threads take a larger share of the cores,
# which is not a speedup of the code (compare the CPU times).
#
#   bench/fanout_bench.sh [BUILD_DIR] [SPEC.json]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
spec=${2:-$root/examples/paper_optimisation_tau0.json}
server_bin=$build/server/railstab-server
cli=$build/client/railstab
work=$(mktemp -d /tmp/railstab-fanout.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
# start NAME PORT ARGS...: a server on 127.0.0.1:PORT, waits until it listens.
start() {
  local name=$1 port=$2
  shift 2
  "$server_bin" --listen "127.0.0.1:$port" --data "$work/$name" --workers 1 \
    --port-file "$work/$name.port" --log-level warn "$@" >"$work/$name.out" 2>"$work/$name.err" &
  pids+=($!)
  for _ in $(seq 200); do [ -s "$work/$name.port" ] && return 0; sleep 0.05; done
  echo "server $name did not start: $(cat "$work/$name.err")" >&2
  exit 1
}
# CPU seconds (user + system) of the running servers.
cpu_of_servers() {
  local total=0 p
  for p in "${pids[@]}"; do
    total=$(python3 -c 'import os, sys
f = open(f"/proc/{sys.argv[1]}/stat").read().rsplit(")", 1)[1].split()
print(float(sys.argv[2]) + (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK"))' "$p" "$total")
  done
  echo "$total"
}
stop_all() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  pids=()
}
now() { date +%s.%N; }
# run LABEL PORT: the spec on 127.0.0.1:PORT; prints a result line.
run() {
  local label=$1 port=$2 t0 t1 id c0 c1
  c0=$(cpu_of_servers)
  t0=$(now)
  "$cli" run "$spec" --server "127.0.0.1:$port" --json --out "$work/out-$label" >"$work/$label.json" \
    2>"$work/$label.err"
  t1=$(now)
  c1=$(cpu_of_servers)
  id=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["job_id"])' "$work/$label.json")
  "$cli" watch "$id" --events --server "127.0.0.1:$port" >"$work/$label.events" 2>/dev/null || true
  python3 - "$label" "$t0" "$t1" "$work/$label.json" "$work/$label.events" "$c0" "$c1" <<'PY'
import json, re, sys
label, t0, t1, result, events = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
cpu = float(sys.argv[7]) - float(sys.argv[6])
r = json.load(open(result))
s = r["summary"]
m = re.search(r"(\d+) batches evaluated by workers, (\d+) re-sent, (\d+) evaluated locally",
              open(events).read())
remote, resent, local = (int(g) for g in m.groups()) if m else (0, 0, 0)
print(json.dumps({"label": label, "state": r["state"], "wall_s": round(t1 - t0, 3),
                  "cpu_s": round(cpu, 2),
                  "optimisation_wall_s": s.get("wall_time_s"), "evaluations": s.get("evaluations"),
                  "hypervolume": s.get("hypervolume"), "selected": s.get("selected"),
                  "remote_batches": remote, "resent": resent, "local_batches": local}))
PY
}

echo "$(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "spec: $spec"

pa=$(free_port)
start a "$pa"
run A "$pa" | tee "$work/A.line"
stop_all

pb=$(free_port)
start b "$pb" --fanout "ipv4:127.0.0.1:$pb"
run B "$pb" | tee "$work/B.line"
stop_all

p1=$(free_port); p2=$(free_port); p3=$(free_port)
start w2 "$p2"
start w3 "$p3"
start c1 "$p1" --fanout "ipv4:127.0.0.1:$p1,127.0.0.1:$p2,127.0.0.1:$p3"
run C "$p1" | tee "$work/C.line"
stop_all

python3 - "$work/A.line" "$work/B.line" "$work/C.line" <<'PY'
import json, sys
a, b, c = (json.loads(open(p).read()) for p in sys.argv[1:])
same = all(x["hypervolume"] == a["hypervolume"] and x["selected"] == a["selected"] and
           x["evaluations"] == a["evaluations"] for x in (b, c))
print(f"identical results (hypervolume, selection, evaluations): {same}")
print(f"speedup C/A (three servers vs one): {a['wall_s'] / c['wall_s']:.3f} "
      f"(optimisation wall {a['optimisation_wall_s'] / c['optimisation_wall_s']:.3f})")
print(f"B/A (fan-out to itself vs the pool): {b['wall_s'] / a['wall_s']:.3f}")
print(f"CPU: A {a['cpu_s']:.1f} s, B {b['cpu_s']:.1f} s, C {c['cpu_s']:.1f} s (all servers of the run)")
for x in (b, c):
    batches = x["remote_batches"] + x["local_batches"]
    if batches:
        print(f"{x['label']}: {batches} batches ({x['resent']} re-sent, {x['local_batches']} local); "
              f"overhead per batch vs A: {1e3 * (x['cpu_s'] - a['cpu_s']) / batches:.3f} ms CPU, "
              f"{1e3 * (x['wall_s'] - a['wall_s']) / batches:.3f} ms wall")
PY
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
