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
  wall-clock time of the CLI's default question);
* the law's answer (the field's law, default 16 base deployments) at N = 50,
  200 and 1000 agents at the README example's density (L = 300 sqrt(N / 50) m,
  R = 50 m, target 1 m, q90): CPU seconds of crlb's route (selected inversion
  of the sparse F_G + M D for large N, the pencil for small N, a secant
  search) against the pencil route it replaced (a dense F_G, one Cholesky
  pencil per base deployment, the galloping search), the answers compared;
  and the whole ``design(method="law")`` (both laws and the plot grid). At
  N = 1000 the old route runs on 2 of the 16 base deployments and is scaled
  by 8 (its cost is the same per deployment), comparing those deployments'
  per-agent values at the answer;
* ``design(method="law")`` in total at N = 50, 200 and 1000 against its target of
  1 s of CPU (``--design`` prints only these rows).

The law rows measure CPU time (``time.process_time``) on one BLAS thread
(set before numpy loads), after the sparse kernels' one-off load (numba's cache, printed
apart); the target is the new route's CPU time at N = 1000.
"""

from __future__ import annotations

import argparse
import os
import time

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from crlb import Gaussian, geometry_matrix, network_bounds, position_bounds  # noqa: E402
from crlb.design import (  # noqa: E402
    DesignProblem,
    bound_map,
    deployment_graph,
    design,
    greedy_placement,
    search_many,
)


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


def law_problem(N: int) -> DesignProblem:
    """The README example's density (50 agents in 300 m x 300 m, R = 50 m) at N agents."""
    return DesignProblem(n_agents=N, size=300.0 * np.sqrt(N / 50), radius=50.0, target=1.0,
                         statistic="q90", max_anchors=10**5)  # fmt: skip


def law_answer(p: DesignProblem):
    """crlb's law answer: the routes of crlb.design._lawroute and the secant search."""
    from crlb.design._curves import _Rows
    from crlb.design._design import _Law, _law_answers

    law = _Law(p, 16, 0)
    rows = _Rows(p, law.mse)
    return _law_answers(law, rows, p.target * np.sqrt(p.g()), 1, p.max_anchors)[0], law


def old_law_answer(p: DesignProblem, n_base: int):
    """The route it replaced: dense F_G, law_spectrum on the full D (its Cholesky route), one
    M per call, the galloping search_many."""
    from crlb.design._curves import _Rows
    from crlb.design._design import _draw_agents, _task_points
    from crlb.scaling import (
        Field,
        anchor_coverage,
        block_diagonal_increment,
        geometry_matrices,
        jensen_terms,
        law_spectrum,
    )
    from crlb.sweep import unit_seed

    params = {**_task_points(p), "n_anchors": 0}
    field = Field.square(p.size)
    spectra, terms = [], []
    for r in range(n_base):
        rng = np.random.default_rng(unit_seed(params, r, seed=0, common_random_numbers=True))
        P = _draw_agents(params, rng)
        F = geometry_matrices(P[None], None, p.radius)[0]
        D = anchor_coverage(P, p.radius, field)
        spectra.append(law_spectrum(F, block_diagonal_increment(D)))
        q, tr_inv = jensen_terms(P, p.radius, field)
        d = np.diag(F)
        terms.append((q / tr_inv, np.trace(D, axis1=1, axis2=2), d[: len(P)] + d[len(P) :]))

    def mse(m):
        out = []
        for s, (J, tr_phi, tr_f) in zip(spectra, terms):
            w, a = m * tr_phi / (tr_f + m * tr_phi), J / m
            out.append(s.agent_mse([m])[0] * (1 + w * w * (a + 1.75 * a * a)))
        return np.stack(out)

    rows = _Rows(p, mse)
    target = p.target * np.sqrt(p.g()[0])
    ans = search_many([lambda m: rows(m)["value"] <= target], [1], 1, p.max_anchors)[0]
    return ans, mse


def cpu(fn, *args, **kwargs):
    t = time.process_time()
    out = fn(*args, **kwargs)
    return time.process_time() - t, out


def kernels_load() -> float:
    """CPU seconds of the first selected inversion in this process (numba's cache loaded)."""
    import scipy.sparse as sp

    from crlb.linalg import inverse_diagonal_blocks

    F = sp.csr_array(np.diag([2.0, 3.0]))  # method="sparse": "auto" is dense below n = 64
    return cpu(inverse_diagonal_blocks, F, np.array([[0, 1]]), method="sparse")[0]


def law_rows(sizes=(50, 200, 1000)) -> None:
    t_load = kernels_load()
    load = os.getloadavg()[0]
    print(f"sparse kernels' one-off load in a fresh process: {t_load:.2f} s CPU (not in the rows)")
    print(f"law answer, 16 base deployments, CPU s (one BLAS thread; load average {load:.1f}):")
    print(f"  {'N':>5} {'crlb':>8} {'pencil route':>13} {'ratio':>7}  {'M':>6}  same  "
          f"{'design(method=law)':>18}")  # fmt: skip
    for N in sizes:
        p = law_problem(N)
        t_new, (m_new, law) = cpu(law_answer, p)
        n_old = 16 if N <= 200 else 2
        t_old, (m_old, old_mse) = cpu(old_law_answer, p, n_old)
        t_old *= 16 / n_old
        if n_old == 16:
            same = m_old == m_new
        else:  # the old route's deployments are the first ones of the new route's
            same = bool(np.allclose(old_mse(m_new), law.mse(m_new)[:n_old], rtol=1e-9))
        t_design, _ = cpu(design, p, method="law")
        scaled = "" if n_old == 16 else " (pencil route: 2 deployments x 8)"
        print(f"  {N:>5} {t_new:>8.3f} {t_old:>13.2f} {t_old / t_new:>6.1f}x  {m_new:>6}  "
              f"{same!s:>4}  {t_design:>18.3f}{scaled}")  # fmt: skip


#: The whole ``design(method="law")`` (both laws, their curves, the notes) should take less
#: than this many CPU seconds at every N of :func:`design_rows` (issue 14).
DESIGN_TARGET_SECONDS = 1.0


def design_rows(sizes=(50, 200, 1000), repeat: int = 3) -> None:
    """The whole ``design(method="law")`` against DESIGN_TARGET_SECONDS: the median CPU time
    of ``repeat`` runs (after the sparse kernels' one-off load), with its answers."""
    kernels_load()
    load = os.getloadavg()[0]
    print(f'design(method="law") total, CPU s (median of {repeat}; load average {load:.1f}), '
          f"target < {DESIGN_TARGET_SECONDS:g} s:")  # fmt: skip
    print(f"  {'N':>5} {'CPU s':>7}  {'M (field law)':>13} {'M (Theorem 2)':>13}  target")
    for N in sizes:
        p = law_problem(N)
        runs = [cpu(design, p, method="law") for _ in range(repeat)]
        t = float(np.median([r[0] for r in runs]))
        res = runs[0][1]
        ok = "met" if t < DESIGN_TARGET_SECONDS else "NOT met"
        print(f"  {N:>5} {t:>7.3f}  {res.law_anchors[0]!s:>13} {res.paper_anchors[0]!s:>13}  {ok}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--law", action="store_true", help="only the law rows (N = 50, 200, 1000)")
    ap.add_argument(
        "--design", action="store_true", help='only design(method="law") against its 1 s target'
    )
    args = ap.parse_args()
    sizes = (50, 200) if args.quick else (50, 200, 1000)
    if args.design:
        design_rows(sizes)
    else:
        if not args.law:
            main(args.quick)
        law_rows(sizes)
        design_rows(sizes)
