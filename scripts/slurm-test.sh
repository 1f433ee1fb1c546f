#!/usr/bin/env bash
# formica sweep on a real Slurm cluster: starts a one-node Slurm here
# (scripts/slurm-local.sh, as root), writes a small study as a job array with
# --slurm, submits it and its merge, waits, and checks that the merged table
# is the local run's, byte for byte. Fails, saying why, if Slurm cannot start.
#   FORMICA=path/to/formica scripts/slurm-test.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
formica=${FORMICA:-$root/target/release/formica}
if [[ ! -x $formica ]]; then
  cargo build --release -p formica-headless --bin formica --manifest-path "$root/Cargo.toml"
fi
work=$(mktemp -d /tmp/formica-slurm.XXXXXX)
export SLURM_CONF=/var/lib/formica-slurm/slurm.conf
cleanup() { "$root/scripts/slurm-local.sh" stop; rm -rf "$work"; }
trap cleanup EXIT
"$root/scripts/slurm-local.sh" start || { echo "slurm-test: FAILED: Slurm did not start here" >&2; exit 1; }

# Test 11 over three leader speeds and two tracking modes, two seeds with noise: 12 runs.
study=("$root/worlds/test11.toml" --param leader.speed=2:6:3 --param tracking.mode=v2,navigation
       --param noise.force.1=0.5 --seeds 2 --steps 3000)
"$formica" sweep "${study[@]}" --slurm "$work/slurm" --tasks 4 --jobs 1
grep -q -- '--array=0-3' "$work/slurm/sweep.sbatch"
timeout 600 "$work/slurm/submit.sh" --wait
tasks=$(ls "$work/slurm/logs" | grep -c '^sweep-.*_[0-3]\.out$' || true)
[[ $tasks == 4 ]] || { echo "slurm-test: FAILED: $tasks of 4 array tasks left a log" >&2; ls -l "$work/slurm/logs" >&2; exit 1; }
[[ -f $work/slurm/sweep.csv ]] || { echo "slurm-test: FAILED: the merge job wrote no table" >&2; cat "$work/slurm/logs"/merge-*.out >&2 || true; exit 1; }

"$formica" sweep "${study[@]}" --out "$work/local.csv"
if ! cmp "$work/slurm/sweep.csv" "$work/local.csv"; then
  echo "slurm-test: FAILED: the Slurm table differs from the local run" >&2
  diff "$work/slurm/sweep.csv" "$work/local.csv" | head -20 >&2
  exit 1
fi
rows=$(( $(wc -l < "$work/local.csv") - 1 ))
echo "slurm-test: ok: 4 array tasks and a merge on Slurm gave the local table, row for row ($rows rows)"
