"""The environment benchmark runs (its numbers are measured by hand and
kept in BENCHMARKS.md; here one step of each, judged on shape alone)."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import REPO


def test_the_throughput_benchmark_runs_every_row(tmp_path):
    out = tmp_path / "rows.json"
    done = subprocess.run(
        [sys.executable, str(REPO / "scripts/bench/env_throughput.py"), "--smoke", "--json", str(out)],
        capture_output=True, text=True, cwd=REPO, check=False,
    )
    assert done.returncode == 0, done.stderr
    rows = json.loads(out.read_text())
    assert [(r["world"].split()[0], r["worlds"]) for r in rows] == [
        ("Test", 1), ("Test", 2), ("swarm", 1), ("swarm", 2)
    ]
    assert all(r["formica_env_steps_per_s"] > 0 and r["numpy_env_steps_per_s"] > 0 for r in rows)
    assert "| world |" in done.stdout
