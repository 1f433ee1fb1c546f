#!/usr/bin/env bash
# The core's mutation run with cargo-mutants (installed when missing), in two
# passes that resume across sessions from what docs/mutants/ records
# (TESTING.md says why two):
#
#   scripts/mutants.sh a [FILE…]  pass A: every mutant not yet judged, of the
#                                 FILEs (default: the whole core), against
#                                 formica-core's unit tests
#   scripts/mutants.sh again      pass A once more over what it missed, with
#                                 the tests written for them since and the
#                                 `parallel` feature on (the threaded sensor
#                                 pass): what it catches leaves pass B's list
#   scripts/mutants.sh b          pass B: what pass A missed, against the
#                                 workspace's tests under nextest
#   scripts/mutants.sh wasm       pairs/wasm.rs, which only a wasm32 build
#                                 sees, and the backend choice of
#                                 pairs/mod.rs, which only wasm32 tells
#                                 apart: each mutant applied in turn, built
#                                 for wasm32 and run by the wasm tests in
#                                 headless Chromium
#   scripts/mutants.sh record     folds the runs' results into docs/mutants/
#   scripts/mutants.sh report     per file: mutants, caught, timeouts, missed,
#                                 survivors and not yet run
#   scripts/mutants.sh verdicts   the survivors' verdicts (verdicts.tsv) counted
#                                 by kind, and any survivor without one
#   scripts/mutants.sh recheck RE [FILTER]
#                                 applies each mutant a pass-A run in
#                                 out/mutants/a missed whose name matches the
#                                 regex RE to this tree, runs the core's unit
#                                 tests matching FILTER, says killed or
#                                 survives, and puts the source back: new
#                                 tests checked against the run's own diffs
#
# Hours for the whole core on two cores: a manual command, not part of CI.
# Both passes mutate the source in place (one mutant at a time, restored
# after each): no copy of the tree whose first build would rebuild every
# dependency, and the build stays warm across runs. So run them from a
# work tree of their own, never the one you edit:
#
#   git worktree add --detach ../formica-mutants main
#   (cd ../formica-mutants && scripts/mutants.sh a)
#
# Stop it at any time; `record` keeps what finished, and the next `a` or `b`
# starts from there. Mutants are named by file, line and column, so a
# recorded catch is forgotten when the code above it moves.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-mutants >/dev/null 2>&1 || cargo install --locked cargo-mutants
command -v cargo-nextest >/dev/null 2>&1 || cargo install --locked cargo-nextest

# pairs/wasm.rs is compiled only for wasm32 with SIMD128: on this host its
# mutants build and pass unseen. The `wasm` pass runs them against the wasm
# tests in Chromium instead (the SIMD128 kernel must give the portable bits).
host_only=(--exclude core/src/step/pairs/wasm.rs)

docs=docs/mutants
out=out/mutants
mkdir -p "$docs" "$out"
touch "$docs/caught.txt" "$docs/missed.txt" "$docs/survivors.txt" "$docs/timeout.txt"

# Seeds an output folder so that `--iterate` skips the names in $2, and
# keeps the list as seed.txt: `record` must not count a skipped mutant as
# caught (cargo-mutants carries the seed into its previously_caught.txt).
seed() {
  rm -rf "$1/mutants.out" "$1/mutants.out.old"
  mkdir -p "$1/mutants.out"
  sort -u "$2" > "$1/seed.txt"
  cp "$1/seed.txt" "$1/mutants.out/previously_caught.txt"
}

# `wasm` and `recheck` apply mutants themselves, one at a time: `mutate DIFF`
# patches the diff's file, keeping the original in $backup, and fails with the
# file untouched when the diff no longer applies (a dry run first leaves no
# reject file); `unmutate` puts the file back.
mutate() {
  mutated=$(grep -m1 '^--- ' "$1" | cut -c5-)
  cp "$mutated" "$backup"
  patch -s --dry-run "$mutated" < "$1" > /dev/null 2>&1 \
    && patch -s --no-backup-if-mismatch "$mutated" < "$1" > /dev/null 2>&1
}
unmutate() { cp "$backup" "$mutated"; }

