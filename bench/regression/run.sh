#!/usr/bin/env bash
# Runs every spec in bench/regression/specs through the CLI's embedded server
# and keeps the result files, one folder per spec:
#   bench/regression/run.sh OUT_DIR [CLI]
# Compare two such folders with bench/regression/compare.py (a refactor of the
# numerics must leave them equal to 1e-9 relative).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$1"
cli="${2:-$here/../../build/client/railstab}"
data="$(mktemp -d)"
trap 'rm -rf "$data"' EXIT
mkdir -p "$out"
for spec in "$here"/specs/*.json; do
  name="$(basename "$spec" .json)"
  rm -rf "${out:?}/$name"
  "$cli" run "$spec" --data "$data" --out "$out/$name" --json > "$out/$name.result.json" 2> "$out/$name.log" ||
    { echo "run.sh: $name failed (see $out/$name.log)"; exit 1; }
  # The summary's timing and the job id differ from run to run.
  echo "$name done"
done
