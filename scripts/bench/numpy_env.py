"""The environment's step in pure numpy, for the benchmark of formica.env
(scripts/bench/env_throughput.py): the stages of Formica's step for
holonomic robots — the leader along its route,
the one-way links to the leader and the vehicle links between every pair
(the thesis' potentials: f = ξ(q² − d0³/q) for the log shape, ξ(q − d0) for
the spring), the range sensors marched ray by ray over the obstacle grid,
their repulsion (eq. 3.3), dissipation, random forces, the clamp to f_max
and the semi-implicit Euler step with v_max — vectorised over the robots,
as a numpy environment would be written.

It is the same work, not the same bits: the core's cell lists, its
track log and its link breaking are left out (each makes the core's step
cheaper or costlier by a little), so the comparison is of like with like
in cost, and no trajectory is compared. (scripts/bench/numpy_step.py is
the peer of `formica bench`: the pair forces alone, without sensors.)
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np


def link_force(
    kind: str, xi: float, d0: float, d1: float, q: np.ndarray, bump: Optional[float] = None
) -> np.ndarray:
    """Force magnitude f(q) of a link (positive attracts), zero beyond d1;
    with `bump` (its start as a fraction of d1) eased to zero from there."""
    q = np.maximum(q, 1e-6)
    if kind == "log":
        f = xi * (q * q - d0**3 / q)
    elif kind == "spring":
        f = xi * (q - d0)
    else:
        f = xi * np.sign(q - d0)
    if bump is not None:
        a = bump * d1
        t = np.clip((q - a) / (d1 - a), 0.0, 1.0)
        f = f * 0.5 * (1.0 + np.cos(np.pi * t))
    return np.where(q <= d1, f, 0.0)


class NumpyFormation:
    """One world of holonomic robots, stepped with numpy."""

    def __init__(
        self,
        occupancy: np.ndarray,
        meters_per_pixel: float,
        leader: Sequence[float],
        robots: np.ndarray,
        params: Dict[str, Any],
        seed: int = 0,
    ) -> None:
        self.occ = occupancy.astype(bool)
        self.mpp = meters_per_pixel
        self.leader = np.array(leader, dtype=np.float64)
        self.x = np.array(robots, dtype=np.float64).reshape(-1, 2)
        self.v = np.zeros_like(self.x)
        self.p = params
        self.rng = np.random.default_rng(seed)
        self.path = [np.array(w, dtype=np.float64) for w in params["leader"]["path"]]
        self.next = 0
        ob = params["obstacles"]
        angles = np.radians(np.array(ob["sensor_angles_deg"], dtype=np.float64))
        self.dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # R × 2
        self.range = ob["sensor_range"]
        # Samples half a pixel apart along each ray, from the body's edge.
        self.samples = np.arange(0.0, self.range + 1e-12, 0.5 * meters_per_pixel)

    def _drive_leader(self, dt: float) -> None:
        speed = self.p["leader"]["speed"]
        if self.next >= len(self.path) or speed <= 0:
            return
        to = self.path[self.next] - self.leader
        d = float(np.hypot(*to))
        step = speed * dt
        if d <= step:
            self.leader = self.path[self.next].copy()
            self.next += 1
        else:
            self.leader = self.leader + to / d * step

    def _sense(self) -> Tuple[np.ndarray, np.ndarray]:
        """Each ray's reading (metres from the body's edge) and whether it hit."""
        radius = self.p["robot"]["radius"]
        h, w = self.occ.shape
        origins = self.x[:, None, :] + radius * self.dirs[None, :, :]  # N × R × 2
        pts = origins[:, :, None, :] + self.samples[None, None, :, None] * self.dirs[None, :, None, :]
        col = np.floor(pts[..., 0] / self.mpp).astype(np.int64)
        row = h - 1 - np.floor(pts[..., 1] / self.mpp).astype(np.int64)
        inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
        blocked = np.ones(col.shape, dtype=bool)
        blocked[inside] = self.occ[row[inside], col[inside]]
        hit = blocked.any(axis=2)
        first = np.argmax(blocked, axis=2)
        dist = np.where(hit, self.samples[first], self.range)
        return dist, hit

    def step(self) -> None:
        p = self.p
        rob, pot, ob = p["robot"], p["potential"], p["obstacles"]
        dt = p["dt"]
        self._drive_leader(dt)
        kind = pot["kind"]
        # Vehicle links, every pair.
        diff = self.x[:, None, :] - self.x[None, :, :]
        q = np.hypot(diff[..., 0], diff[..., 1])
        np.fill_diagonal(q, np.inf)
        veh = pot["vehicle"]
        bump = pot.get("bump_a_fraction")
        f = link_force(kind, veh["xi"], veh["d0"], veh["d1"], q, bump)
        force = -np.sum((f / q)[..., None] * diff, axis=1)
        # The one-way link to the leader.
        dl = self.x - self.leader
        ql = np.hypot(dl[:, 0], dl[:, 1])
        lead = pot["leader"]
        fl = link_force(kind, lead["xi"], lead["d0"], lead["d1"], ql, bump)
        force -= (fl / np.maximum(ql, 1e-6))[:, None] * dl
        # Sensors and repulsion (eq. 3.3).
        dist, hit = self._sense()
        d_l = ob["d_l"]
        d = np.maximum(dist, 1e-3)
        mag = np.where(hit & (dist <= d_l), ob["eta"] * (1.0 / d - 1.0 / d_l) / (d * d), 0.0)
        force -= mag @ self.dirs
        # Dissipation and the random force.
        force -= rob["kappa"] * self.v
        lo, hi = p["noise"]["force"]
        if lo != 0.0 or hi != 0.0:
            force += self.rng.uniform(lo, hi, size=force.shape)
        # The clamp, then semi-implicit Euler with v_max.
        n = np.hypot(force[:, 0], force[:, 1])[:, None]
        force *= np.minimum(1.0, rob["f_max"] / np.maximum(n, 1e-300))
        self.v += force / rob["mass"] * dt
        s = np.hypot(self.v[:, 0], self.v[:, 1])[:, None]
        self.v *= np.minimum(1.0, rob["v_max"] / np.maximum(s, 1e-300))
        self.x += self.v * dt


def from_simulation(sim: Any, occupancy: np.ndarray, seed: int = 0) -> NumpyFormation:
    """A numpy world with a formica.Simulation's start, grid and parameters."""
    params = sim.parameters()
    pos = sim.positions
    return NumpyFormation(occupancy, params["meters_per_pixel"], pos[0], pos[1:], params, seed)


