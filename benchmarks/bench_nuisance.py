"""Nuisance benchmark: per-agent bounds with clock biases and uncertain anchors (issue 12).

Run ``python benchmarks/bench_nuisance.py`` (``--quick`` for a small run). For
random geometric networks of average degree about 10 (N agents, N/20
anchors, as ``bench_core.py``), every agent-anchor link becomes a pseudorange
(the agents are not synchronized: TOA with an unknown transmit time, one clock
per agent that hears an anchor) and 5% of the anchors are known to only a
tenth of the radius (``pos_sigma``). The script prints, for N = 1e3 .. 1e5:

* ``network_bounds`` with the nuisance parameters (assembly of the joint F
  and the selected inversion of its (d + 1)-blocks) against the same network
  without them (ranges, exact anchors): the cost ratio and the share of
  agents that carry a clock;
* the selected inversion alone of the same joint F with each clock inside
  its agent's block (crlb's layout) and as its own block (``[clock, -1]``):
  the layout choice;
* where it fits (N <= 2000), the dense route: the EFIM as a dense Schur
  complement (:func:`crlb.nuisance.efim`) and ``numpy.linalg.inv``, with the
  largest relative difference of the bounds.

Target (issue 12): exact per-agent bounds with clocks and uncertain anchors
for N = 1e5 in under 10 s.

``--clock-cost``: instead, what estimating a receiver clock costs the vehicles
of the paper's Section VI scenario (``crlb.vehicular.Scenario()`` defaults,
seed 0): the satellite links become pseudoranges with a random-walk clock per
vehicle (:func:`crlb.mobile_clock.mobile_clock_bounds`, several drifts per
step), against the same links with known clocks (:func:`crlb.mobile_bounds`).
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np

from crlb import Gaussian, network_bounds, random_network
from crlb.linalg import inverse_diagonal_blocks
from crlb.network import extract_links
from crlb.nuisance import efim, links_joint_fisher


def network(n: int, rng: int = 1, *, nuisance: bool = True):
    """N agents, N/20 anchors, radius for an average degree ~10; pseudoranges, 5% uncertain."""
    radius = float(np.sqrt(10.0 / (np.pi * n)))
    G = random_network(n, max(n // 20, 3), radius=radius, size=1.0, rng=rng)
    if not nuisance:
        return G
    anchors = range(n, G.number_of_nodes())
    for a in anchors:
        for k in G[a]:
            G.edges[a, k]["modality"] = "pseudorange"
    gen = np.random.default_rng(rng)
    for a in gen.choice(np.array(anchors), max(1, len(anchors) // 20), replace=False):
        G.nodes[int(a)]["pos_sigma"] = 0.1 * radius
    return G


def timed(fn, *args, repeat: int = 1, **kwargs):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn(*args, **kwargs)
        best = min(best, time.perf_counter() - t)
    return best, out


def peak_rss_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def layouts(G, noise):
    """The joint F and its blocks two ways: clocks inside their agents' blocks, or apart."""
    links = extract_links(G, nuisance=True)
    F, layout = links_joint_fisher(links, noise, sparse=True)
    inside = layout.blocks()
    pos = inside[:, : layout.dim]
    c = layout.clock_index[layout.clock_index >= 0]
    clocks = np.full((c.size, layout.dim), -1, dtype=np.int64)
    clocks[:, 0] = c
    return F, inside, np.vstack([pos, clocks])


def dense_route(G, noise):
    """The EFIM as a dense Schur complement, then its inverse.

    Timed with ``numpy.linalg.inv`` of ``J + 1e-9 I`` (the same cost; a random
    network has a few non-localizable agents, so ``J`` is singular); the
    bounds compared are those of the pseudo-inverse, exact for the others.
    """
    t = time.perf_counter()
    J = efim(G, noise)
    np.linalg.inv(J + 1e-9 * np.eye(len(J)))
    seconds = time.perf_counter() - t
    n = J.shape[0] // 2
    inv = np.linalg.pinv(J, hermitian=True)
    return seconds, np.sqrt(np.diag(inv)[:n] + np.diag(inv)[n:])


