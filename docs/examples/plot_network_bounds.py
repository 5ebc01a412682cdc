"""
Per-agent bounds of a random network
====================================

A random deployment of the paper's kind (400 agents, 5% anchors, links within
87 m in a 1 km square: mean degree 10) with the paper's LOS/NLOS ranging
noise, each agent coloured by its RMSE bound. A few agents always have too few
links, or links along one line: their bound is infinite (red crosses), and
``allow_singular=True`` reports them instead of raising. See
:doc:`/guide/static`.
"""

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

import crlb

G = crlb.random_network(400, 20, radius=87.0, size=1000.0, rng=2)
noise = crlb.los_nlos(0.5, crlb.Gaussian(1.0), crlb.ExGaussian(1.0, tau=5.0))
b = crlb.network_bounds(G, noise, allow_singular=True)
print(f"{int((~b.localizable).sum())} of {len(b.agents)} agents cannot be localized")

pos = {node: np.asarray(data["pos"]) for node, data in G.nodes(data=True)}
agents = np.array([pos[a] for a in b.agents])
anchors = np.array([pos[a] for a in crlb.anchors(G)])

fig = Figure(figsize=(6.5, 5.5), layout="constrained")
ax = fig.subplots()
ax.add_collection(LineCollection([(pos[u], pos[v]) for u, v in G.edges], color="0.85", lw=0.5))
ok = b.localizable
sc = ax.scatter(
    *agents[ok].T, c=b.rmse[ok], cmap="viridis", s=18, vmax=np.quantile(b.rmse[ok], 0.95)
)
ax.scatter(*agents[~ok].T, marker="x", color="tab:red", label="not localizable")
ax.scatter(*anchors.T, marker="^", color="k", label="anchor")
fig.colorbar(sc, ax=ax, label="RMSE bound [m]")
ax.set(xlabel="x [m]", ylabel="y [m]", aspect="equal")
ax.legend(loc="upper right")
