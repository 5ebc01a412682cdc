"""
The cooperative particle filter on a small road
===============================================

The paper's Section VI experiment at a small size (8 vehicles, 200 particles,
20 steps): the filter's error against the full and causal CRLB computed on the
same simulated graphs. The full-size figures are in :doc:`/guide/section6`.
"""

from crlb.plotting import plot_run
from crlb.vehicular import run

metrics = run({"seed": 1, "burn_in": 2, "filter": {"n_particles": 200},
               "scenario": {"n_steps": 20, "vehicles_per_lane": 2}})  # fmt: skip
summary = metrics["summary"]
print(f"filter RMSE {summary['rmse']:.2f} m, causal CRLB {summary['bound_causal_rms']:.2f} m")
fig = plot_run(metrics)
