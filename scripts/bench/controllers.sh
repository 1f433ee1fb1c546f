#!/usr/bin/env bash
# The controller rows of BENCHMARKS.md: `formica bench` on the swarm of
# 1 000 and 10 000 robots (d1 = 2 m, sensors on) under every controller and
# safety filter, the script law being worlds/laws/follow.rhai. One JSON line
# per run on stdout. A benchmark, not a test: run it by hand.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --locked -p formica-headless --bin formica >&2
f=target/release/formica
out=$(mktemp -d)
run() { "$f" bench "$@" --json "$out/r.json" >&2; tr -d '\n ' < "$out/r.json"; echo; }
for n in 1000 10000; do
  steps=$(( n == 1000 ? 40 : 8 ))
  for controller in potential flocking rigidity script; do
    for filter in none cbf orca; do
      run --robots "$n" --steps "$steps" --d1 2 --controller "$controller" \
        --script worlds/laws/follow.rhai --filter "$filter"
    done
  done
done
