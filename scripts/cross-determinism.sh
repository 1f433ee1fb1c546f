#!/usr/bin/env bash
# The golden trajectory hashes on another architecture: cross-builds the
# determinism tests for aarch64 with Debian's cross toolchain and runs them
# under qemu-user (as rapier checks its snapshots across platforms). Minutes,
# mostly the cross build; a manual command whose result TESTING.md records.
# Needs root (or sudo) for apt the first time.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 || ! command -v qemu-aarch64 >/dev/null 2>&1; then
  sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user
fi
rustup target add aarch64-unknown-linux-gnu
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu"
cargo test --locked -p formica-headless --target aarch64-unknown-linux-gnu --test determinism -- --nocapture
