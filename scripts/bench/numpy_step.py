#!/usr/bin/env python3
"""The numpy peer of `formica bench`: the thesis' holonomic step (eq. 2.10,
2.11 with V_I3 of eq. 2.20, a static leader link, dissipation, the force and
speed clamps, semi-implicit Euler) vectorised the way a researcher would
write it in an afternoon — the full N × N distance matrix per step, float64.

    python3 scripts/bench/numpy_step.py N [STEPS]

Prints one JSON line: robots, steps, steps_per_s, ns_per_robot_step and
pairs_per_s = N(N−1)·steps/time, the same definitions as `formica bench`.
"""
import json
import sys
import time

import numpy as np


def step(q, v, leader, xi_v, d0_v, d1, xi_l, d0_l, kappa, f_max, v_max, dt):
    d = q[:, None, :] - q[None, :, :]  # N × N × 2, q_i − q_j
    r = np.sqrt((d * d).sum(axis=2))
    np.fill_diagonal(r, np.inf)
    r = np.maximum(r, 1e-6)
    f = xi_v * (r * r - d0_v ** 3 / r)  # V_I3 magnitude, positive attracts
    f[r > d1] = 0.0
    force = -(f / r)[:, :, None] * d
    u = force.sum(axis=1)
    dl = q - leader
    rl = np.maximum(np.sqrt((dl * dl).sum(axis=1)), 1e-6)
    fl = xi_l * (rl * rl - d0_l ** 3 / rl)
    u -= (fl / rl)[:, None] * dl
    u -= kappa * v
    norm = np.sqrt((u * u).sum(axis=1))
    u *= np.minimum(1.0, f_max / np.maximum(norm, 1e-300))[:, None]
    v = v + u * dt
    speed = np.sqrt((v * v).sum(axis=1))
    v *= np.minimum(1.0, v_max / np.maximum(speed, 1e-300))[:, None]
    return q + v * dt, v


def main():
    n = int(sys.argv[1])
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    rng = np.random.default_rng(1)
    side = int(np.ceil(np.sqrt(n)))
    k = np.arange(n)
    q = np.stack([k % side, k // side], axis=1).astype(float) + rng.uniform(-0.2, 0.2, (n, 2))
    v = np.zeros_like(q)
    leader = np.array([side / 2.0, side / 2.0])
    args = dict(xi_v=0.05, d0_v=6.0, d1=100.0, xi_l=0.05, d0_l=6.0, kappa=2.0, f_max=40.0, v_max=6.0, dt=0.01)
    q, v = step(q, v, leader, **args)  # warm-up
    t0 = time.perf_counter()
    for _ in range(steps):
        q, v = step(q, v, leader, **args)
    s = time.perf_counter() - t0
    print(json.dumps({
        "robots": n, "steps": steps, "steps_per_s": steps / s,
        "ns_per_robot_step": s * 1e9 / (steps * n), "pairs_per_s": n * (n - 1) * steps / s,
        "numpy": np.__version__,
    }))


if __name__ == "__main__":
    main()
