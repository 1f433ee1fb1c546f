#!/usr/bin/env bash
# Prints the README's table of the trap worlds under every tracking mode:
# robots in the goal, collisions (robot pairs / robots with obstacles), and
# Version II's blind returns to the leader. Needs a release `formica`.
set -euo pipefail
cd "$(dirname "$0")/.."
formica="${FORMICA:-target/release/formica}"
worlds=(test8-trap test10 test10-near test11 test12 bottle-1 bottle dead-end u-back l-wall-outer)
modes=(off v1 v2 v3 navigation)
printf '| world |'; for m in "${modes[@]}"; do printf ' %s |' "$m"; done; echo
printf '|---|'; for _ in "${modes[@]}"; do printf -- '---|'; done; echo
for w in "${worlds[@]}"; do
  printf '| `%s` |' "$w"
  for m in "${modes[@]}"; do
    out=$("$formica" run "worlds/$w.toml" --tracking "$m")
    goal=$(sed -n 's/.*; \([0-9]*\/[0-9]*\) robots in the goal.*/\1/p' <<<"$out")
    pairs=$(sed -n 's/.*collisions: \([0-9]*\) robot pairs, \([0-9]*\) robots with.*/\1\/\2/p' <<<"$out")
    blind=$(sed -n 's/.*tracking: \([0-9]*\) blind returns.*/\1/p' <<<"$out")
    cell="$goal"
    [ "$pairs" != "0/0" ] && cell="$cell, collisions $pairs"
    [ "$blind" != "0" ] && cell="$cell, $blind blind"
    printf ' %s |' "$cell"
  done
  echo
done
