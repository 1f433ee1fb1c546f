"""Environments for learning controllers on Formica's worlds.

* ``FormationEnv`` — a PettingZoo ``ParallelEnv``: every follower is an
  agent; its action is its control force in newtons (bounded by f_max); its
  observation is what that robot can know (its state, its range readings,
  its attraction point, the neighbours within radio range).
* ``LeaderEnv`` — a Gymnasium ``Env``: one agent drives the leader (its
  velocity in m/s); the followers run the scenario's own law.
* ``VectorFormationEnv`` — B worlds of ``FormationEnv`` stepped together in
  Rust on every core, arrays with a leading world axis, for throughput.

Each is built from a scenario as ``formica.Simulation`` is
(``FormationEnv("worlds/test11.toml")``), with the same dotted ``**sets``.
The world is the core's, bit for bit: the forces an agent gives go through
the same random force, safety filter (``safety.filter``), clamp and
integrator as any law's. An episode is a function of its seed and its
actions: the same seed and actions give the same episode.

Rewards (per agent, per environment step) add, with ``reward_weights``:
``progress`` × metres gained towards the target (the scenario's goal, else
the robot's attraction point; the leader's agent: the followers' centroid
towards the goal), − ``formation`` × mean |distance − d0| to the neighbours
within range, − ``collision`` per robot touching a robot or an obstacle.
Defaults 1, 1 and 10. ``reward_fn(observations, actions, rewards)`` may
replace them: it gets the arrays and returns the rewards.

An episode ends (terminated) when every follower is inside the goal, or
the run halts; it is truncated after ``max_steps`` environment steps
(default: the scenario's ``steps`` over ``substeps``). Each environment
step is ``substeps`` core steps (default 10) under one action.
"""

from __future__ import annotations

import functools
from typing import Any, Callable, Dict, Optional

import numpy as np

from formica._formica import Worlds

try:  # The environments need these; the rest of formica does not.
    import gymnasium
    from gymnasium import spaces
    from pettingzoo import ParallelEnv
except ImportError as missing:  # pragma: no cover - said when used
    raise ImportError(
        "formica.env needs gymnasium and pettingzoo: pip install 'formica[env]'"
    ) from missing

__all__ = ["FormationEnv", "LeaderEnv", "VectorFormationEnv", "follower_layout", "leader_layout"]

RewardFn = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def follower_layout(rays: int, neighbours: int) -> Dict[str, slice]:
    """Where each quantity sits in a follower's observation (metres, m/s, rad)."""
    at = 9 + rays
    return {
        "position": slice(0, 2),
        "velocity": slice(2, 4),
        "heading": slice(4, 5),
        "attraction": slice(5, 7),  # attraction point − position
        "leader_velocity": slice(7, 9),
        "rays": slice(9, at),  # metres from the body's edge; the range on a miss
        "neighbours": slice(at, at + 5 * neighbours),  # dx, dy, dvx, dvy, present
    }


def leader_layout(rays: int) -> Dict[str, slice]:
    """Where each quantity sits in the leader's observation."""
    return {
        "position": slice(0, 2),
        "velocity": slice(2, 4),
        "centroid": slice(4, 6),  # followers' centroid − leader
        "spread": slice(6, 7),  # RMS distance of the followers to their centroid
        "goal": slice(7, 9),  # goal centre − leader (zeros without a goal)
        "tracking": slice(9, 10),  # share of followers on the track log
        "in_goal": slice(10, 11),
        "touching": slice(11, 12),
        "rays": slice(12, 12 + rays),
    }


def _seed_from(rng: np.random.Generator) -> int:
    return int(rng.integers(0, 2**63 - 1))


