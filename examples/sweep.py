"""A sweep into a DataFrame: Test 8's collisions and clearance over the
leader link's strength and two track-log versions, two seeds a point.

Run from the repository: python examples/sweep.py
"""

import formica

table = formica.sweep(
    "worlds/test8.toml",
    {"potential.leader.xi": [0.1, 0.4, 1.6], "tracking.mode": ["v1", "v2"]},
    seeds=2,
    steps=3000,
)
summary = table.groupby(["potential.leader.xi", "tracking.mode"])[
    ["robot_collisions", "min_obstacle_clearance_m", "final_energy"]
].mean()
print(summary.to_string())
