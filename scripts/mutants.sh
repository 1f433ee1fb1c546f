#!/usr/bin/env bash
# A mutation run of the core with cargo-mutants (installed when missing), one
# file at a time in two passes (TESTING.md): pass A against the core's own
# tests, pass B re-running what A missed against the workspace's tests under
# nextest (the three slowest left out). Hours for the whole core on two cores
# — a manual command, not part of CI:
#   scripts/mutants.sh core/src/tracklog.rs [more files…]
# Results land in out/mutants/<file>/ (outcomes.json, caught.txt, missed.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-mutants >/dev/null 2>&1 || cargo install --locked cargo-mutants
command -v cargo-nextest >/dev/null 2>&1 || cargo install --locked cargo-nextest
for file in "$@"; do
  out="out/mutants/$(basename "$file" .rs)"
  mkdir -p "$out"
  cargo mutants --package formica-core --file "$file" --test-package formica-core \
    --profile mutants --timeout 10 --baseline skip -o "$out" || true
  cargo mutants --package formica-core --file "$file" --iterate \
    --test-package formica-core --test-package formica-headless --test-tool nextest \
    --profile mutants --timeout 60 --baseline skip -o "$out" \
    -- -E 'not test(/every_world|animated_gif|cell_list_metrics/)' || true
done
