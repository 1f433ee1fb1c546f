"""formica.env: the PettingZoo and Gymnasium checkers pass, an episode is
the same from the same seed and actions, forces move robots as forces do,
and the vector of worlds steps each world as the single environment does."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import formica
from formica.env import FormationEnv, LeaderEnv, VectorFormationEnv


def test_formation_env_passes_pettingzoos_parallel_api_test():
    env = FormationEnv("worlds/test11.toml", max_steps=40)
    parallel_api_test(env, num_cycles=60)
    assert env.possible_agents == [f"robot_{i}" for i in range(env.worlds.robots_per_world)]


def test_formation_env_builds_from_a_scenario_with_defaults():
    env = FormationEnv("worlds/test11.toml")
    obs, infos = env.reset(seed=1)
    assert set(obs) == set(env.agents) and all(infos[a] == {} for a in env.agents)
    space = env.observation_space("robot_0")
    assert all(o.shape == space.shape and o.dtype == np.float64 for o in obs.values())
    assert env.action_space("robot_0").high[0] == formica.Simulation("worlds/test11.toml").get("robot.f_max")
    lay = env.layout
    o = obs["robot_0"]
    assert o[lay["rays"]].shape[0] == env.worlds.ray_count
    assert o[lay["neighbours"]].shape[0] == 5 * env.neighbours
    sim = formica.Simulation("worlds/test11.toml")
    assert np.allclose(o[lay["position"]], sim.positions[1]), "a holonomic robot's control point is its centre"


def test_leader_env_passes_gymnasiums_env_checker():
    env = LeaderEnv("worlds/test11.toml", max_steps=30)
    check_env(env, skip_render_check=True)


def random_episode(env: FormationEnv, seed: int, steps: int):
    obs, _ = env.reset(seed=seed)
    for a in env.possible_agents:
        env.action_space(a).seed(seed)
    trace = []
    for _ in range(steps):
        actions = {a: env.action_space(a).sample() for a in env.agents}
        obs, rewards, term, trunc, _ = env.step(actions)
        trace.append((np.stack([obs[a] for a in env.possible_agents]), np.array([rewards[a] for a in env.possible_agents])))
    return trace


def test_an_episode_is_reproducible_from_its_seed():
    # Test 5 has random forces, so the seed matters.
    env = FormationEnv("worlds/test5.toml", max_steps=100)
    one = random_episode(env, 7, 25)
    two = random_episode(env, 7, 25)
    other = random_episode(env, 8, 25)
    for (o1, r1), (o2, r2) in zip(one, two):
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2)
    assert any(not np.array_equal(a[0], b[0]) for a, b in zip(one, other))


def test_forces_move_robots_as_forces_do():
    env = FormationEnv("worlds/test8.toml", substeps=1, max_steps=1000)
    obs, _ = env.reset(seed=0)
    lay = env.layout
    still = {a: np.zeros(2) for a in env.agents}
    obs2, *_ = env.step(still)
    for a in env.agents:
        assert np.allclose(obs2[a][lay["velocity"]], 0.0), "no force, no noise: at rest"
    push = {a: np.array([8.0, 0.0]) for a in env.agents}
    for _ in range(20):
        obs3, rewards, *_ = env.step(push)
    for a in env.agents:
        v = obs3[a][lay["velocity"]]
        assert v[0] > 0.0 and v[1] == 0.0, f"{a}: pushed east, moving {v}"


def test_rewards_follow_their_weights():
    calm = FormationEnv("worlds/test8.toml", max_steps=50, reward_weights={"formation": 0.0, "collision": 0.0, "progress": 0.0})
    calm.reset(seed=0)
    _, rewards, *_ = calm.step({a: calm.action_space(a).sample() for a in calm.agents})
    assert all(r == 0.0 for r in rewards.values())
    custom = FormationEnv("worlds/test8.toml", max_steps=50, reward_fn=lambda obs, act, r: np.full(len(r), 3.0))
    custom.reset(seed=0)
    _, rewards, *_ = custom.step({a: np.zeros(2) for a in custom.agents})
    assert all(r == 3.0 for r in rewards.values())


def test_the_vector_of_worlds_steps_each_world_as_the_single_env():
    single = FormationEnv("worlds/test5.toml", max_steps=5)
    vector = VectorFormationEnv("worlds/test5.toml", 4, max_steps=5)
    obs, _ = single.reset(seed=3)
    batch, _ = vector.reset(seed=3)
    n = vector.robots
    assert batch.shape == (4, n, single.observation_space("robot_0").shape[0])
    assert np.array_equal(batch[0], np.stack([obs[a] for a in single.possible_agents]))
    rng = np.random.default_rng(0)
    for k in range(5):
        a = rng.uniform(-10, 10, size=(4, n, 2))
        obs, rewards, term, trunc, _ = single.step({f"robot_{i}": a[0, i] for i in range(n)})
        batch, brew, bterm, btrunc, infos = vector.step(a)
        assert brew.shape == (4, n) and bterm.shape == (4,) and btrunc.shape == (4,)
        assert np.array_equal(brew[0], np.array([rewards[f"robot_{i}"] for i in range(n)]))
        if k < 4:
            assert np.array_equal(batch[0], np.stack([obs[f"robot_{i}"] for i in range(n)]))
    assert btrunc.all() and "final_observation" in infos
    assert np.array_equal(infos["final_observation"][0], np.stack([obs[f"robot_{i}"] for i in range(n)]))
    assert (vector.worlds.episode_steps == 0).all(), "every world started again"


def test_bad_actions_and_options_are_refused():
    vector = VectorFormationEnv("worlds/test8.toml", 2)
    vector.reset(seed=0)
    with pytest.raises(ValueError):
        vector.step(np.zeros((3, vector.robots, 2)))
    with pytest.raises(ValueError):
        FormationEnv("worlds/test8.toml", render_mode="human")
    with pytest.raises(ValueError):
        formica.Worlds("worlds/test8.toml", 0)
    with pytest.raises(formica.SettingError):
        FormationEnv("worlds/test8.toml", potential__leader__zeta=1.0)
    with pytest.raises(formica.LinkError):
        FormationEnv(formica.Simulation("worlds/test8.toml").save_link())
    env = FormationEnv("worlds/test8.toml", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


def test_a_batch_is_bounded_by_its_pixels_and_robots():
    # 10 000 robots a world against the core's 2 000 000: 200 worlds (the
    # 2000 × 1300-pixel grids would allow 412).
    with pytest.raises(formica.LimitError) as e:
        formica.Worlds("worlds/swarm.toml", 201)
    assert "10000 robots" in str(e.value) and "so 200 of these" in str(e.value)
