"""Design tools benchmark: greedy placement and bound maps against plain baselines.

Run ``python benchmarks/bench_design.py`` (``--quick`` for a small run). One run
prints, as time ratios (baseline / crlb):

* greedy anchor placement (objective "trace"): crlb scores every candidate of
  a step by the Woodbury identity from one factorization; the baseline adds
  each candidate's links to F and calls :func:`crlb.position_bounds` on it
  (a refactorization per candidate), for the same picks;
* the single-agent bound map: crlb's vectorized :func:`crlb.design.bound_map`
  against :func:`crlb.network_bounds` of a one-agent graph per grid point;
* one design answer, law only and law + exact Monte Carlo (no baseline: the
  wall-clock time of the CLI's default question).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from crlb import Gaussian, geometry_matrix, network_bounds, position_bounds
from crlb.design import DesignProblem, bound_map, deployment_graph, design, greedy_placement


def timed(fn, *args, **kwargs):
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t, out


def map_baseline(x, y, anchors, radius, noise):
    import networkx as nx

    out = np.empty((len(y), len(x)))
    for i, yy in enumerate(y):
        for j, xx in enumerate(x):
            G = nx.Graph()
            G.add_node("u", pos=(float(xx), float(yy)))
            for a, (ax, ay) in enumerate(anchors):
                G.add_node(a, pos=(float(ax), float(ay)), anchor=True)
                if 0 < np.hypot(xx - ax, yy - ay) <= radius:
                    G.add_edge("u", a)
            out[i, j] = network_bounds(G, noise, allow_singular=True).rmse[0]
    return out


def main(quick: bool = False) -> None:
    rng = np.random.default_rng(1)
    N, S, K = (20, 49, 4) if quick else (60, 144, 8)
    L = 100.0
    agents = rng.uniform(0, L, (N, 2))
    c = np.linspace(0, L, int(np.sqrt(S)))
    sites = np.array([(a, b) for a in c for b in c])
    anchors0 = rng.uniform(0, L, (3, 2))  # a nonsingular start: both pick the same sites
    t_pkg, p = timed(greedy_placement, agents, sites, K, radius=35.0, anchors=anchors0)

    def baseline():
        chosen: list[int] = []
        for _ in range(K):
            best, best_val = -1, np.inf
            for s in range(len(sites)):
                if s in chosen:
                    continue
                B = np.vstack([anchors0, sites[[*chosen, s]]])
                b = position_bounds(geometry_matrix(deployment_graph(agents, B, 35.0)))
                if b.trace < best_val:
                    best, best_val = s, b.trace
            chosen.append(best)
        return chosen

    t_base, chosen = timed(baseline)
    same = tuple(chosen) == p.chosen
    print(f"greedy placement, N = {N} agents, {len(sites)} sites, K = {K}:")
    print(f"  crlb (Woodbury scores) {t_pkg:8.3f} s   baseline (refactor each) {t_base:8.3f} s")
    print(f"  ratio {t_base / t_pkg:6.1f}x   same picks: {same}")

    n = 40 if quick else 120
    x = y = np.linspace(0, L, n)
    anchors = rng.uniform(0, L, (12, 2))
    noise = Gaussian(1.0)
    t_pkg, _ = timed(bound_map, x, y, anchors, radius=40.0, noise=noise)
    m = 15 if quick else 30  # the baseline on a coarser grid, scaled to the full one
    xs = ys = np.linspace(0, L, m)
    t_base, Zb = timed(map_baseline, xs, ys, anchors, 40.0, noise)
    Zs = bound_map(xs, ys, anchors, radius=40.0, noise=noise)
    ok = np.array_equal(np.isinf(Zs), np.isinf(Zb)) and np.allclose(
        Zs[np.isfinite(Zs)], Zb[np.isfinite(Zb)], rtol=1e-10
    )
    t_base_full = t_base * (n * n) / (m * m)
    print(f"bound map, {n} x {n} grid, 12 anchors:")
    print(
        f"  crlb {t_pkg:8.3f} s   baseline (network_bounds per point) {t_base_full:8.3f} s "
        f"(measured on {m} x {m}, scaled)"
    )
    print(f"  ratio {t_base_full / t_pkg:6.0f}x   agrees (rtol 1e-10): {ok}")

    prob = DesignProblem(
        n_agents=30 if not quick else 10, size=200.0, radius=50.0, target=0.5, alpha=0.5,
        max_anchors=3000,
    )  # fmt: skip
    t_law, r = timed(design, prob, method="law")
    reps = 40 if quick else 200
    t_ex, r2 = timed(design, prob, replicates=reps, seed=0)
    print(f"design answer (N = {prob.n_agents}, L = 200 m, R = 50 m, target 0.5 m):")
    print(f"  law only {t_law:8.3f} s (M = {r.law_anchors[0]})")
    print(
        f"  law + exact, {reps} deployments per M {t_ex:8.2f} s "
        f"(M = {r2.exact_anchors[0]}, {len(r2.exact.m)} values of M evaluated)"
    )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    main(ap.parse_args().quick)
