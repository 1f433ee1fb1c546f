"""Shared fixtures: the repository, its worlds, and the `formica` binary the
Python results are checked against (built by scripts/check.sh before the
suite; FORMICA names another)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
WORLDS = REPO / "worlds"


def cli_path() -> Path:
    named = os.environ.get("FORMICA")
    return Path(named) if named else REPO / "target" / "release" / "formica"


@pytest.fixture(scope="session")
def cli() -> Path:
    path = cli_path()
    if not path.exists():
        pytest.fail(f"the formica binary is not at {path}: cargo build --release -p formica-headless")
    return path


def run_cli(cli: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], capture_output=True, text=True, cwd=REPO, check=False)


def cli_metrics(cli: Path, tmp: Path, *args: str) -> dict:
    out = tmp / "metrics.json"
    done = run_cli(cli, "run", *args, "--json", str(out))
    assert done.returncode == 0, done.stderr
    return json.loads(out.read_text())


@pytest.fixture(autouse=True)
def at_repo(monkeypatch: pytest.MonkeyPatch) -> None:
    """Paths in the tests are the repository's, as in the README."""
    monkeypatch.chdir(REPO)
