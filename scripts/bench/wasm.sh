#!/usr/bin/env bash
# The wasm rows of BENCHMARKS.md: the same swarms as native.sh, stepped by the
# page's module (SIMD128) in headless Chromium. One JSON line per run.
# Needs the page built (scripts/serve.sh or build_web) and formica for serving.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --locked -p formica-headless --bin formica >&2
(cd web/tests && npm ci --no-audit --no-fund >&2)
node web/tests/bench-swarm.mjs "$(pwd)/target/release/formica" \
  100:500:10000:off 1000:50:10000:off 4096:10:10000:off 10000:5:10000:off 100000:1:10000:off \
  1000:100:5:off 10000:20:5:off 100000:10:5:off 10000:10:5:on
