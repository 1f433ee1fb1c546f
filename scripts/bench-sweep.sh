#!/usr/bin/env bash
# How fast `formica sweep` runs a thesis scenario's study on J cores against
# the single-run throughput: the same 49 points of Test 11 run one after the
# other as `formica run --set …` (a process each), then as one sweep with
# --jobs 1 and with --jobs J. Each is timed REPEAT times and the best kept.
# A benchmark, not a test: run it on a quiet machine; BENCHMARKS.md has its
# results.   scripts/bench-sweep.sh [path/to/formica] [J] [REPEAT]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
formica=${1:-$root/target/release/formica}
jobs=${2:-$(nproc)}
repeat=${3:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
study=("$root/worlds/test11.toml" --param potential.leader.xi=0.025:1.6:7:log --param leader.speed=1:7:7)

now() { date +%s.%N; }
best() { sort -g | head -1; }

"$formica" sweep "${study[@]}" --jobs "$jobs" --out "$work/points.csv" 2>/dev/null
runs=$(( $(wc -l < "$work/points.csv") - 1 ))
# The points, as --set arguments (columns 4 and 5: xi and speed).
points=$(tail -n +2 "$work/points.csv" | cut -d, -f4,5)

single=$(for _ in $(seq "$repeat"); do
  t0=$(now)
  while IFS=, read -r xi speed; do
    "$formica" run "$root/worlds/test11.toml" --set potential.leader.xi="$xi" --set leader.speed="$speed" >/dev/null
  done <<< "$points"
  echo "$(now) - $t0" | bc -l
done | best)

sweep_time() {
  for _ in $(seq "$repeat"); do
    t0=$(now)
    "$formica" sweep "${study[@]}" --jobs "$1" --out "$work/sweep-$1.csv" 2>/dev/null
    echo "$(now) - $t0" | bc -l
  done | best
}
# The machine's own ceiling: J processes side by side, a shard each, sharing nothing.
apart_time() {
  for _ in $(seq "$repeat"); do
    t0=$(now)
    for k in $(seq 0 $(( jobs - 1 ))); do
      "$formica" sweep "${study[@]}" --jobs 1 --shard "$k/$jobs" --out "$work/apart-$k.csv" 2>/dev/null &
    done
    wait
    echo "$(now) - $t0" | bc -l
  done | best
}
one=$(sweep_time 1)
many=$(sweep_time "$jobs")
apart=$(apart_time)
cmp -s "$work/sweep-1.csv" "$work/sweep-$jobs.csv" || { echo "the tables differ between --jobs 1 and --jobs $jobs" >&2; exit 1; }

rate() { echo "$runs / $1" | bc -l; }
printf 'Test 11, %d runs of 12 000 steps, best of %d, on %s (%d cores)\n' "$runs" "$repeat" "$(uname -m)" "$(nproc)"
printf '  formica run, one after the other: %7.3f s  %6.2f runs/s\n' "$single" "$(rate "$single")"
printf '  formica sweep --jobs 1:           %7.3f s  %6.2f runs/s\n' "$one" "$(rate "$one")"
printf '  formica sweep --jobs %d:           %7.3f s  %6.2f runs/s\n' "$jobs" "$many" "$(rate "$many")"
printf '  %d processes side by side, a shard each: %7.3f s  %6.2f runs/s\n' "$jobs" "$apart" "$(rate "$apart")"
printf '  speed-up of --jobs %d over --jobs 1: %.2f (%.2f × J); of %d processes over one: %.2f\n' \
  "$jobs" "$(echo "$one / $many" | bc -l)" "$(echo "$one / $many / $jobs" | bc -l)" "$jobs" "$(echo "$one / $apart" | bc -l)"
printf '  speed-up over single runs: %.2f on %d cores (%.2f × J; the goal is at least 0.9 × J)\n' \
  "$(echo "$single / $many" | bc -l)" "$jobs" "$(echo "$single / $many / $jobs" | bc -l)"
