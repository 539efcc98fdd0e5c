#!/usr/bin/env bash
# Installs what is needed, builds, and runs every unit and integration test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
dir="${RAILSTAB_BUILD_DIR:-build}"
ctest --test-dir "$dir" --output-on-failure --timeout 600 -j 2
