"""Formica: robot formations held together by artificial potential fields.

The simulator's core, from Python, bit for bit the runs of the ``formica``
command line and of the web page::

    import formica
    sim = formica.Simulation("worlds/test11.toml")
    sim.step(12000)
    sim.metrics()["trajectory_hash"]     # the hash `formica run --json` gives

``formica.run`` runs a scenario to its end and returns its metrics;
``formica.sweep`` runs a grid of parameters and seeds on every core and
returns a pandas DataFrame (a list of dicts without pandas);
``formica.env`` holds the multi-agent and single-agent environments for
learning controllers (PettingZoo and Gymnasium).

Units throughout: metres, seconds, newtons, radians, y up. Body 0 of every
array is the leader.
"""

from __future__ import annotations

import csv
import io
import os
from typing import Any, Mapping, Optional, Sequence, Union

from formica._formica import (
    MAX_STEPS,
    EditError,
    FormicaError,
    LawError,
    LimitError,
    LinkError,
    ScenarioError,
    SettingError,
    Simulation,
    SweepError,
    Worlds,
    __version__,
    run,
    sweep_csv,
)

__all__ = [
    "MAX_STEPS",
    "EditError",
    "FormicaError",
    "LawError",
    "LimitError",
    "LinkError",
    "ScenarioError",
    "SettingError",
    "Simulation",
    "SweepError",
    "Worlds",
    "__version__",
    "run",
    "sweep",
    "sweep_csv",
    "read_table",
    "TEXT_COLUMNS",
]

Values = Union[str, Sequence[Any]]

#: Columns of a sweep's table that hold text, however they look: a hash of
#: hex digits alone is still a hash, not a number.
TEXT_COLUMNS = frozenset(
    {"study", "scenario", "scenario_file", "trajectory_hash", "halted", "error"}
)


def _cell(column: str, text: str) -> Any:
    """A table cell as the value it writes: empty is None, then int, float, text."""
    if text == "":
        return None
    if column in TEXT_COLUMNS:
        return text
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_table(text: str, frame: Optional[bool] = None) -> Any:
    """A sweep's CSV text as a pandas DataFrame (``frame=True``, or ``None``
    when pandas is installed) or as a list of dicts of typed values."""
    if frame is None:
        try:
            import pandas  # noqa: F401

            frame = True
        except ImportError:
            frame = False
    if frame:
        import pandas as pd

        header = next(csv.reader(io.StringIO(text)), [])
        dtype = {c: str for c in header if c in TEXT_COLUMNS}
        return pd.read_csv(io.StringIO(text), dtype=dtype)
    rows = csv.DictReader(io.StringIO(text))
    return [{k: _cell(k, v) for k, v in row.items()} for row in rows]


def sweep(
    scenario: Union[str, "os.PathLike[str]"],
    params: Optional[Mapping[str, Values]] = None,
    *,
    seeds: Optional[int] = None,
    steps: Optional[int] = None,
    jobs: Optional[int] = None,
    frame: Optional[bool] = None,
) -> Any:
    """Runs ``scenario`` over a grid of parameters and seeds and returns the
    rows of ``formica sweep``'s table, bit for bit.

    ``params`` maps dotted scenario keys to a list of values or to a spec
    string of the command line: ``{"potential.leader.xi": [1.0, 2.0],
    "tracking.mode": "v1,v3", "leader.speed": "0.5:2.5:5"}``. The grid is
    their product (the first key slowest); ``seeds`` runs each point with
    the scenario's seed and the ``seeds - 1`` after it (fastest). ``steps``
    overrides each run's length; ``jobs`` is the runs at once (default:
    every core), with the GIL released throughout.

    Returns a pandas DataFrame when pandas is installed (``frame=None``) or
    asked for (``frame=True``), else a list of dicts, one per run: ``run``,
    ``runs``, ``study``, one column per parameter, the metrics of ``formica
    run --json``, and ``error`` (empty unless the run's control law failed).
    """
    text = sweep_csv(scenario, params, seeds=seeds, steps=steps, jobs=jobs)
    return read_table(text, frame)
