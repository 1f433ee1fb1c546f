#!/usr/bin/env bash
# The main job: build the wasm module and serve the page on http://127.0.0.1:8000.
# Needs only rustup and cargo; installs the wasm32 target and wasm-pack when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh

need_wasm_tools
build_web
cargo build --release --locked -p formica-headless --bin formica
exec "${CARGO_TARGET_DIR:-target}/release/formica" serve web --address "${FORMICA_ADDRESS:-127.0.0.1:8000}"
