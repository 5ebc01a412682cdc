"""
The anchor law against the exact computation
============================================

Theorem 2 predicts ``Tr(F~^-1)`` after adding ``M~`` random anchors. On a
torus it approaches the exact mean as ``M~`` grows; in a square the boundary
keeps it optimistic whatever ``M~``. Small sizes here (100 deployments of 20
agents); the full-size figure is in :doc:`/guide/scaling`.
"""

import numpy as np
from matplotlib.figure import Figure

import crlb
from crlb.scaling import anchor_trials

levels = np.array([10, 30, 100, 300, 1000])
fig = Figure(figsize=(9, 3.6), layout="constrained")
ax_tr, ax_gap = fig.subplots(1, 2)
for torus, rho, label in [
    (True, crlb.rho_torus(30.0, 100.0), "torus"),
    (False, crlb.rho_square(30.0, 100.0), "square"),
]:
    t = anchor_trials(20, 6, 30.0, 100.0, levels, torus=torus, n_deployments=100, rng=1)
    s = t.summary(rho)
    ax_tr.errorbar(levels, s.exact_mean, 2 * s.exact_se, fmt="o", label=f"exact, {label}")
    ax_tr.plot(levels, s.law_mean, "--", label=f"law, {label}")
    ax_gap.errorbar(levels, 100 * s.rel_gap, 200 * s.rel_gap_se, fmt="o-", label=label)
    print(label, "relative gap of the law [%]:", np.round(100 * s.rel_gap, 1))
ax_tr.set(xscale="log", yscale="log", xlabel="new anchors M~", ylabel="Tr(F~^-1) [m^2]")
ax_tr.legend()
ax_gap.axhline(0.0, color="k", lw=0.8)
ax_gap.set(xscale="log", xlabel="new anchors M~", ylabel="law - exact [%]")
ax_gap.legend()
