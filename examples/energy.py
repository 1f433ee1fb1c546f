"""Test 11 from Python: run the U trap, plot the formation's energy.

Run from the repository: python examples/energy.py [OUT.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import formica

sim = formica.Simulation("worlds/test11.toml")
times, energy = [], []
while sim.steps < 12000:
    sim.step(20)
    times.append(sim.time)
    energy.append(sim.energy())
plt.plot(times, energy)
plt.xlabel("time (s)")
plt.ylabel("energy (J)")
plt.title(f"{sim.name}: trajectory hash {sim.trajectory_hash}")
plt.savefig(sys.argv[1] if len(sys.argv) > 1 else "test11-energy.png", dpi=120)
print(sim.metrics()["trajectory_hash"])
