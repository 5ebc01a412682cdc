"""Design figures: how many anchors for a target accuracy, and where to put them.

Beyond the paper's figures, these answer the question its abstract poses
("How many anchors and what fraction of LOS measurements are needed to
achieve a specified target accuracy?") for a concrete deployment, with the
paper's noise (LOS N(0, 1 m^2), NLOS ex-Gaussian sigma = 1 m, tau = 5 m) and
radius (50 m):

* ``fig_design_curve``: the network RMSE bound sqrt(tr F^-1 / N) met by 90% of
  random deployments against the number of anchors M, by the anchor law
  (Theorem 2, lines) and by exact bounds on random deployments (points with
  95% intervals), with the target and the answers;
* ``fig_design_region``: the feasible region over (alpha, M), i.e. the
  smallest M meeting the target as alpha varies, and the statistic's contour
  map (one Monte Carlo serves every alpha: separation principle);
* ``fig_design_placement``: greedy anchor placement on a grid of candidate
  sites (objective: the worst agent's bound) and the bound map of the chosen
  layout (a new agent anywhere, ranging to the anchors and to the agents,
  whose positions it knows to within their CRLB covariance), next to the
  worst-agent bound against the budget K for greedy and random placements.

Run ``python figures/fig_design.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crlb.bounds import position_bounds
from crlb.design import (
    DesignProblem,
    bound_map,
    deployment_graph,
    design,
    greedy_placement,
    placement_objective,
)
from crlb.fisher import fisher_matrix
from crlb.noise import ExGaussian, Gaussian, los_nlos
from crlb.plotting import plot_bound_map, plot_design, plot_feasible_region, save_figure

from ._common import figure_main

LOS, NLOS = Gaussian(1.0), ExGaussian(1.0, tau=5.0)


def _save(fig, out: Path, name: str) -> list[Path]:
    return save_figure(fig, out, name, bbox_inches="tight")


def design_problem(quick: bool) -> tuple[DesignProblem, dict]:
    """The deployment of the first two figures and the Monte Carlo settings."""
    if quick:
        p = DesignProblem(
            n_agents=10, size=100.0, radius=50.0, target=0.8, alpha=(0.3, 0.6, 0.9),
            los=LOS, nlos=NLOS, reliability=0.8, max_anchors=400,
        )  # fmt: skip
        return p, {"replicates": 20, "n_base": 8, "extra_m": [2, 5, 10, 20, 40, 80]}
    p = DesignProblem(
        n_agents=30, size=200.0, radius=50.0, target=0.5, alpha=(0.1, 0.3, 0.5, 0.7, 0.9),
        los=LOS, nlos=NLOS, reliability=0.9, max_anchors=3000,
    )  # fmt: skip
    extra = sorted({int(m) for m in np.geomspace(2, 1500, 16).round()})
    return p, {"replicates": 200, "n_base": 32, "extra_m": extra}


def placement_panels(quick: bool, seed: int = 3):
    """Greedy placement and the bound map of its layout, and the objective against K."""
    rng = np.random.default_rng(seed)
    L, R, N = (60.0, 30.0, 8) if quick else (200.0, 50.0, 40)
    K = 5 if quick else 12
    agents = rng.uniform(0.0, L, (N, 2))
    n_side = 5 if quick else 9
    c = np.linspace(0.0, L, n_side)
    sites = np.array([(x, y) for x in c for y in c])
    noise = los_nlos(0.5, LOS, NLOS)
    worst = greedy_placement(agents, sites, K, radius=R, objective="worst", noise=noise)
    # random placements of the same budget, for comparison
    n_random = 20 if quick else 200
    rand = np.full((n_random, K), np.inf)
    for t in range(n_random):
        order = rng.permutation(len(sites))
        for k in range(1, K + 1):
            F = fisher_matrix(deployment_graph(agents, sites[order[:k]], R), noise)
            rand[t, k - 1] = placement_objective(
                position_bounds(F, allow_singular=True), "worst", F
            )
    x = y = np.linspace(0.0, L, 61 if quick else 201)
    # a new agent ranging to the anchors and to the agents, whose positions are known only
    # to within their own CRLB covariance (the cooperator model of crlb.design.bound_at)
    Z = bound_map(x, y, worst.sites, radius=R, noise=noise, cooperators=agents,
                  cooperator_std=worst.bounds.covariance)  # fmt: skip
    return {
        "L": L, "R": R, "agents": agents, "sites": sites, "worst": worst,
        "random": rand, "x": x, "y": y, "map": Z, "target": 1.5,
    }  # fmt: skip


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Write the three design figures as PNG and PDF.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        Small version (10 agents, 20 deployments per M, a 5 x 5 site grid).

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    problem, kw = design_problem(quick)
    res = design(problem, seed=0, workers=1 if quick else None, **kw)
    paths = _save(plot_design(res), out, "fig_design_curve")
    paths += _save(plot_feasible_region(res), out, "fig_design_region")
    (out / "fig_design.txt").write_text(res.to_text() + "\n")

    d = placement_panels(quick)
    fig = Figure(figsize=(11.0, 4.6))
    ax1, ax2 = fig.subplots(1, 2)
    plot_bound_map(
        d["x"], d["y"], d["map"], d["worst"].sites, target=d["target"], agents=d["agents"],
        title=f"bound of a new agent; greedy (worst agent) layout of {len(d['worst'].chosen)} "
        f"anchors, R = {d['R']:g} m, alpha = 0.5", ax=ax1,
    )  # fmt: skip
    ax1.scatter(d["sites"][:, 0], d["sites"][:, 1], s=6, c="w", marker="+", label="candidates")
    K = np.arange(1, d["random"].shape[1] + 1)
    ax2.plot(K, d["worst"].objective, "o-", label="greedy, objective: worst agent")
    med = np.quantile(d["random"], 0.5, axis=0, method="inverted_cdf")  # inf-safe
    q90 = np.quantile(d["random"], 0.9, axis=0, method="inverted_cdf")
    ax2.plot(K, med, "s--", color="0.4", label="random sites: median")
    ax2.plot(K, q90, ":", color="0.4", label="random sites: 90th percentile")
    ax2.set_yscale("log")
    ax2.xaxis.get_major_locator().set_params(integer=True)
    ax2.set_xlabel("number of anchors K")
    ax2.set_ylabel("worst agent's RMSE bound [m] (inf: not localizable)")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7)
    ax2.set_title(f"{len(d['agents'])} agents; {len(d['sites'])} candidate sites", fontsize=9)
    fig.tight_layout()
    paths += _save(fig, out, "fig_design_placement")
    return paths


if __name__ == "__main__":
    figure_main(main)