# A run mutates the tree it runs in: refuse one with edits of its own (a
# mutant left by a killed run shows as such an edit: `git checkout core`).
clean_tree() {
  if ! git diff --quiet HEAD -- core; then
    echo "mutants.sh: core/ has uncommitted changes; run from a clean work tree (see the top of this script)" >&2
    exit 1
  fi
}

case "${1:-}" in
  a)
    shift
    files=()
    for f in "$@"; do files+=(--file "$f"); done
    # What pass A has already judged is not run again: the caught, the
    # timeouts, and the missed (pass B's input, run there with every test).
    cat "$docs/caught.txt" "$docs/missed.txt" "$docs/timeout.txt" > "$out/skip-a.txt"
    seed "$out/a" "$out/skip-a.txt"
    clean_tree
    # `--lib` for the build too: the core's unit tests alone, not its bench.
    # nextest stops at a mutant's first failing test.
    cargo mutants --package formica-core "${host_only[@]}" "${files[@]}" --iterate --in-place \
      --cargo-arg=--lib --test-package formica-core --test-tool nextest --profile mutants-a \
      --timeout 20 --baseline skip -o "$out/a" || true
    ;;
  again)
    # Skip everything but what pass A missed; build as pass A does, plus
    # the `parallel` feature, which pass A's build of the core leaves out.
    cargo mutants --package formica-core --list > "$out/all.txt"
    grep -vxFf "$docs/missed.txt" "$out/all.txt" > "$out/skip-again.txt" || true
    seed "$out/a-again" "$out/skip-again.txt"
    clean_tree
    cargo mutants --package formica-core "${host_only[@]}" --iterate --in-place --features parallel \
      --cargo-arg=--lib --test-package formica-core --test-tool nextest --profile mutants-a \
      --timeout 20 --baseline skip -o "$out/a-again" || true
    ;;
  b)
    # Skip everything but what pass A missed and pass B has not judged yet
    # (its survivors stay in missed.txt too).
    cargo mutants --package formica-core --list > "$out/all.txt"
    grep -vxFf "$docs/survivors.txt" "$docs/missed.txt" > "$out/b-input.txt" || true
    grep -vxFf "$out/b-input.txt" "$out/all.txt" > "$out/skip-b.txt" || true
    seed "$out/b" "$out/skip-b.txt"
    clean_tree
    cargo mutants --package formica-core "${host_only[@]}" --iterate --in-place \
      --test-package formica-core --test-package formica-headless --test-tool nextest \
      --profile mutants --timeout 60 --baseline skip -o "$out/b" \
      -- -E 'not test(/every_world|animated_gif|cell_list_metrics/)' || true
    ;;
  wasm)
    # cargo-mutants can drive only cargo or nextest on the host, so this pass
    # applies the diffs itself, as `recheck` does, writing what it finds in
    # cargo-mutants' own layout for `record`. It runs in the tree it is
    # started in: a work tree of its own, like the other passes.
    clean_tree
    . scripts/setup.sh
    need_wasm_tools
    need_chromium
    run="$out/wasm/mutants.out"
    rm -rf "$out/wasm" && mkdir -p "$run/diff"
    touch "$out/wasm/seed.txt" "$run/caught.txt" "$run/missed.txt" "$run/unviable.txt" "$run/timeout.txt"
    cargo mutants --package formica-core --file core/src/step/pairs/wasm.rs --list --diff --json \
      > "$out/wasm/list.json"
    # Also `Backend::resolve`'s guards and `avx_available`, which on x86-64
    # with AVX are equivalent but in the browser decide that `Auto` is
    # SIMD128 (the wasm tests assert it).
    cargo mutants --package formica-core --file core/src/step/pairs/mod.rs \
      -F 'in Backend::resolve$|^[^ ]+ replace avx_available -> bool' --list --diff --json \
      > "$out/wasm/list-mod.json"
    python3 - "$run/diff" "$out/wasm/list.json" "$out/wasm/list-mod.json" > "$out/wasm/queue.txt" <<'PY'
