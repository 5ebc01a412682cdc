"""Full (smoothing) and causal (filtering) CRLB against time on a straight road (Section V).

Scenario, after the paper's Section VI: a straight four-lane road (lanes 4 m
apart), 8 cars per lane at 30 mph (13.4 m/s), the two southern lanes driving
east and the two northern ones west, so the two platoons meet and pass
mid-way. Steps of dt = 100 ms, INS velocity noise sigma_INS = 1 m/s
(displacement noise 0.1 m per step). Cars range to each other within 50 m
with the paper's LOS/NLOS noise (alpha = 0.5, LOS N(0, 1 m^2), NLOS
ex-Gaussian with sigma 1 m and a 5 m exponential tail); static roadside
anchors every 150 m, alternately 8 m south and 20 m north of the road, are
ranged within 30 m (Gaussian, 2 m); the first is placed where the leading
eastbound car reaches it after 5 steps. A car therefore sees an anchor only
now and then. At the first steps no car of the eastbound platoon has seen an
anchor: their causal bound is infinite (the figure shows the mean
over the localizable agents, dotted, there), while the smoother carries the
later fixes back through the INS and is finite throughout.

Top: mean over agents (line) and range over agents (band) of the full and
causal RMSE bounds, wherever all agents are localizable (the mean over the
localizable agents is dotted elsewhere). Bottom: the number of agents with a
finite causal bound, and the number ranging to an anchor at that step.

Run ``python figures/fig_mobile_bounds.py [OUT_DIR] [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np
from matplotlib.figure import Figure

from crlb.mobile import mobile_bounds
from crlb.noise import ExGaussian, Gaussian, los_nlos

from ._common import figure_main, save_figure

DT, SIGMA_INS = 0.1, 1.0  # [s], [m/s]
SPEED = 13.4  # 30 mph [m/s]
LANES = (0.0, 4.0, 8.0, 12.0)  # lane centre lines [m]; the first two drive east
RADIUS, ANCHOR_RADIUS = 50.0, 30.0  # [m]
NOISE = {
    "veh": los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=5.0)),
    "anchor": Gaussian(2.0),
}


def road_graphs(
    n_per_lane: int = 8, n_steps: int = 200, *, spacing: float = 20.0
) -> list[nx.Graph]:
    """One graph per step of the two-platoon road scenario (agents 0..4*n_per_lane-1).

    Parameters
    ----------
    n_per_lane : int
        Cars per lane.
    n_steps : int
        Number of steps of ``DT`` seconds.
    spacing : float
        Distance between consecutive cars of a lane [m].

    Returns
    -------
    list of networkx.Graph
        Cars are nodes ``0..N-1`` (same order at every step), anchors ``"A0"..``.
    """
    span = spacing * (n_per_lane - 1)
    travel = SPEED * DT * n_steps
    length = 2 * span + travel + 20.0
    east = np.array([y < 6.0 for y in LANES])
    x0, y, v = [], [], []
    for j, lane_y in enumerate(LANES):
        start = np.arange(n_per_lane) * spacing + (3.0 * j)
        x0.append(start if east[j] else length - start)
        y.append(np.full(n_per_lane, lane_y))
        v.append(np.full(n_per_lane, SPEED if east[j] else -SPEED))
    x0, y, v = np.concatenate(x0), np.concatenate(y), np.concatenate(v)
    first = span + 3.0 * len(LANES) + ANCHOR_RADIUS + 5 * SPEED * DT  # reached after 5 steps
    ax = np.arange(first, length + 1.0, 150.0)
    anchors = np.column_stack([ax, np.where(np.arange(ax.size) % 2 == 0, -8.0, 20.0)])
    graphs = []
    for t in range(n_steps):
        P = np.column_stack([x0 + v * DT * t, y])
        G = nx.Graph()
        G.add_nodes_from((k, {"pos": (float(P[k, 0]), float(P[k, 1]))}) for k in range(len(P)))
        G.add_nodes_from(
            (f"A{j}", {"pos": (float(a[0]), float(a[1])), "anchor": True})
            for j, a in enumerate(anchors)
        )
        d = np.linalg.norm(P[:, None] - P[None], axis=-1)
        k, m = np.nonzero(np.triu(d <= RADIUS, 1))
        G.add_edges_from(zip(k.tolist(), m.tolist(), strict=True), link_class="veh")
        da = np.linalg.norm(P[:, None] - anchors[None], axis=-1)
        k, j = np.nonzero(da <= ANCHOR_RADIUS)
        G.add_edges_from(
            ((int(a), f"A{b}") for a, b in zip(k, j, strict=True)), link_class="anchor"
        )
        graphs.append(G)
    return graphs


def _band(ax, time, rmse, color, label):
    fin = np.isfinite(rmse)
    allfin = fin.all(axis=1)
    count = np.maximum(fin.sum(axis=1), 1)
    mean_loc = np.where(fin.any(axis=1), np.where(fin, rmse, 0.0).sum(axis=1) / count, np.nan)
    mean = np.where(allfin, mean_loc, np.nan)
    lo = np.where(allfin, np.min(np.where(fin, rmse, np.inf), axis=1), np.nan)
    hi = np.where(allfin, np.max(np.where(fin, rmse, -np.inf), axis=1), np.nan)
    ax.fill_between(time, lo, hi, color=color, alpha=0.2, lw=0)
    ax.plot(time, mean, color=color, lw=1.5, label=label)
    partial = np.where(allfin, np.nan, mean_loc)
    if np.isfinite(partial).any():
        edge = np.flatnonzero(~allfin)[-1] + 1  # join the dotted part to the solid line
        if edge < len(partial):
            partial[edge] = mean_loc[edge]
        ax.plot(time, partial, color=color, lw=1.0, ls=":", label=f"{label}, localizable agents")


def _seeing_anchor(G: nx.Graph) -> int:
    """Number of agents ranging to at least one anchor."""
    anchor = nx.get_node_attributes(G, "anchor")
    return len({u if anchor.get(v) else v for u, v in G.edges if anchor.get(u) or anchor.get(v)})


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Compute both bounds for the road scenario and write the figure as PNG and PDF.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        Small version: 2 cars per lane, 40 steps.

    Returns
    -------
    list of Path
        The PNG and PDF files written.
    """
    graphs = road_graphs(2, 40) if quick else road_graphs(8, 200)
    b = mobile_bounds(graphs, NOISE, sigma_ins=SIGMA_INS, dt=DT)
    time = DT * np.arange(len(graphs))
    seeing = np.array([_seeing_anchor(G) for G in graphs])
    fig = Figure(figsize=(5.5, 4.5) if quick else (7.0, 6.0))
    ax, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    _band(ax, time, b.causal_rmse, "tab:red", "causal (filtering) CRLB")
    _band(ax, time, b.full_rmse, "tab:blue", "full (smoothing) CRLB")
    ax.set_yscale("log")
    ax.set_ylabel("RMSE bound [m]")
    N = len(b.agents)
    ax.set_title(
        f"{N} cars, 2 directions, sigma_INS = {SIGMA_INS:g} m/s, dt = {DT * 1e3:g} ms "
        "(band: range over agents)",
        fontsize=9,
    )
    ax.legend(fontsize=7, frameon=False)
    ax.grid(True, which="both", alpha=0.3)
    ax2.step(
        time,
        b.causal_localizable.sum(axis=1),
        where="mid",
        color="tab:red",
        label="finite causal bound",
    )
    ax2.step(time, seeing, where="mid", color="0.4", label="ranging to an anchor")
    ax2.set_ylim(0, N + 1)
    ax2.set_ylabel("agents")
    ax2.set_xlabel("time [s]")
    ax2.legend(fontsize=7, frameon=False, loc="lower right")
    fig.tight_layout()
    return save_figure(fig, out_dir, "fig_mobile_bounds", draft=quick)


if __name__ == "__main__":
    figure_main(main)
