"""
Motion models: random walk against nearly constant velocity
===========================================================

A car drives at 13.4 m/s past two anchors and loses them for 6 s (steps
30-89 of 100 ms). Its causal (filtering) position bound under three motion
models: the paper's INS random walk (``sigma_INS = 1 m/s``), nearly constant
velocity (white acceleration ``q = 1 m^2/s^3``) with the same INS as velocity
readings, and the same dynamics without INS, which drifts during the outage.
Dashed: the full (smoothing) bound of the NCV model with INS. See
:doc:`/guide/motion`.
"""

import networkx as nx
import numpy as np
from matplotlib.figure import Figure

import crlb
from crlb.motion import constant_velocity

DT = 0.1  # [s]


def step(t):
    G = nx.Graph()
    G.add_node("car", pos=(13.4 * DT * t, 0.0))
    G.add_node("a", pos=(0.0, 30.0), anchor=True)
    G.add_node("b", pos=(120.0, -30.0), anchor=True)
    if not 30 <= t < 90:
        G.add_edges_from([("car", "a"), ("car", "b")])
    return G


graphs = [step(t) for t in range(150)]
noise = crlb.Gaussian(1.0)  # ranging noise [m]
runs = {
    "INS random walk (paper)": crlb.mobile_bounds(graphs, noise, sigma_ins=1.0, dt=DT),
    "NCV + INS velocity readings": crlb.mobile_bounds(
        graphs, noise, motion=constant_velocity(1.0, DT, sigma_ins=1.0)
    ),
    "NCV, no INS": crlb.mobile_bounds(graphs, noise, motion=constant_velocity(1.0, DT)),
}
t = np.arange(len(graphs)) * DT

fig = Figure(figsize=(6.5, 4), layout="constrained")
ax = fig.subplots()
for label, b in runs.items():
    ax.semilogy(t, b.causal_rmse[:, 0], label=label)
ax.semilogy(
    t,
    runs["NCV + INS velocity readings"].full_rmse[:, 0],
    "--",
    color="C1",
    label="NCV + INS, full",
)
ax.axvspan(3.0, 9.0, color="0.9", zorder=0)
ax.set(xlabel="time [s]", ylabel="position RMSE bound [m]", title="anchors lost from 3 s to 9 s")
ax.legend(loc="upper left", fontsize="small")
