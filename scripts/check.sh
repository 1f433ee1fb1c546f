#!/usr/bin/env bash
# The project's one test command, the same on a laptop and in CI: formatting,
# lints, docs, the no_std build of the core, every Rust test, the wasm tests in
# headless Chromium, the Python package built and tested, a class soak on a
# real class server, a sweep on a real one-node Slurm, and the page's
# end-to-end tests.
# Needs rustup, cargo, Node.js with npm and python3 with venv; installs the targets, wasm-pack,
# Chromium and ChromeDriver, Slurm and munge (as root), the nightly toolchain
# and cargo-fuzz (to build the fuzz targets) and the test's npm package when
# missing.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh

rustup component add rustfmt clippy
rustup target add thumbv7em-none-eabihf
need_wasm_tools
need_chromium
need_wasm_opt

# Each section says when it starts, in seconds since the check began, so a
# slow CI run shows where its time went.
section() { echo "== $1 [${SECONDS}s]"; }
trap 'echo "== end [${SECONDS}s]"' EXIT

section "format, lints, docs"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --locked -- -D warnings
# The core's criterion benches need the `internals` feature (they re-run one stage).
cargo clippy -p formica-core --all-targets --features internals --locked -- -D warnings
cargo clippy -p formica-wasm --target wasm32-unknown-unknown --all-targets --locked -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked

section "the core without std"
cargo build -p formica-core --no-default-features --target thumbv7em-none-eabihf --locked

section "Rust tests"
# The Python package's crate has no Rust tests (pytest tests it, below).
cargo test --workspace --exclude formica-python --locked

section "wasm tests in headless Chromium"
# The runner gives the whole suite 20 s by default, and a busy machine needs
# more: the limit is a hang guard, not a speed check.
(cd wasm && WASM_BINDGEN_TEST_TIMEOUT=600 wasm-pack test --headless --chrome)

section "benchmark smoke runs (a few steps; timings are reported, never judged)"
cargo build --release --locked -p formica-headless --bin formica
target_dir="${CARGO_TARGET_DIR:-target}"
scripts/check-kernel-asm.sh "$target_dir/release/formica"
"$target_dir/release/formica" bench --robots 20000 --steps 2 --warmup 1 --d1 5
"$target_dir/release/formica" bench --robots 2000 --steps 2 --warmup 1 --d1 10000 --sensors off
"$target_dir/release/formica" bench --robots 1000 --steps 1 --warmup 0 --d1 10000 --sensors off --baseline

section "the Python package: pip install ./python in a fresh venv, then pytest (scripts/python-test.sh)"
FORMICA="$(realpath "$target_dir")/release/formica" scripts/python-test.sh

section "a class of 40 simulated students on a real class server (scripts/class-soak.sh)"
FORMICA="$target_dir/release/formica" scripts/class-soak.sh

section "formica sweep on a real one-node Slurm (scripts/slurm-local.sh; needs root)"
FORMICA="$target_dir/release/formica" scripts/slurm-test.sh

section "fuzz targets build (their long runs are manual: TESTING.md, \"Fuzzing\")"
rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null 2>&1 || cargo install --locked cargo-fuzz
(cd fuzz && cargo +nightly fuzz build -O)

section "the page, end to end"
build_web
cargo build --release --locked -p formica-headless --bin formica
(cd web/tests && npm ci --no-audit --no-fund)
node web/tests/e2e.mjs "$(realpath "${CARGO_TARGET_DIR:-target}")/release/formica"
