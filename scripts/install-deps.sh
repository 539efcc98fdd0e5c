#!/usr/bin/env bash
# Installs every Debian 12 package railstab needs to build, test and run.
# Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libsundials-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpagmo-dev libboost-serialization-dev libboost-dev libtbb-dev
  libsqlite3-dev libcli11-dev liblapacke-dev
  python3 python3-grpcio python3-grpc-tools
  python3-protobuf python3-pandas python3-pytest
  libcpp-httplib-dev openssl python3-yaml python3-kubernetes python3-matplotlib
)
# openssl: the TLS integration test makes its certificate with it.
# python3-yaml, python3-kubernetes (its API models): the check of the
# Kubernetes manifests (deploy/k8s, docs/deploy.md).
# python3-matplotlib: `railstab plot` and its test.
if [ -z "${RAILSTAB_DEPS_NO_BROWSER:-}" ]; then packages+=(chromium); fi
# chromium (left out with RAILSTAB_DEPS_NO_BROWSER=1, as in the Dockerfile):
# the dashboard's browser test (docs/dashboard.md). Its npm
# packages (uPlot, playwright-core 1.66, which needs Node.js >= 20) come with
# the machine's Node.js and npm; Debian 12's Node.js is 18, so it is not
# installed here: without npm the page has no plots and the browser test
# says it was skipped.

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
