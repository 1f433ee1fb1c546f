#!/usr/bin/env bash
# A mutation run of the core with cargo-mutants (installed when missing):
# every mutant of formica-core is built and the whole workspace's tests run
# against it. Hours on two cores for the whole core — a manual command, not
# part of CI; pass cargo-mutants options to narrow it, e.g.
#   scripts/mutants.sh --file core/src/tracklog.rs
#   scripts/mutants.sh --re 'choose_caps|search_v2'
# Results land in mutants.out/ (outcomes.json, caught.txt, missed.txt);
# TESTING.md lists the survivors of the last run and what became of each.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-mutants >/dev/null 2>&1 || cargo install --locked cargo-mutants
exec cargo mutants --package formica-core --test-workspace=true --timeout 600 "$@"
