"""The examples of examples/ run as a user runs them, and say what they say."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import REPO


def run_example(name: str, *args: str) -> str:
    done = subprocess.run(
        [sys.executable, str(REPO / "examples" / name), *args],
        capture_output=True, text=True, cwd=REPO, check=False,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert done.returncode == 0, f"{name}: {done.stderr}"
    return done.stdout


def test_the_energy_example_plots_test11_and_prints_its_hash(tmp_path, cli):
    out = tmp_path / "energy.png"
    printed = run_example("energy.py", str(out)).strip()
    assert out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    done = subprocess.run([str(cli), "run", "worlds/test11.toml"], capture_output=True, text=True, cwd=REPO)
    assert printed in done.stdout, "the example's hash is the CLI's"


def test_the_sweep_example_prints_its_table():
    printed = run_example("sweep.py")
    assert "robot_collisions" in printed and "v2" in printed
    assert len(printed.strip().splitlines()) >= 2 + 6


def test_the_random_policy_example_runs_an_episode():
    printed = run_example("random_policy.py")
    assert "robot_0" in printed and "mean return" in printed
