"""
What a receiver clock costs the vehicles
========================================

The paper's road (32 vehicles, 50 steps of 100 ms) with its satellites as
ranges (known clocks, the paper) or as pseudoranges with a random-walk
receiver clock per vehicle (``satellite_links="pseudorange"``,
``clock_drift_sigma`` 0.1 m per step). Under the paper's [55, 85] deg mask a
vehicle sees at most one satellite per step, whose pseudorange is spent on
the clock: the bound is that of a road without satellites. Under an open sky
(a 30 deg mask, three satellites per vehicle) the clock is estimated and
costs less. See :doc:`/guide/mobile`.
"""

import numpy as np
from matplotlib.figure import Figure

from crlb.vehicular import Scenario, scenario_bounds, simulate

base = Scenario(n_steps=50)
t = np.arange(base.n_steps) * base.dt
fig = Figure(figsize=(6.5, 4), layout="constrained")
ax = fig.subplots()
for mask, color in (((55.0, 85.0), "C0"), ((30.0, 30.0), "C1")):
    for links, style in (("range", "-"), ("pseudorange", "--")):
        sc = base.replace(mask_deg=mask, satellite_links=links, clock_drift_sigma=0.1)
        b = scenario_bounds(simulate(sc, rng=0))
        what = "known clocks" if links == "range" else "clocks estimated"
        sky = f"{mask[0]:g}" if mask[0] == mask[1] else f"{mask[0]:g}-{mask[1]:g}"
        ax.plot(t, b.full_rmse.mean(axis=1), style, color=color,
                label=f"mask {sky} deg, {what}")  # fmt: skip
none = scenario_bounds(simulate(base.replace(mask_deg=(90.0, 90.0)), rng=0))
ax.plot(t, none.full_rmse.mean(axis=1), ":", color="k", label="no satellites")
ax.set(xlabel="time [s]", ylabel="mean full CRLB over vehicles [m]", yscale="log")
ax.legend()
