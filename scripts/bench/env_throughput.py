#!/usr/bin/env python3
"""Environment throughput: formica.env's batch of worlds (Rust, rayon, the
GIL released) against the same step in pure numpy (numpy_env.py), on Test
11 and a 100-robot swarm, for 1, 16 and 256 worlds, in one run.

    python3 scripts/bench/env_throughput.py [--seconds S] [--json OUT] [--smoke]

Each environment step is `--substeps` core steps (default 10) under one
action (zero forces). numpy steps its worlds one after another, as a
Gymnasium SyncVectorEnv of numpy environments would. Prints a Markdown
table: environment steps per second, robot-steps per second, and
formica's speed over numpy's per robot-step. --smoke takes one step of
each, to show the script runs (its numbers mean nothing).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

# numpy's BLAS threads spin between calls and take the cores the batch of
# worlds runs on; the numpy step has nothing for them to do (one matrix
# product of R columns), so neither side loses by their absence.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy_env  # noqa: E402

import formica  # noqa: E402


def timed(step, least_seconds: float, least_calls: int) -> float:
    """Calls per second of `step`, over at least the given time and calls."""
    step()  # warm-up
    calls, start = 0, time.perf_counter()
    while True:
        step()
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= least_seconds and calls >= least_calls:
            return calls / elapsed


#: worlds/swarm.toml's parameters (a short-range V_I3 with its bump, a weak
#: pull to the leader) on a square of robots a metre apart.
SWARM = """name = "swarm-{robots}"
world = "{png}"
dt = 0.02
steps = 1500
[robot]
f_max = 40.0
v_max = 4.0
kappa = 1.0
[potential]
kind = "log"
bump_a_fraction = 0.7
leader = {{ xi = 0.0003, d0 = 10.0, d1 = 400.0 }}
vehicle = {{ xi = 2.0, d0 = 1.5, d1 = 2.0 }}
"""


def scenarios(folder: Path):
    """(label, formica scenario argument, occupancy grid) of each world."""
    import matplotlib.image as mpimg

    u_trap = (mpimg.imread("worlds/u-trap.png")[..., :3] * 255).astype(np.uint8)
    swarm = numpy_env.swarm_pixels(100)
    png = folder / "swarm-100.png"
    mpimg.imsave(png, swarm)
    return [
        ("Test 11", "worlds/test11.toml", numpy_env.occupancy_of(u_trap)),
        ("swarm", SWARM.format(robots=100, png=png), numpy_env.occupancy_of(swarm)),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--substeps", type=int, default=10)
    ap.add_argument("--worlds", default="1,16,256")
    ap.add_argument("--json")
    ap.add_argument("--smoke", action="store_true")
    args = ap.parse_args()
    counts = [int(x) for x in args.worlds.split(",")]
    seconds, calls = (0.0, 1) if args.smoke else (args.seconds, 3)
    if args.smoke:
        counts = [1, 2]
    rows = []
    folder = Path(tempfile.mkdtemp(prefix="formica-bench-"))
    for label, scenario, occupancy in scenarios(folder):
        for b in counts:
            worlds = formica.Worlds(scenario, b, substeps=args.substeps)
            worlds.reset(1)
            n = worlds.robots_per_world
            zero = np.zeros((b, n, 2))
            ours = timed(lambda: worlds.step(zero), seconds, calls) * b
            sim = formica.Simulation(scenario, record=False)
            numpy_worlds = [numpy_env.from_simulation(sim, occupancy, seed=k) for k in range(b)]

            def numpy_step():
                for w in numpy_worlds:
                    for _ in range(args.substeps):
                        w.step()

            theirs = timed(numpy_step, seconds, 1 if args.smoke else 2) * b
            rows.append(
                {
                    "world": f"{label} ({n} robots)",
                    "robots": n,
                    "worlds": b,
                    "formica_env_steps_per_s": ours,
                    "numpy_env_steps_per_s": theirs,
                    "formica_robot_steps_per_s": ours * n * args.substeps,
                    "numpy_robot_steps_per_s": theirs * n * args.substeps,
                    "speedup": ours / theirs,
                }
            )
            print(f"{label} ({n} robots), {b} worlds: {ours:.0f} vs {theirs:.1f} env steps/s", file=sys.stderr)
    print(f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
          f"numpy {np.__version__}, substeps {args.substeps}\n")
    print("| world | worlds | formica env steps/s | numpy env steps/s | formica robot-steps/s | numpy robot-steps/s | × numpy |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['world']} | {r['worlds']} | {r['formica_env_steps_per_s']:,.0f} | {r['numpy_env_steps_per_s']:,.1f} "
            f"| {r['formica_robot_steps_per_s']:,.0f} | {r['numpy_robot_steps_per_s']:,.0f} | {r['speedup']:.0f} |"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
