"""A random policy in FormationEnv: every robot of Test 11 an agent whose
action is a random force; prints the episode's return per robot.

Run from the repository: python examples/random_policy.py
"""

import numpy as np

from formica.env import FormationEnv

env = FormationEnv("worlds/test11.toml", max_steps=200)
observations, infos = env.reset(seed=42)
returns = dict.fromkeys(env.agents, 0.0)
while env.agents:
    actions = {agent: env.action_space(agent).sample() for agent in env.agents}
    observations, rewards, terminations, truncations, infos = env.step(actions)
    for agent, r in rewards.items():
        returns[agent] += r
print({agent: round(r, 2) for agent, r in returns.items()})
print("mean return", np.mean(list(returns.values())))
