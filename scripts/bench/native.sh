#!/usr/bin/env bash
# The native rows of BENCHMARKS.md: `formica bench` for N = 100 … 100 000 with
# all pairs (d1 = 10 km, covering the arena) and with the neighbour grid
# (d1 = 5 m), the scalar baseline at N = 4096, and the sensor pass at 10 000.
# One JSON line per run on stdout. A benchmark, not a test: run it by hand.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --locked -p formica-headless --bin formica >&2
f=target/release/formica
out=$(mktemp -d)
run() { "$f" bench "$@" --json "$out/r.json" >&2; tr -d '\n ' < "$out/r.json"; echo; }
run --robots 100 --steps 500 --d1 10000 --sensors off
run --robots 1000 --steps 50 --d1 10000 --sensors off
run --robots 4096 --steps 10 --d1 10000 --sensors off
run --robots 4096 --steps 3 --d1 10000 --sensors off --baseline
run --robots 10000 --steps 5 --d1 10000 --sensors off
run --robots 40000 --steps 1 --warmup 1 --d1 10000 --sensors off
run --robots 1000 --steps 100 --d1 5 --sensors off
run --robots 10000 --steps 20 --d1 5 --sensors off
run --robots 100000 --steps 10 --d1 5 --sensors off
run --robots 10000 --steps 10 --d1 5 --sensors on
