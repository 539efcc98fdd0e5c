#!/usr/bin/env bash
# Installs the Debian packages (idempotent) and builds railstab into build/.
#   RAILSTAB_SANITIZE=ON scripts/build.sh   builds with ASan + UBSan into build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
sanitize="${RAILSTAB_SANITIZE:-OFF}"
dir="${RAILSTAB_BUILD_DIR:-build}"
[ "$sanitize" = ON ] && dir="${RAILSTAB_BUILD_DIR:-build-asan}"
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRAILSTAB_SANITIZE="$sanitize" >/dev/null
cmake --build "$dir" -j "$(nproc)"
