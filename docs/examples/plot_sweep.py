"""
A Monte Carlo study with the sweep engine
=========================================

The mean of ``n`` Gaussian samples is an efficient estimator: its mean squared
error equals the CRLB ``sigma^2/n``. One :func:`crlb.sweep.run_sweep` call
over a grid of ``n`` and ``sigma`` (1000 replicates per point, seeded per
unit), reduced by :func:`crlb.sweep.summarize`. See :doc:`/guide/sweeps`.
"""

import numpy as np
from matplotlib.figure import Figure

from crlb.sweep import gaussian_mean_task, run_sweep, summarize

n = [2, 4, 8, 16, 32, 64]
ds = run_sweep(gaussian_mean_task, {"n": n, "sigma": [0.5, 1.0]}, replicates=1000, seed=1,
               workers=1, quiet=True)  # fmt: skip
s = summarize(ds)

fig = Figure(figsize=(6.5, 4), layout="constrained")
ax = fig.subplots()
for sigma in (0.5, 1.0):
    point = s.sel(sigma=sigma)
    ax.errorbar(n, point.sq_error_mean, 2 * point.sq_error_sem, fmt="o",
                label=f"Monte Carlo, sigma = {sigma:g}")  # fmt: skip
    ax.plot(n, sigma**2 / np.asarray(n), "k--", lw=0.8)
ax.set(xscale="log", yscale="log", xlabel="samples n", ylabel="mean squared error")
ax.legend(title="dashed: CRLB sigma^2 / n")
