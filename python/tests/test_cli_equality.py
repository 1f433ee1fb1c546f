"""The package's numbers are the command line's: `formica.run` gives the
metrics of `formica run --json` for every scenario of worlds/ (the 10 000
robot swarm aside, for time), and `formica.sweep` the rows of `formica
sweep`, byte for byte."""

from __future__ import annotations

import io
import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pandas as pd
import pytest

import formica
from conftest import WORLDS, run_cli

# The swarms (10 000 and 100 000 robots) are left out: their runs are the
# benchmarks' and the browser tests', not a test's minute each.
SWARMS = {"swarm", "swarm-100k"}
SCENARIOS = sorted(p.name for p in WORLDS.glob("*.toml") if p.stem not in SWARMS)


def test_every_scenario_but_the_swarms_is_checked():
    assert len(SCENARIOS) >= 20 and "test11.toml" in SCENARIOS
    assert not {f"{s}.toml" for s in SWARMS} & set(SCENARIOS)


def test_run_gives_the_metrics_of_formica_run_for_every_scenario(cli, tmp_path):
    def by_cli(name: str) -> dict:
        out = tmp_path / f"{name}.json"
        done = run_cli(cli, "run", f"worlds/{name}", "--json", str(out))
        assert done.returncode == 0, f"{name}: {done.stderr}"
        return json.loads(out.read_text())

    # Two at once: the package releases the GIL, the CLI is a process.
    with ThreadPoolExecutor(max_workers=2) as pool:
        mine = dict(zip(SCENARIOS, pool.map(lambda n: formica.run(f"worlds/{n}"), SCENARIOS)))
        theirs = dict(zip(SCENARIOS, pool.map(by_cli, SCENARIOS)))
    for name in SCENARIOS:
        assert mine[name] == theirs[name], name


def test_run_takes_sets_as_the_cli_takes_set(cli, tmp_path):
    mine = formica.run("worlds/test8.toml", steps=500, seed=9, **{"potential.leader.xi": 0.3})
    out = tmp_path / "m.json"
    done = run_cli(
        cli, "run", "worlds/test8.toml", "--set", "steps=500", "--set", "seed=9",
        "--set", "potential.leader.xi=0.3", "--json", str(out),
    )
    assert done.returncode == 0, done.stderr
    assert mine == json.loads(out.read_text())
    assert mine["steps"] == 500


SWEEP = {
    "params": {"potential.leader.xi": [0.1, 0.4], "tracking.mode": "v1,v2"},
    "seeds": 2,
    "steps": 400,
}


def cli_sweep(cli) -> str:
    done = run_cli(
        cli, "sweep", "worlds/test8.toml",
        "--param", "potential.leader.xi=0.1,0.4", "--param", "tracking.mode=v1,v2",
        "--seeds", "2", "--steps", "400",
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_sweep_rows_are_formica_sweeps_byte_for_byte(cli):
    text = formica.sweep_csv("worlds/test8.toml", **SWEEP, jobs=2)
    assert text == cli_sweep(cli)
    assert len(text.strip().splitlines()) == 1 + 2 * 2 * 2


def test_sweep_gives_a_dataframe_or_records(cli):
    frame = formica.sweep("worlds/test8.toml", **SWEEP)
    # pandas' reading of the command's bytes, the columns of text as text.
    text = cli_sweep(cli)
    header = text.splitlines()[0].split(",")
    theirs = pd.read_csv(io.StringIO(text), dtype={c: str for c in header if c in formica.TEXT_COLUMNS})
    pd.testing.assert_frame_equal(frame, theirs)
    assert list(frame["potential.leader.xi"]) == [0.1] * 4 + [0.4] * 4
    records = formica.sweep("worlds/test8.toml", **SWEEP, frame=False)
    assert isinstance(records, list) and len(records) == 8
    assert records[0]["run"] == 0 and isinstance(records[0]["robot_collisions"], int)
    assert isinstance(records[0]["trajectory_hash"], str) and records[0]["error"] is None
    assert [r["trajectory_hash"] for r in records] == list(frame["trajectory_hash"])


def test_a_bad_sweep_raises_sweep_error():
    with pytest.raises(formica.SweepError):
        formica.sweep("worlds/test8.toml", {"potential.leader.zeta": [1.0]})
    with pytest.raises(formica.SweepError):
        formica.sweep("worlds/test8.toml", {"potential.leader.xi": 3.0})
    with pytest.raises(formica.SweepError):
        formica.sweep("worlds/test8.toml", {"potential.leader.xi": []})
    with pytest.raises(formica.SweepError):
        formica.sweep("worlds/test8.toml", jobs=0)
    with pytest.raises(formica.SweepError):
        formica.sweep("worlds/none.toml")
    assert Path("worlds/test8.toml").exists()
