#!/usr/bin/env bash
# Seeds the fuzz corpora (fuzz/corpus/<target>/, not committed) from the
# repository's own valid and broken inputs: the worlds, the scenario files,
# the hostile corpus and share links made from the worlds.
set -euo pipefail
cd "$(dirname "$0")"
mkdir -p corpus/bitmap corpus/scenario corpus/link
cp ../worlds/*.png ../tests/hostile/bad/*.png ../tests/hostile/bad/*.bmp ../tests/hostile/odd/*.png corpus/bitmap/
cp ../worlds/*.toml ../tests/hostile/bad/*.toml ../tests/hostile/odd/*.toml corpus/scenario/
cp ../tests/hostile/bad/*.link ../tests/hostile/odd/*.link corpus/link/
# The deflate bomb and the 110 000-robot swarm are slow seeds; the fuzzer keeps
# what they reach through the smaller ones.
rm -f corpus/link/deflate-bomb.link corpus/bitmap/swarm-110k.png
