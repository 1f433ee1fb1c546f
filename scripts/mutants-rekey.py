#!/usr/bin/env python3
"""Re-keys docs/mutants/ from the mutant names of an older commit to this tree's.

    scripts/mutants-rekey.py [FROM] [--dry-run]

cargo-mutants names a mutant by file, line and column, so moving code (a file
renamed, an import lengthened, a line added above) renames mutants that did
not change. The records are keyed to the code of the commit that last wrote
them, FROM (by default the last commit that changed docs/mutants/). This
script lists the mutants of FROM (in a temporary work tree) and of this work
tree, and maps each old name to a new one:

- the file through git's rename detection between FROM and this tree;
- within a file, the two lists in source order are aligned (difflib) on
  (function, description, the function's whole text with paths and spaces
  stripped), so a mutant keeps its judgement when only its position moved;
  then what is left on (function, description, the mutated line's text), so
  that an edit elsewhere in the function does not drop it; last, a line
  edited a little (at least 85 % alike, the same function and description).
  A mutant whose own line changed more loses its judgement.

A recorded name that FROM's code does not have (a stale record, left from
code older than FROM) is dropped, and so is one with no counterpart here.
Every file under docs/mutants/ with one name a line (*.txt) or a name in the
first tab-separated column (*.tsv) is rewritten, unless --dry-run; a summary
of what was kept, renamed and dropped goes to standard output. Run it once
per move of the code: the records it writes are keyed to this tree, no
longer to FROM's code (commit them, and the next run's default FROM is that
commit).
"""

import difflib
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = os.path.join(ROOT, "docs", "mutants")
PATH = re.compile(r"\b(?:crate|super|self)(?:::[A-Za-z_][A-Za-z0-9_]*)*::")
SPACE = re.compile(r"\s+")


def run(args, cwd):
    return subprocess.run(args, cwd=cwd, check=True, capture_output=True, text=True).stdout


def mutants(tree):
    """This tree's mutants of formica-core, in list (source) order, each with
    its key: its function, its description and the text of that whole
    function, paths and spaces stripped (so that an import lengthened or a
    line wrapped anew keeps the key, and any other edit of the function
    changes it)."""
    listed = json.loads(run(["cargo", "mutants", "--package", "formica-core", "--list", "--json"], tree))
    lines = {}
    out = []
    for m in listed:
        f = m["file"]
        if f not in lines:
            with open(os.path.join(tree, f), encoding="utf-8") as src:
                lines[f] = src.read().split("\n")
        function = m.get("function") or {}
        span = function.get("span") or m["span"]
        body = "\n".join(lines[f][span["start"]["line"] - 1 : span["end"]["line"]])
        strip = lambda t: SPACE.sub("", PATH.sub("", t))
        line = lines[f][m["span"]["start"]["line"] - 1]
        description = PATH.sub("", m["name"].split(": ", 1)[1])
        name = function.get("function_name", "")
        out.append((m["name"], f, ((name, description, strip(body)), (name, description, strip(line)))))
    return out


def renames(old, tree):
    """Old path → path in this tree, for the files git sees renamed."""
    status = run(["git", "diff", "-M", "--name-status", old, "--", "core/src"], tree)
    out = {}
    for row in status.splitlines():
        parts = row.split("\t")
        if parts[0].startswith("R"):
            out[parts[1]] = parts[2]
    return out


def mapping(old, tree):
    with tempfile.TemporaryDirectory() as tmp:
        wt = os.path.join(tmp, "old")
        run(["git", "worktree", "add", "--detach", wt, old], tree)
        try:
            before = mutants(wt)
        finally:
            run(["git", "worktree", "remove", "--force", wt], tree)
    after = mutants(tree)
    moved = renames(old, tree)
    by_file = {}
    for name, f, key in after:
        by_file.setdefault(f, []).append((name, key))
    old_by_file = {}
    for name, f, key in before:
        old_by_file.setdefault(moved.get(f, f), []).append((name, key))
    new_name = {}
    for f, olds in old_by_file.items():
        news = by_file.get(f, [])
        # First by the whole function's text, then what is left by the
        # mutated line's own text: a mutant on a line no edit touched keeps
        # its judgement even when another line of its function changed.
        for tier in (0, 1):
            taken = set(new_name.values())
            left_old = [(n, k) for n, k in olds if n not in new_name]
            left_new = [(n, k) for n, k in news if n not in taken]
            match = difflib.SequenceMatcher(
                None, [k[tier] for _, k in left_old], [k[tier] for _, k in left_new], autojunk=False
            )
            for a, b, n in match.get_matching_blocks():
                for k in range(n):
                    new_name[left_old[a + k][0]] = left_new[b + k][0]
        # Last, a line edited only a little (a name lengthened, an argument
        # passed another way): the same function and description, in order,
        # on lines at least 85 % alike.
        taken = set(new_name.values())
        left_new = [(n, k) for n, k in news if n not in taken]
        for name, key in olds:
            if name in new_name:
                continue
            for other, k in left_new:
                alike = difflib.SequenceMatcher(None, key[1][2], k[1][2], autojunk=False).ratio()
                if other not in taken and k[1][:2] == key[1][:2] and alike >= 0.85:
                    new_name[name] = other
                    taken.add(other)
                    break
    return {name for name, _, _ in before}, new_name


def main():
    args = [a for a in sys.argv[1:] if a != "--dry-run"]
    if len(args) > 1 or any(a.startswith("-") for a in args):
        sys.exit(__doc__)
    if not args:
        args = [run(["git", "log", "-1", "--format=%H", "--", "docs/mutants"], ROOT).strip()]
    old_names, new_name = mapping(args[0], ROOT)
    # Every record is rewritten only once all are worked out: run twice, or
    # stopped half way, the names would be taken for FROM's a second time.
    writes = []
    for record in sorted(os.listdir(DOCS)):
        path = os.path.join(DOCS, record)
        if not (record.endswith(".txt") or record.endswith(".tsv")):
            continue
        tsv = record.endswith(".tsv")
        with open(path, encoding="utf-8") as f:
            rows = [r for r in f.read().split("\n") if r]
        kept, renamed, stale, lost, out = 0, 0, [], [], []
        for row in rows:
            name, rest = (row.split("\t", 1) + [""])[:2] if tsv else (row, "")
            if tsv and name == "mutant":
                out.append(row)
                continue
            if name not in old_names:
                stale.append(name)
            elif name not in new_name:
                lost.append(name)
            else:
                kept += new_name[name] == name
                renamed += new_name[name] != name
                out.append(new_name[name] + ("\t" + rest if tsv else ""))
        header = out[:1] if tsv and out and out[0].startswith("mutant\t") else []
        body = out[len(header):]
        body = body if tsv else sorted(set(body))
        print(f"{record}: {len(rows) - len(header)} names, {kept} unchanged, {renamed} renamed, "
              f"{len(stale)} stale (not in {args[0]}'s code), {len(lost)} without a counterpart here")
        counts = {}
        for name in stale:
            counts[name.split(":")[0]] = counts.get(name.split(":")[0], 0) + 1
        for f, n in sorted(counts.items()):
            print(f"    stale in {f}: {n}")
        for name in lost:
            print(f"    no counterpart: {name}")
        writes.append((path, "".join(r + "\n" for r in header + body)))
    if "--dry-run" not in sys.argv:
        for path, text in writes:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)


if __name__ == "__main__":
    main()
