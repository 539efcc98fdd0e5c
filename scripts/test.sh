#!/usr/bin/env bash
# Installs what is needed, builds, and runs every test:
#   1. the concurrency tests under ThreadSanitizer (scripts/tsan.sh, its own
#      small build of the unit-test binary);
#   2. a short bounded run of each libFuzzer target (scripts/fuzz.sh,
#      RAILSTAB_FUZZ_SECONDS per target, default 20);
#   3. every unit and integration test of the normal build (ctest), last, so
#      its summary closes the output.
# RAILSTAB_QUICK=1 skips 1 and 2.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
dir="${RAILSTAB_BUILD_DIR:-build}"
if [ "${RAILSTAB_QUICK:-0}" != 1 ]; then
  if [ -f scripts/tsan.sh ]; then bash scripts/tsan.sh; fi
  bash scripts/fuzz.sh "${RAILSTAB_FUZZ_SECONDS:-20}"
fi
ctest --test-dir "$dir" --output-on-failure --timeout 600 -j 2
