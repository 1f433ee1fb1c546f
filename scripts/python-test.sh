#!/usr/bin/env bash
# The Python package as a user gets it: a fresh virtual environment, the
# README's `pip install ./python` (maturin builds the Rust from source), the
# test extras, then the pytest suite — which checks the package's numbers
# against the `formica` binary (FORMICA, by default target/release/formica)
# and runs examples/. Needs python3 (3.9 or later) with venv, and network
# access to PyPI for maturin, numpy, pandas, gymnasium, pettingzoo, pytest
# and matplotlib.
set -euo pipefail
cd "$(dirname "$0")/.."
target_dir="${CARGO_TARGET_DIR:-target}"
venv="$target_dir/python-venv"
python3 -m venv --clear "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "./python[test]"
FORMICA="${FORMICA:-$(realpath "$target_dir")/release/formica}" \
  "$venv/bin/python" -m pytest -q python/tests "$@"