def clock_cost(n_steps: int = 100) -> None:
    """Mean full / causal RMSE bound of the Section VI vehicles with and without clocks."""
    from crlb.mobile_clock import mobile_clock_bounds
    from crlb.vehicular import Scenario, scenario_bounds, simulate

    sc = Scenario(n_steps=n_steps)
    sim = simulate(sc, rng=0)
    graphs = sim.graphs()
    noise = sc.noise_models()
    t, known = timed(scenario_bounds, sim)  # known clocks, the prior fix on the first step
    print(f"Section VI scenario: {sim.n_vehicles} vehicles, {n_steps} steps, "
          f"{sim.mean_satellites_seen():.2f} satellites seen per vehicle and step")  # fmt: skip
    print(f"{'clock':>22} {'full RMSE [m]':>14} {'causal RMSE [m]':>16} {'clock RMSE [m]':>15} "
          f"{'time [s]':>9}")  # fmt: skip
    print(f"{'known':>22} {np.mean(known.full_rmse):14.3f} {np.mean(known.causal_rmse):16.3f} "
          f"{'-':>15} {t:9.2f}")  # fmt: skip
    pseudo = []
    for t, G in enumerate(graphs):
        H = G.copy()
        if t == 0:  # the scenario's coarse first fix, as scenario_bounds adds it
            for v in range(sim.n_vehicles):
                H.nodes[v]["prior_sigma"] = sc.prior_sigma
        for *_, d in H.edges(data=True):
            if d.get("link_class") == "sat":
                d["modality"] = "pseudorange"
        pseudo.append(H)
    for drift in (0.01, 0.1, 1.0, 10.0):
        t, b = timed(mobile_clock_bounds, pseudo, noise, sigma_ins=sc.sigma_ins, dt=sc.dt,
                     clock_drift=drift)  # fmt: skip
        pos = b.positions
        clock = b.full_clock_rmse[~np.isnan(b.full_clock_rmse)]
        print(f"{f'random walk {drift:g} m/step':>22} {np.mean(pos.full_rmse):14.3f} "
              f"{np.mean(pos.causal_rmse):16.3f} {np.mean(clock):15.3f} "
              f"{t:9.2f}")  # fmt: skip


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes only")
    parser.add_argument("--clock-cost", action="store_true", help="the Section VI clock cost")
    args = parser.parse_args(argv)
    if args.clock_cost:
        clock_cost(20 if args.quick else 100)
        return
    sizes = [1000, 4000] if args.quick else [1000, 2000, 10_000, 100_000]
    noise = Gaussian(1.0)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    network_bounds(network(300), noise, sparse=True, allow_singular=True)  # compile
    print(
        f"{'N':>8} {'clocks':>7} {'unc.anch':>8} {'nuisance [s]':>13} {'plain [s]':>10} "
        f"{'ratio':>6} {'selinv in/apart [s]':>20} {'dense Schur [s]':>16} {'peak RSS [GB]':>14}"
    )
    for n in sizes:
        G, H = network(n), network(n, nuisance=False)
        reps = 2 if n <= 10_000 else 1
        t_nui, b = timed(network_bounds, G, noise, sparse=True, allow_singular=True, repeat=reps)
        t_plain, _ = timed(network_bounds, H, noise, sparse=True, allow_singular=True, repeat=reps)
        F, inside, apart = layouts(G, noise)
        t_in, _ = timed(inverse_diagonal_blocks, F, inside, repeat=reps)
        t_sep, _ = timed(inverse_diagonal_blocks, F, apart, repeat=reps)
        n_clock = int(np.count_nonzero(~np.isnan(b.clock_rmse)))
        note = ""
        if n <= 2000:
            t_dense, rmse = dense_route(G, noise)
            ok = b.localizable
            err = np.max(np.abs(b.rmse[ok] - rmse[ok]) / rmse[ok])
            dense = f"{t_dense:16.3f}"
            note = f"  (max rel. diff of the RMSE vs dense: {err:.1e}; {ok.mean():.1%} localizable)"
        else:
            dense = f"{'-':>16}"
            note = f"  ({b.localizable.mean():.1%} localizable)"
        print(
            f"{n:8d} {n_clock / n:7.1%} {len(b.uncertain_anchors):8d} {t_nui:13.3f} "
            f"{t_plain:10.3f} {t_nui / t_plain:6.2f} {t_in:10.3f}/{t_sep:<9.3f} {dense} "
            f"{peak_rss_gb():14.2f}{note}"
        )


if __name__ == "__main__":
    main()
