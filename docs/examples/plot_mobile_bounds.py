"""
Full and causal bounds over time
================================

The paper's road (here 2 vehicles per lane, 60 steps of 100 ms) with its
coarse initial fix: the causal (filtering) bound uses only the measurements up
to each step, the full (smoothing) bound all of them. See :doc:`/guide/mobile`.
"""

import numpy as np
from matplotlib.figure import Figure

from crlb.vehicular import Scenario, scenario_bounds, simulate

sim = simulate(Scenario(n_steps=60, vehicles_per_lane=2), rng=1)
b = scenario_bounds(sim)
t = np.arange(b.full_rmse.shape[0]) * sim.scenario.dt

fig = Figure(figsize=(6.5, 4), layout="constrained")
ax = fig.subplots()
ax.plot(t, np.median(b.causal_rmse, axis=1), label="causal (filtering) CRLB")
ax.plot(t, np.median(b.full_rmse, axis=1), label="full (smoothing) CRLB")
ax.set(xlabel="time [s]", ylabel="median RMSE bound over vehicles [m]")
ax.legend()
