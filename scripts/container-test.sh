#!/usr/bin/env bash
# Builds the project's Dockerfile with podman on a Debian 12 base made here
# with debootstrap, runs the image with its data on a volume, checks health,
# runs one job through the published port, stops the server with SIGTERM and
# checks that the job store survived a restart. Not part of CI (the image
# build compiles and tests the whole project: many minutes). docs/deploy.md.
#
#   sudo scripts/container-test.sh [--committed | --context DIR] [--keep]
#     --committed    build from `git archive HEAD` (not the work tree)
#     --context DIR  build from DIR (e.g. the last --committed context again:
#                    the layer cache makes that quick)
#     --keep         leave the image, container and volume behind
#
# Environment: RAILSTAB_CT_DIR (work folder, default /var/tmp/railstab-ct),
# RAILSTAB_CT_DOCKERFILE (default: the context's Dockerfile),
# RAILSTAB_CT_PORT (host port, default 50151), RAILSTAB_CT_SPEC (job spec
# inside the image, default the passive example).
set -euo pipefail

repo="$(cd "$(dirname "$0")/.." && pwd)"
work="${RAILSTAB_CT_DIR:-/var/tmp/railstab-ct}"
port="${RAILSTAB_CT_PORT:-50151}"
spec="${RAILSTAB_CT_SPEC:-/usr/share/railstab/examples/paper_passive.json}"
base_tag=localhost/railstab-base:bookworm
image=localhost/railstab:test
name=railstab-ct
volume=railstab-ct-data
committed=0
keep=0
context=""
while [ $# -gt 0 ]; do
  case "$1" in
    --committed) committed=1 ;;
    --context) context="$2"; shift ;;
    --keep) keep=1 ;;
    *) echo "usage: $0 [--committed | --context DIR] [--keep]" >&2; exit 2 ;;
  esac
  shift
done

