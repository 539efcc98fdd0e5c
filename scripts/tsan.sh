#!/usr/bin/env bash
# ThreadSanitizer run of the concurrency tests: the job runner, the event
# hub and feeds, the store writer, the job store and the loop clocks (an
# outside party stepping a loop). Builds only their test binary,
# railstab_concurrency_tests (the runner layer and those suites), in
# build-tsan (RAILSTAB_TSAN_BUILD_DIR to change it), then runs them with
# halt_on_error: any data race fails.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${RAILSTAB_TSAN_BUILD_DIR:-build-tsan}"
jobs="${RAILSTAB_JOBS:-2}"
cmake -S . -B "$dir" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS=-fsanitize=thread \
  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
  -DRAILSTAB_BUILD_BENCH=OFF
cmake --build "$dir" -j "$jobs" --target railstab_concurrency_tests
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
"$dir/tests/railstab_concurrency_tests" \
  --gtest_filter='EventFeedTest.*:JobRunnerTest.*:JobStore.*:JobCheckpoint.*:SampledLoopTest.*'
