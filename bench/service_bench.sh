#!/usr/bin/env bash
# End-to-end service benchmark, run by hand (not in CI):
#  1. submit-to-first-event latency on loopback (median of 20),
#  2. sustained throughput of short linear jobs with --workers 2,
#  3. cancel latency: `railstab cancel` of a running job until `watch` sees
#     it end (a long simulation and an optimisation, median of 5 each),
#  4. server RSS with 100 stored jobs and 10 idle watchers.
#
#   bench/service_bench.sh [BUILD_DIR]    (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
server_bin=$build/server/railstab-server
cli=$build/client/railstab
work=$(mktemp -d /tmp/railstab-bench.XXXXXX)
server_pid=
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null || true
  jobs -p | xargs -r kill 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

"$server_bin" --listen 127.0.0.1:0 --data "$work/data" --workers 2 --max-queued 10000 \
  --port-file "$work/port" --log-level warn >"$work/server.out" 2>"$work/server.err" &
server_pid=$!
for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.05; done
addr=127.0.0.1:$(cat "$work/port")
echo "server $addr (pid $server_pid), $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"

# A short job: 0.2 s of simulated time (201 samples), 200 harmonics.
cat >"$work/short.json" <<'JSON'
{"name": "bench", "linear_simulation": {"duration": 0.2, "track": {"harmonics": 200}}}
JSON

now() { date +%s.%N; }

# 1. Latency: time from starting `submit` to the first event printed by `watch`.
lat=()
for _ in $(seq 20); do
  t0=$(now)
  id=$("$cli" submit "$work/short.json" --server "$addr")
  { "$cli" watch "$id" --events --server "$addr" | head -n1 >/dev/null; } || true
  t1=$(now)
  lat+=("$(echo "($t1 - $t0) * 1000" | bc -l)")
done
median=$(printf '%s\n' "${lat[@]}" | sort -n | sed -n 10p)
printf 'submit -> first event (CLI submit + CLI watch, incl. 2 process starts): median %.1f ms\n' "$median"

# 2. Throughput: 200 short jobs submitted back to back, wait for all.
n=200
t0=$(now)
ids=()
for _ in $(seq $n); do ids+=("$("$cli" submit "$work/short.json" --server "$addr")"); done
t_sub=$(now)
for id in "${ids[@]}"; do "$cli" watch "$id" --server "$addr" >/dev/null 2>&1; done
t1=$(now)
printf 'throughput, workers 2: %d jobs in %.2f s = %.1f jobs/s (submitting alone: %.1f jobs/s)\n' \
  $n "$(echo "$t1 - $t0" | bc -l)" "$(echo "$n / ($t1 - $t0)" | bc -l)" \
  "$(echo "$n / ($t_sub - $t0)" | bc -l)"

# The same from the server's own timestamps (CLI start-up excluded): first
# started_at to last finished_at of the 200 jobs.
"$cli" list --json --server "$addr" | python3 -c '
import json, sys, datetime
jobs = [j for j in json.load(sys.stdin)["jobs"] if j["name"] == "bench"][-'"$n"':]
t = lambda s: datetime.datetime.fromisoformat(s.replace("Z", "+00:00")[:26] + "+00:00").timestamp()
span = max(t(j["finished_at"]) for j in jobs) - min(t(j["started_at"]) for j in jobs)
run = sorted(t(j["finished_at"]) - t(j["started_at"]) for j in jobs)
lat = sorted(t(j["started_at"]) - t(j["created_at"]) for j in jobs)
print("server-side: %d jobs in %.2f s of worker time span; median run %.1f ms; median queue wait %.1f ms"
      % (len(jobs), span, 1e3 * run[len(run) // 2], 1e3 * lat[len(lat) // 2]))'

# 3. Cancel latency: from starting `railstab cancel` on a running job to the
# end of `railstab watch` (which returns at the CANCELLED state change).
# Was an assertion (< 1 s) in the integration tests; it is a figure here.
cat >"$work/long_sim.json" <<'JSON'
{"name": "cancel", "linear_simulation": {"duration": 1999, "track": {"harmonics": 200}}}
JSON
cat >"$work/long_opt.json" <<'JSON'
{"name": "cancel", "optimisation": {"case": {"duration": 120, "track": {"harmonics": 500}},
 "population": 24, "generations": 40, "seed": 5}}
JSON
for spec in long_sim long_opt; do
  cancel=()
  for _ in $(seq 5); do
    id=$("$cli" submit "$work/$spec.json" --server "$addr")
    for _ in $(seq 600); do
      # Running with at least 10 % done (`list` prints "ID  STATE  KIND  NN%  NAME").
      "$cli" list --server "$addr" | grep "^$id  RUNNING" | grep -qE ' +([1-9][0-9]|100)%' && break
      sleep 0.05
    done
    t0=$(now)
    "$cli" cancel "$id" --server "$addr" >/dev/null
    "$cli" watch "$id" --server "$addr" >/dev/null 2>&1 || true
    t1=$(now)
    cancel+=("$(echo "($t1 - $t0) * 1000" | bc -l)")
  done
  printf 'cancel -> CANCELLED seen by watch (%s, 2 CLI starts included): median %.0f ms\n' \
    "$spec" "$(printf '%s\n' "${cancel[@]}" | sort -n | sed -n 3p)"
done

# 4. Memory: >= 100 stored jobs (we have 220), 10 idle watchers on a queued job.
"$cli" list --server "$addr" | wc -l | xargs printf 'stored jobs: %s\n'
rss_before=$(awk '/VmRSS/ {print $2}' /proc/$server_pid/status)
# Two jobs that spend a long time synthesising their track (little memory)
# occupy the workers; a third stays queued with 10 idle watchers.
cat >"$work/long.json" <<'JSON'
{"name": "held", "linear_simulation": {"duration": 300, "track": {"harmonics": 100000}}}
JSON
"$cli" submit "$work/long.json" --server "$addr" >/dev/null
"$cli" submit "$work/long.json" --server "$addr" >/dev/null
held=$("$cli" submit "$work/short.json" --server "$addr")
for _ in $(seq 10); do "$cli" watch "$held" --events --server "$addr" >/dev/null 2>&1 & done
sleep 2
rss_watch=$(awk '/VmRSS/ {print $2}' /proc/$server_pid/status)
printf 'server RSS: %d MiB with the stored jobs; %d MiB with 10 idle watchers attached (and 2 track-synthesis jobs running)\n' \
  $((rss_before / 1024)) $((rss_watch / 1024))