say() { echo "container-test: $*"; }
forbidden() {  # a step the machine does not allow: say which and why
  echo "container-test: FORBIDDEN: $1" >&2
  echo "container-test:   why: $2" >&2
  exit 4
}
fail() { echo "container-test: FAILED: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || forbidden "running podman with a private root storage" \
  "this script needs root (debootstrap chroots, podman's overlay storage and bridge network)"

need=()
for tool in podman runc debootstrap buildah catatonit; do command -v "$tool" >/dev/null || need+=("$tool"); done
if [ ${#need[@]} -gt 0 ]; then
  say "installing ${need[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
    podman runc debootstrap buildah catatonit netavark aardvark-dns iptables \
    || forbidden "apt-get install ${need[*]}" "the package mirror or dpkg refused (see above)"
fi

# A private podman configuration: runc (crun refuses a hybrid cgroup
# hierarchy), cgroupfs (no systemd here), events in a file (no journald),
# overlay storage in the work folder, ulimits the server's threads fit in,
# catatonit for --init where Debian puts it.
mkdir -p "$work"
cat > "$work/containers.conf" <<EOF
[containers]
default_ulimits = ["nofile=20000:20000", "nproc=32768:32768"]
# --init: Debian installs catatonit in /usr/bin, not where podman looks.
init_path = "$(command -v catatonit || echo /usr/libexec/podman/catatonit)"
[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
events_logfile_path = "$work/events.log"
EOF
cat > "$work/storage.conf" <<EOF
[storage]
driver = "overlay"
graphroot = "$work/storage"
runroot = "$work/run"
EOF
export CONTAINERS_CONF="$work/containers.conf"
export CONTAINERS_STORAGE_CONF="$work/storage.conf"
podman info >/dev/null 2>"$work/podman-info.err" \
  || forbidden "podman info" "$(tail -n 3 "$work/podman-info.err")"

# The mirror apt already uses (deb822 URIs: or a one-line deb entry).
mirror="$(grep -h -E '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null \
          | awk '{print $2}' | grep -v security | head -n1 || true)"
if [ -z "$mirror" ]; then
  mirror="$(grep -h -E '^deb ' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null \
            | grep -v security | awk '{print $2}' | head -n1 || true)"
fi
mirror="${mirror:-http://deb.debian.org/debian}"
security="${mirror%/debian}/debian-security"

if podman image exists "$base_tag"; then
  say "base image $base_tag present (podman rmi it to rebuild)"
else
  say "debootstrap --variant=minbase bookworm from $mirror"
  rootfs="$work/rootfs"
  rm -rf "$rootfs"
  t0=$(date +%s)
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 \
    || forbidden "debootstrap bookworm from $mirror" "$(tail -n 3 "$work/debootstrap.log")"
  cat > "$rootfs/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security bookworm-security main
EOF
  chroot "$rootfs" apt-get clean
  rm -rf "$rootfs"/var/lib/apt/lists/* "$rootfs"/var/cache/apt/*.bin
  tar -C "$rootfs" --numeric-owner -c . | podman import \
    --change 'CMD ["bash"]' --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    - "$base_tag" >/dev/null
  rm -rf "$rootfs"
  say "base image imported in $(( $(date +%s) - t0 )) s"
fi

context="${context:-$repo}"
if [ "$committed" -eq 1 ]; then
  context="$work/context"
  rm -rf "$context" && mkdir -p "$context"
  git -C "$repo" archive HEAD | tar -x -C "$context"
  say "context: git archive $(git -C "$repo" rev-parse --short HEAD)"
fi

# --format docker keeps HEALTHCHECK (the OCI format has none); host network
# for the build's apt-get (the package mirror), no bridge needed for that.
say "podman build (compiles and tests the project: many minutes)"
t0=$(date +%s)
podman build --format docker --network host --pull=never \
  --build-arg BASE_IMAGE="$base_tag" --build-arg RUNTIME_IMAGE="$base_tag" \
  --target runtime -t "$image" -f "${RAILSTAB_CT_DOCKERFILE:-$context/Dockerfile}" "$context" >"$work/build.log" 2>&1 \
  || { tail -n 40 "$work/build.log" >&2; fail "podman build (log: $work/build.log)"; }
build_s=$(( $(date +%s) - t0 ))
size=$(podman image inspect --format '{{.Size}}' "$image")
say "image built in ${build_s} s; size $(( size / 1000000 )) MB ($size bytes)"
podman image inspect --format '{{json .HealthCheck}}' "$image" | grep -q railstab \
  || fail "the image has no HEALTHCHECK"

podman rm -f "$name" >/dev/null 2>&1 || true
podman volume rm -f "$volume" >/dev/null 2>&1 || true
podman volume create "$volume" >/dev/null
cleanup() {
  if [ "$keep" -eq 0 ]; then
    podman rm -f "$name" >/dev/null 2>&1 || true
    podman volume rm -f "$volume" >/dev/null 2>&1 || true
  fi
}
trap cleanup EXIT

# --init: a small init as PID 1 passes SIGTERM on to the server.
podman run -d --init --name "$name" -p "127.0.0.1:$port:50051" -v "$volume:/data" "$image" \
  >/dev/null 2>"$work/run.err" \
  || forbidden "podman run -p 127.0.0.1:$port:50051" "$(tail -n 3 "$work/run.err")"

# The client in a second container on the host's network: it reaches the
# server through the published port as any host program would.
client() { podman run --rm --network host --entrypoint railstab "$image" "$@"; }

wait_serving() {
  for _ in $(seq 60); do
    if client health --server "127.0.0.1:$port" --timeout 2 >/dev/null 2>&1; then return 0; fi
    [ "$(podman inspect --format '{{.State.Running}}' "$name")" = true ] \
      || { podman logs "$name" >&2; fail "the server container exited"; }
    sleep 1
  done
  podman logs "$name" >&2
  fail "the server never reported SERVING on 127.0.0.1:$port"
}
wait_serving
say "health through the published port: SERVING"
podman healthcheck run "$name" >/dev/null || fail "the image's HEALTHCHECK failed"
say "the image's HEALTHCHECK passes"

# `railstab run` inside the container as the non-root user (WORKDIR /data).
podman exec "$name" railstab run "$spec" --server 127.0.0.1:50051 --json >"$work/run-inside.json" \
  || fail "railstab run inside the container"
job_id=$(client submit "$spec" --server "127.0.0.1:$port")
client watch "$job_id" --server "127.0.0.1:$port" --json >"$work/watch.json" \
  || fail "job $job_id through the published port"
grep -q '"state":"SUCCEEDED"' "$work/watch.json" || fail "job $job_id: $(cat "$work/watch.json")"
say "job $job_id SUCCEEDED through the published port"

podman stop --time 30 "$name" >/dev/null   # SIGTERM, then SIGKILL after 30 s
code=$(podman inspect --format '{{.State.ExitCode}}' "$name")
[ "$code" -eq 0 ] || { podman logs "$name" >&2; fail "the server exited $code on SIGTERM"; }
say "SIGTERM: the server exited 0"

podman start "$name" >/dev/null
wait_serving
client list --server "127.0.0.1:$port" >"$work/list.txt"
grep -q "^$job_id .*SUCCEEDED" "$work/list.txt" || fail "job $job_id not in the store after the restart"
client fetch "$job_id" --server "127.0.0.1:$port" --out /tmp/fetched >/dev/null \
  || fail "the result files of $job_id after the restart"
say "after the restart the store lists $job_id SUCCEEDED and serves its files"
podman stop --time 30 "$name" >/dev/null
say "OK: build ${build_s} s, image $(( size / 1000000 )) MB"