import json, sys
listed = [m for f in sys.argv[2:] for m in json.load(open(f))]
for k, m in enumerate(listed):
    path = f"{sys.argv[1]}/{k:03}.diff"
    open(path, "w").write(m["diff"])
    print(path + "\t" + m["name"])
PY
    wasm_build() { cargo build -q --tests --target wasm32-unknown-unknown -p formica-wasm > /dev/null 2>&1; }
    wasm_test() { (cd wasm && WASM_BINDGEN_TEST_TIMEOUT=600 timeout 600 wasm-pack test --headless --chrome > /dev/null 2>&1); }
    if ! wasm_build || ! wasm_test; then
      echo "mutants.sh: the wasm tests fail without a mutant; fix them first" >&2
      exit 1
    fi
    backup=$(mktemp)
    while IFS=$'\t' read -r diff name; do
      if ! mutate "$diff"; then
        echo "mutants.sh: the diff of '$name' does not apply" >&2
        exit 1
      fi
      started=$(date +%s)
      if ! wasm_build; then
        outcome=unviable
      elif wasm_test; then
        outcome=missed
      elif [ $? = 124 ]; then
        outcome=timeout
      else
        outcome=caught
      fi
      unmutate
      echo "$name" >> "$run/$outcome.txt"
      printf '%-9s %s in %ss\n' "${outcome^^}" "$name" "$(( $(date +%s) - started ))"
    done < "$out/wasm/queue.txt"
    rm -f "$backup"
    ;;
  record)
    # caught: every catch so far; missed: tested, not caught, not caught since;
    # timeout: runs that timed out (caught, but slow to say so).
    tmp=$(mktemp -d)
    cat "$docs/caught.txt" > "$tmp/caught"
    for pass in $(cd "$out" && ls -d */ 2>/dev/null | tr -d /); do
      for f in caught unviable; do
        cat "$out/$pass/mutants.out/$f.txt" 2>/dev/null >> "$tmp/caught" || true
      done
      # Catches of an earlier, interrupted run of the same pass, not the seed.
      mkdir -p "$out/$pass" && touch "$out/$pass/seed.txt"
      grep -vxFf "$out/$pass/seed.txt" "$out/$pass/mutants.out/previously_caught.txt" \
        2>/dev/null >> "$tmp/caught" || true
    done
    sort -u "$tmp/caught" > "$docs/caught.txt"
    cat "$docs/timeout.txt" "$out"/*/mutants.out/timeout.txt 2>/dev/null | sort -u \
      > "$tmp/timeout" || true
    cp "$tmp/timeout" "$docs/timeout.txt"
    # Only names the code still has: a name whose line moved is another mutant.
    cargo mutants --package formica-core --list > "$tmp/all"
    # missed: not caught since, nor timed out (caught, slowly).
    cat "$docs/missed.txt" "$out"/a*/mutants.out/missed.txt "$out"/wasm/mutants.out/missed.txt \
      2>/dev/null | sort -u \
      | grep -vxFf "$docs/caught.txt" | grep -vxFf "$docs/timeout.txt" \
      | grep -xFf "$tmp/all" > "$tmp/missed" || true
    cp "$tmp/missed" "$docs/missed.txt"
    # survivors: missed by both passes — each to be killed or explained in TESTING.md.
    # (The wasm pass is the only one its mutants get: a miss there is final.)
    cat "$docs/survivors.txt" "$out"/b/mutants.out/missed.txt "$out"/wasm/mutants.out/missed.txt \
      2>/dev/null | sort -u \
      | grep -vxFf "$docs/caught.txt" | grep -xFf "$tmp/all" > "$tmp/survivors" || true
    cp "$tmp/survivors" "$docs/survivors.txt"
    rm -rf "$tmp"
    wc -l "$docs"/*.txt
    ;;
  report)
    cargo mutants --package formica-core --list > "$out/all.txt"
    awk -v docs="$docs" '
      function file(m) { sub(/:.*/, "", m); sub(/^core\/src\//, "", m); return m }
      BEGIN {
        n = split("caught timeout missed survivors", kinds, " ")
        for (k = 1; k <= n; k++) {
          f = docs "/" kinds[k] ".txt"
          while ((getline m < f) > 0) judged[m] = kinds[k]
        }
      }
      {
        f = file($0); all[f]++; total++
        kind = ($0 in judged) ? judged[$0] : "untested"
        count[f, kind]++; sum[kind]++
      }
      END {
        printf "%-22s %7s %7s %7s %7s %9s %8s\n", "file", "mutants", "caught", "timeout", "missed", "survivors", "not run"
        for (f in all) printf "%-22s %7d %7d %7d %7d %9d %8d\n", f, all[f], count[f, "caught"], count[f, "timeout"], count[f, "missed"], count[f, "survivors"], count[f, "untested"] | "sort"
        close("sort")
        printf "%-22s %7d %7d %7d %7d %9d %8d\n", "all", total, sum["caught"], sum["timeout"], sum["missed"], sum["survivors"], sum["untested"]
      }' "$out/all.txt"
    ;;
  verdicts)
    # One row per survivor: name, kind, the test that kills it (or -), reason.
    awk -F'\t' 'NR > 1 {
        n[$2]++; all++
        if ($2 == "not-equivalent" && $3 == "-") open++
      }
      END {
        for (k in n) printf "%-15s %3d\n", k, n[k] | "sort"
        close("sort")
        printf "%-15s %3d\n", "all", all
        printf "not equivalent, no test yet: %d\n", open
      }' "$docs/verdicts.tsv"
    tail -n +2 "$docs/verdicts.tsv" | cut -f1 > "$out/judged.txt"
    if grep -vxFf "$out/judged.txt" "$docs/survivors.txt"; then
      echo "mutants.sh: the survivors above have no verdict" >&2
      exit 1
    fi
    ;;
  recheck)
    # In the tree being edited (not the run's): the mutants' diffs patch the
    # file in place, one at a time, restored from a copy after each.
    re=${2:?recheck needs a regex of mutant names}
    filter=${3:-}
    outcomes=${MUTANTS_OUT:-$out/a/mutants.out}
    python3 - "$re" "$outcomes" > "$out/recheck.txt" <<'PY'
import json, re, sys
pattern, outcomes = sys.argv[1], sys.argv[2]
for o in json.load(open(outcomes + "/outcomes.json"))["outcomes"]:
    if o["summary"] == "MissedMutant":
        name = o["scenario"]["Mutant"]["name"]
        if re.search(pattern, name):
            print(outcomes + "/" + o["diff_path"] + "\t" + name)
PY
    # Unmutated the tests must pass, or every mutant would read as killed.
    if ! cargo test -q -p formica-core --lib --profile mutants-a "$filter" > /dev/null 2>&1; then
      echo "mutants.sh: the tests matching '$filter' fail without a mutant; fix them first" >&2
      exit 1
    fi
    backup=$(mktemp)
    while IFS=$'\t' read -r diff name; do
      if ! mutate "$diff"; then
        echo "no longer applies  $name"
      elif cargo test -q -p formica-core --lib --profile mutants-a "$filter" > /dev/null 2>&1; then
        echo "SURVIVES           $name"
      else
        echo "killed             $name"
      fi
      unmutate
    done < "$out/recheck.txt"
    rm -f "$backup"
    ;;
  *)
    sed -n '2,41p' "$0"
    exit 2
    ;;
esac
