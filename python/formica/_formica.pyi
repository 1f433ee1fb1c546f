"""Type stubs of formica._formica, the package's native module (Rust, PyO3).

Units: metres, seconds, newtons, radians; y up. Body 0 of every array of
bodies is the leader.
"""

import os
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
#: The most steps a run may take.
MAX_STEPS: int

Scenario = Union[str, "os.PathLike[str]", bytes, npt.NDArray[np.uint8]]

class FormicaError(Exception):
    """Base of every error Formica raises."""

class ScenarioError(FormicaError):
    """A scenario that does not load. ``file``, ``line``, ``key`` say where."""

    file: Optional[str]
    line: Optional[int]
    key: Optional[str]
    message: Optional[str]

class SettingError(FormicaError):
    """A parameter refused; ``key`` names it."""

    key: Optional[str]

class LinkError(FormicaError):
    """A share link that does not decode, or makes no run."""

class LawError(FormicaError):
    """The control law failed at ``step`` on ``robot``; the run stops."""

    step: int
    robot: int

class LimitError(FormicaError):
    """More than a bound allows (steps, robots, pairs, runs)."""

class EditError(FormicaError):
    """A paint, drive or force that leaves no valid world; nothing changes."""

class SweepError(FormicaError):
    """A sweep that cannot run."""

class Simulation:
    """One Formica run, stepped from Python (see the class docstring)."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        base: Optional[Union[str, "os.PathLike[str]"]] = None,
        record: bool = True,
        **sets: Any,
    ) -> None: ...
    @staticmethod
    def from_toml(
        text: str,
        *,
        base: Optional[Union[str, "os.PathLike[str]"]] = None,
        record: bool = True,
        **sets: Any,
    ) -> "Simulation": ...
    @staticmethod
    def from_link(text: str, *, record: bool = True) -> "Simulation": ...
    def step(self, n: int = 1) -> None:
        """Takes ``n`` steps of ``dt`` s (GIL released)."""
    @property
    def time(self) -> float:
        """Simulated seconds."""
    @property
    def steps(self) -> int: ...
    @property
    def dt(self) -> float:
        """Step length, seconds."""
    @property
    def robots(self) -> int:
        """Followers (the leader not counted)."""
    @property
    def name(self) -> str: ...
    @property
    def world_size(self) -> Tuple[float, float]:
        """Width and height, metres."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(robots + 1) × 2 body centres, metres."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """(robots + 1) × 2 centre velocities, m/s."""
    @property
    def headings(self) -> npt.NDArray[np.float64]:
        """robots + 1 headings, radians (0 for the leader and holonomic robots)."""
    @property
    def trajectory(self) -> Optional[npt.NDArray[np.float64]]:
        """(steps + 1) × (robots + 1) × 3: x, y (m), heading (rad); None unless recorded."""
    def forces(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Force terms of the last step, robots × 2 each, newtons."""
    def sensors(
        self,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.float64]]:
        """(distances m, hits, bearings rad): robots × rays, robots × rays, rays."""
    def metrics(self) -> Dict[str, Any]:
        """The dict of ``formica run --json`` for the steps so far."""
    @property
    def trajectory_hash(self) -> str: ...
    @property
    def world_hash(self) -> str: ...
    @property
    def halted(self) -> Optional[str]: ...
    def energy(self) -> float:
        """Total energy now, J."""
    def set(self, key: str, value: Any) -> None:
        """Sets a dotted scenario key from this step on."""
    def get(self, key: str) -> Any: ...
    def parameters(self) -> Dict[str, Any]: ...
    def drive(self, vx: float, vy: float) -> None:
        """Drives the leader at (vx, vy) m/s."""
    def resume_route(self) -> None: ...
    def paint(self, x: float, y: float, radius: float = 0.5, brush: str = "obstacle") -> None:
        """Paints a disc of ``radius`` m at (x, y) m with a brush."""
    def set_forces(self, forces: npt.NDArray[np.float64]) -> None:
        """robots × 2 forces (N) for ``controller.kind = "external"``."""
    def image(self, rays: bool = False) -> npt.NDArray[np.uint8]:
        """The figure of ``formica run --png``, height × width × 3."""
    def save_link(self, url: Optional[str] = None) -> str: ...
    def snapshot_link(self, url: Optional[str] = None) -> str: ...

def run(
    scenario: Scenario,
    *,
    base: Optional[Union[str, "os.PathLike[str]"]] = None,
    **sets: Any,
) -> Dict[str, Any]:
    """Runs to the scenario's end; the metrics of ``formica run --json``."""

def sweep_csv(
    scenario: Union[str, "os.PathLike[str]"],
    params: Optional[Dict[str, Any]] = None,
    *,
    seeds: Optional[int] = None,
    steps: Optional[int] = None,
    jobs: Optional[int] = None,
) -> str:
    """The table of ``formica sweep``, as its CSV text."""

class Worlds:
    """B worlds of one scenario stepped together (the engine of formica.env)."""

    def __init__(
        self,
        scenario: Scenario,
        count: int = 1,
        *,
        mode: str = "followers",
        substeps: int = 10,
        neighbours: int = 6,
        max_steps: Optional[int] = None,
        reward_weights: Optional[Dict[str, float]] = None,
        base: Optional[Union[str, "os.PathLike[str]"]] = None,
        **sets: Any,
    ) -> None: ...
    def reset(self, seed: int, i: Optional[int] = None) -> npt.NDArray[np.float64]: ...
    def observe(self) -> npt.NDArray[np.float64]: ...
    def step(
        self, actions: npt.NDArray[np.float64]
    ) -> Tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
    ]: ...
    @property
    def count(self) -> int: ...
    @property
    def robots_per_world(self) -> int: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def ray_count(self) -> int: ...
    @property
    def sensor_range(self) -> float: ...
    @property
    def f_max(self) -> float: ...
    @property
    def leader_speed(self) -> float: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def substeps(self) -> int: ...
    @property
    def episode_steps(self) -> npt.NDArray[np.uint64]: ...
    def positions(self, i: int) -> npt.NDArray[np.float64]: ...
    def state_hash(self, i: int) -> str: ...
    def image(self, i: int) -> npt.NDArray[np.uint8]: ...