def occupancy_of(pixels: np.ndarray) -> np.ndarray:
    """Obstacle pixels of an RGB(A) bitmap in the thesis' convention (black)."""
    rgb = pixels[..., :3].astype(np.int64)
    return (rgb.max(axis=-1) < 64)


def swarm_pixels(robots: int, spacing_px: int = 10, margin_px: int = 20) -> np.ndarray:
    """A free world with `robots` robots on a square grid and the leader east of them."""
    side = math.ceil(math.sqrt(robots))
    w = 2 * margin_px + spacing_px * side + 60
    h = 2 * margin_px + spacing_px * side
    px = np.full((h, w, 3), 255, dtype=np.uint8)
    px[0, :] = px[-1, :] = 0
    px[:, 0] = px[:, -1] = 0
    k = 0
    for r in range(side):
        for c in range(side):
            if k == robots:
                break
            px[margin_px + r * spacing_px, margin_px + c * spacing_px] = (0, 255, 0)
            k += 1
    px[h // 2, w - margin_px] = (255, 0, 0)
    return px


def main(argv: Optional[Sequence[str]] = None) -> None:
    """Times the numpy step alone on Test 11: `python numpy_env.py [STEPS]`."""
    import sys
    import time

    import matplotlib.image as mpimg

    import formica

    args = list(sys.argv[1:] if argv is None else argv)
    steps = int(args[0]) if args else 200
    sim = formica.Simulation("worlds/test11.toml", record=False)
    world = from_simulation(sim, occupancy_of((mpimg.imread("worlds/u-trap.png") * 255).astype(np.uint8)))
    t = time.perf_counter()
    for _ in range(steps):
        world.step()
    dt = time.perf_counter() - t
    print(f"numpy: {steps * sim.robots / dt:.0f} robot-steps/s on Test 11 ({sim.robots} robots)")


if __name__ == "__main__":
    main()