class FormationEnv(ParallelEnv):
    """Every follower of a scenario an agent, its action its force (N)."""

    metadata = {"name": "formica_formation_v0", "render_modes": ["rgb_array"], "is_parallelizable": True}

    def __init__(
        self,
        scenario: Any,
        *,
        substeps: int = 10,
        neighbours: int = 6,
        max_steps: Optional[int] = None,
        reward_weights: Optional[Dict[str, float]] = None,
        reward_fn: Optional[RewardFn] = None,
        render_mode: Optional[str] = None,
        base: Any = None,
        **sets: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        self.worlds = Worlds(
            scenario,
            1,
            mode="followers",
            substeps=substeps,
            neighbours=neighbours,
            max_steps=max_steps,
            reward_weights=reward_weights,
            base=base,
            **sets,
        )
        self.render_mode = render_mode
        self.reward_fn = reward_fn
        self.neighbours = neighbours
        n = self.worlds.robots_per_world
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agents = []
        self.layout = follower_layout(self.worlds.ray_count, neighbours)
        self._rng = np.random.default_rng()
        self._obs: Optional[np.ndarray] = None

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Box:
        size = self.worlds.observation_size
        return spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Box:
        f = self.worlds.f_max
        return spaces.Box(-f, f, shape=(2,), dtype=np.float64)

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        obs = self.worlds.reset(_seed_from(self._rng))[0]
        self._obs = obs
        self.agents = list(self.possible_agents)
        return ({a: obs[i].copy() for i, a in enumerate(self.agents)}, {a: {} for a in self.agents})

    def step(self, actions: Dict[str, Any]):
        n = len(self.possible_agents)
        forces = np.zeros((1, n, 2))
        for i, a in enumerate(self.possible_agents):
            if a in actions:
                forces[0, i] = np.asarray(actions[a], dtype=np.float64).reshape(2)
        obs, rewards, terminated, truncated = self.worlds.step(forces)
        obs, rewards = obs[0], rewards[0]
        if self.reward_fn is not None:
            rewards = np.asarray(self.reward_fn(obs, forces[0], rewards), dtype=np.float64).reshape(n)
        self._obs = obs
        live = list(self.agents)
        index = {a: i for i, a in enumerate(self.possible_agents)}
        term, trunc = bool(terminated[0]), bool(truncated[0])
        out = (
            {a: obs[index[a]].copy() for a in live},
            {a: float(rewards[index[a]]) for a in live},
            {a: term for a in live},
            {a: trunc for a in live},
            {a: {} for a in live},
        )
        if term or trunc:
            self.agents = []
        return out

    def state(self) -> np.ndarray:
        """Every body's centre, leader first, flattened."""
        return self.worlds.positions(0).reshape(-1)

    def render(self):
        if self.render_mode == "rgb_array":
            return self.worlds.image(0)
        return None

    def close(self) -> None:
        pass


class LeaderEnv(gymnasium.Env):
    """One agent drives the leader (m/s); the followers keep their law."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        scenario: Any,
        *,
        substeps: int = 10,
        max_steps: Optional[int] = None,
        reward_weights: Optional[Dict[str, float]] = None,
        reward_fn: Optional[RewardFn] = None,
        render_mode: Optional[str] = None,
        base: Any = None,
        **sets: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        self.worlds = Worlds(
            scenario,
            1,
            mode="leader",
            substeps=substeps,
            max_steps=max_steps,
            reward_weights=reward_weights,
            base=base,
            **sets,
        )
        self.render_mode = render_mode
        self.reward_fn = reward_fn
        v = self.worlds.leader_speed
        self.action_space = spaces.Box(-v, v, shape=(2,), dtype=np.float64)
        size = self.worlds.observation_size
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
        self.layout = leader_layout(size - 12)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        obs = self.worlds.reset(_seed_from(self.np_random))[0]
        return obs.copy(), {}

    def step(self, action: Any):
        a = np.asarray(action, dtype=np.float64).reshape(1, 2)
        obs, rewards, terminated, truncated = self.worlds.step(a)
        reward = rewards[0, 0]
        if self.reward_fn is not None:
            reward = np.asarray(self.reward_fn(obs, a, rewards), dtype=np.float64).reshape(-1)[0]
        return obs[0].copy(), float(reward), bool(terminated[0]), bool(truncated[0]), {}

    def render(self):
        if self.render_mode == "rgb_array":
            return self.worlds.image(0)
        return None


class VectorFormationEnv:
    """B worlds of ``FormationEnv`` in one call: observations B × robots ×
    values, actions B × robots × 2 (N), rewards B × robots, and flags per
    world. A world whose episode ends starts its next one in the same call
    (its last observation in ``infos["final_observation"]``)."""

    metadata = {"autoreset_mode": "same-step"}

    def __init__(
        self,
        scenario: Any,
        num_envs: int,
        *,
        substeps: int = 10,
        neighbours: int = 6,
        max_steps: Optional[int] = None,
        reward_weights: Optional[Dict[str, float]] = None,
        base: Any = None,
        **sets: Any,
    ) -> None:
        self.worlds = Worlds(
            scenario,
            num_envs,
            mode="followers",
            substeps=substeps,
            neighbours=neighbours,
            max_steps=max_steps,
            reward_weights=reward_weights,
            base=base,
            **sets,
        )
        self.num_envs = num_envs
        self.robots = self.worlds.robots_per_world
        size = self.worlds.observation_size
        f = self.worlds.f_max
        self.single_observation_space = spaces.Box(-np.inf, np.inf, shape=(self.robots, size), dtype=np.float64)
        self.single_action_space = spaces.Box(-f, f, shape=(self.robots, 2), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(num_envs, self.robots, size), dtype=np.float64)
        self.action_space = spaces.Box(-f, f, shape=(num_envs, self.robots, 2), dtype=np.float64)
        self.layout = follower_layout(self.worlds.ray_count, neighbours)
        self._rng = np.random.default_rng()

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts every world; world k's random forces from the k-th seed drawn."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        return self.worlds.reset(_seed_from(self._rng)), {}

    def step(self, actions: np.ndarray):
        a = np.ascontiguousarray(actions, dtype=np.float64)
        obs, rewards, terminated, truncated = self.worlds.step(a)
        infos: Dict[str, Any] = {}
        done = np.logical_or(terminated, truncated)
        if done.any():
            final = obs.copy()
            for k in np.flatnonzero(done):
                self.worlds.reset(_seed_from(self._rng), int(k))
            obs = self.worlds.observe()
            infos = {"final_observation": final, "_final_observation": done}
        return obs, rewards, terminated, truncated, infos

    def close(self) -> None:
        pass
