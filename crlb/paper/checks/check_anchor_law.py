r"""Check of Theorem 2 (scaling law for anchors) and Appendix A.

Claim (paper's notation). Adding ``M~`` randomly placed anchors to a network
of N agents and M anchors with Fisher matrix ``F = g F_G``, for large ``M~``,

    Tr(F~^-1) = (1/g) sum_{i=1}^{2N} 1 / (lambda_i + rho M~ / 2),

``lambda_i`` the eigenvalues of ``F_G`` (full rank), ``rho M~`` the average
number of new anchor measurements of every node; boundary effects are ignored.

What this script computes (range links, N = 20 agents, M = 6 anchors, radius
R = 30 m, field 100 m x 100 m, deployments uniform; a deployment whose
existing ``F_G`` is singular is skipped and counted):

1. the exact mean ``Tr(F~_G^-1)`` over deployments and new-anchor draws
   (:func:`crlb.scaling.law_study`) against the law on the same
   deployments, on a torus (no boundary: ``rho = pi R^2 / A`` is exact) and
   in the square (with ``rho_square``, the mean link probability with the
   boundary, and with ``rho_disk = pi R^2 / A``);
2. the convergence rate: the relative gap is a Jensen excess (the trace of
   an inverse is convex), ``2/m + 7/m^2`` with ``m = rho M~`` for isotropic
   Poisson(m) links when ``F_G`` is negligible, and ``(2/m)(1 + 2 lambda/m)^-2``
   to leading order with ``F_G ~ lambda I``; its log-log slope against ``M~``
   (over ``m >= 100``) is fitted and compared with -1;
3. errata: Theorem 2 prints ``rho = pi R^2`` (an area, 2827 m^2 here; only
   Appendix A's ``pi R^2 / A`` is a probability); the proof's final line takes
   ``lambda_i`` as the eigenvalues of ``F`` and drops ``1/g`` (true only for
   g = 1); Appendix A writes ``F = (1/g)[E_1^T D_R^2 E_1 ...]`` where Theorem
   1 (and Weiss et al.'s Gaussian case, ``1/sigma^2 = g``) gives ``g``.

Tolerances: ``4`` standard errors of the gap plus the asymptotic allowance
``2/m + 7/m^2`` (item 2; the law's own neglected order). For the slope,
``4`` standard errors plus the largest deviation from -1 of the local slope of
the item-2 expressions over the fitted levels. In the square, outside the
theorem's assumption, a gap beyond tolerance is reported as ERRATUM with the
limit it tends to.

Run ``python paper_checks/check_anchor_law.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx
import numpy as np

from crlb.bounds import network_bounds
from crlb.fisher import fisher_matrix, geometry_matrix
from crlb.noise import Gaussian
from crlb.paper import CheckResult, Row, check_main
from crlb.scaling import (
    AnchorTrials,
    add_blocks,
    geometry_matrices,
    law_study,
    link_blocks,
    rho_disk,
    rho_square,
    rho_torus,
    trace_inverse,
    uniform_deployments,
)

N_AGENTS, N_ANCHORS, RADIUS, SIZE = 20, 6, 30.0, 100.0  # m
Z = 4.0  # standard errors
SEED = 20240603
SIGMA = 2.0  # m, Gaussian ranging for the g != 1 rows: g = 1 / sigma^2 = 0.25 m^-2


def allowance(m: np.ndarray) -> np.ndarray:
    """Leading Jensen excess ``2/m + 7/m^2`` of ``E Tr(F~^-1)`` over the law, ``m = rho M~``."""
    return 2.0 / m + 7.0 / m**2


def fit_slope(levels, gap, se) -> tuple[float, float]:
    """Weighted least-squares slope of ``log|gap|`` against ``log M~`` and its s.e."""
    x, y = np.log(levels), np.log(np.abs(gap))
    w = (np.abs(gap) / se) ** 2  # 1 / var(log|gap|)
    X = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(X.T @ (w[:, None] * X))
    beta = cov @ X.T @ (w * y)
    return float(beta[1]), float(math.sqrt(cov[1, 1]))


def study(levels, n_deployments: int, quick: bool) -> list[AnchorTrials]:
    """The exact Monte Carlo on a torus and in a square (the same deployments), through
    crlb.sweep: in-process when ``quick``, on every core otherwise."""
    cases = [
        {"n_agents": N_AGENTS, "n_anchors": N_ANCHORS, "radius": RADIUS, "size": SIZE, "torus": t}
        for t in (True, False)
    ]
    return law_study(
        "anchors", cases, levels, n_deployments=n_deployments, seed=SEED,
        workers=1 if quick else None, quiet=quick,
    )  # fmt: skip


def _graph(P, Q, R, L=None) -> nx.Graph:
    """One deployment as a networkx graph (agents 0..N-1, anchors after), for the core API."""
    G = nx.Graph()
    for k, p in enumerate(P):
        G.add_node(k, pos=tuple(p))
    for a, q in enumerate(Q):
        G.add_node(len(P) + a, pos=tuple(q), anchor=True)
    X = np.concatenate([P, Q])
    d = X[:, None] - X[None]
    if L is not None:
        d -= L * np.round(d / L)
    close = np.hypot(d[..., 0], d[..., 1]) <= R
    iu = np.triu_indices(len(X), 1)
    for i, j in zip(*iu):
        if close[i, j] and (i < len(P) or j < len(P)):
            G.add_edge(int(i), int(j))
    if L is not None:
        G.graph["torus"] = L
    return G


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Exact Monte Carlo against Theorem 2 on a torus and in a square; the errata.

    Parameters
    ----------
    quick : bool
        60 deployments and levels up to 3000 (a few seconds) instead of 1000
        deployments and levels up to 10000.
    out : path, optional
        Directory for ``check_anchor_law.md`` and ``.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    B = 60 if quick else 1000
    levels = [30, 100, 300, 1000, 3000] + ([] if quick else [10000])
    torus, square = study(levels, B, quick)
    rows = _torus_rows(torus)
    rows += _square_rows(square, B)
    rows += _errata_rows(torus)
    rows += _exact_route_rows()
    result = CheckResult(
        name="check_anchor_law",
        claim="Theorem 2: Tr(F~^-1) = (1/g) sum 1/(lambda_i + rho M~/2) for M~ random anchors",
        rows=rows,
    )
    return result.finish(out)


def _torus_rows(t: AnchorTrials) -> list[Row]:
    """1-2. Torus: the law with the exact rho, and the convergence rate ~ 1/M~."""
    rows: list[Row] = []
    rho_t = rho_torus(RADIUS, SIZE)
    s = t.summary(rho_t)
    m = rho_t * s.levels
    for i, M in enumerate(s.levels):
        tol = Z * s.rel_gap_se[i] + allowance(m[i])
        rows.append(
            Row(
                f"torus: Theorem 2 with rho = pi R^2/A = {rho_t:.4f}, M~ = {M}",
                float(s.law_mean[i]),
                float(s.exact_mean[i]),
                se=float(s.exact_se[i]),
                tol=float(tol),
                note=f"gap {s.rel_gap[i]:+.4f} +- {s.rel_gap_se[i]:.4f}, allowance 2/m + 7/m^2 = "
                f"{allowance(m[i]):.4f} (m = rho M~ = {m[i]:.1f}); {s.n_used} deployments, "
                f"{s.n_skipped} skipped (singular F_G)",
            )
        )
    fit = (m >= 100) & (np.abs(s.rel_gap) > 2 * s.rel_gap_se)
    slope, slope_se = fit_slope(s.levels[fit], s.rel_gap[fit], s.rel_gap_se[fit])
    m0 = float(m[fit].min())
    lam = float(np.mean(t.eigenvalues[t.localizable]))  # mean eigenvalue of F_G
    x = 2.0 * lam / m0
    pre = 2.0 * x / (1.0 + x) + (2 + 14 / m0) / (2 + 7 / m0) - 1.0
    rows.append(
        Row(
            "torus: relative gap ~ 1/M~ (log-log slope over rho M~ >= 100)",
            -1.0,
            slope,
            se=slope_se,
            tol=(Z * slope_se + pre) / abs(slope),
            note=f"fitted over M~ = {', '.join(str(v) for v in s.levels[fit])}; allowance "
            f"{pre:.3f}: the local slope of (2/m)(1 + 2 lambda/m)^-2 + 7/m^2 (F_G ~ lambda I, "
            f"mean eigenvalue lambda = {lam:.2f}) differs from -1 by at most that for m >= "
            f"{m0:.0f}",
        )
    )
    return rows


def _square_rows(q: AnchorTrials, B: int) -> list[Row]:
    """A square field: outside the theorem's assumption (boundary effects)."""
    rows: list[Row] = []
    rho_s, rho_d = rho_square(RADIUS, SIZE), rho_disk(RADIUS, SIZE**2)
    for name, rho in (("rho_square (mean link probability)", rho_s), ("pi R^2/A", rho_d)):
        sq = q.summary(rho)
        mm = rho * sq.levels
        for i in (1, len(sq.levels) // 2, len(sq.levels) - 1):  # skip M~ = 30: heavy tail
            tol = Z * sq.rel_gap_se[i] + allowance(mm[i])
            ok = abs(sq.rel_gap[i]) <= tol
            rows.append(
                Row(
                    f"square: Theorem 2 with rho = {name} = {rho:.4f}, M~ = {sq.levels[i]}",
                    float(sq.law_mean[i]),
                    float(sq.exact_mean[i]),
                    se=float(sq.exact_se[i]),
                    tol=float(tol),
                    verdict="PASS" if ok else "ERRATUM",
                    note=f"gap {sq.rel_gap[i]:+.4f} +- {sq.rel_gap_se[i]:.4f}"
                    + (
                        ""
                        if ok
                        else "; the gap tends to a constant, not 0: nodes near the boundary "
                        "see fewer anchors, from fewer directions (the paper ignores boundary "
                        "effects); the law holds on a torus"
                    )
                    + f"; {sq.n_skipped} of {B} deployments skipped (singular F_G)",
                )
            )
    return rows


def _errata_rows(t: AnchorTrials) -> list[Row]:
    """3. Errata 1 and 2 (rho as printed, the proof's last line) and the statement, M~ = 100."""
    rows: list[Row] = []
    rho_t = rho_torus(RADIUS, SIZE)
    s = t.summary(rho_t)
    m = rho_t * s.levels
    i = list(s.levels).index(100)
    lam = np.where(t.localizable[:, None], t.eigenvalues, np.nan)
    area = math.pi * RADIUS**2
    as_printed = np.nanmean(np.sum(1.0 / (lam + area * 100 / 2), axis=1))
    rows.append(
        Row(
            f"erratum 1: Theorem 2 with rho = pi R^2 = {area:.0f} m^2 as printed (torus, M~ = 100)",
            float(as_printed),
            float(s.exact_mean[i]),
            se=float(s.exact_se[i]),
            tol=float(Z * s.rel_gap_se[i] + allowance(m[i])),
            verdict="ERRATUM",
            note=f"pi R^2 is an area, not a probability: rho M~ would be {area * 100:.0f} "
            f"neighbors out of 100 anchors. Corrected (Appendix A): rho = pi R^2 / A = "
            f"{rho_t:.4f}, law {s.law_mean[i]:.4g} (gap {s.rel_gap[i]:+.3f})",
        )
    )
    g = 1.0 / SIGMA**2
    exact_g = float(np.nanmean(t.exact[:, i])) / g
    stated = float(np.nanmean(t.law(rho_t, g)[:, i]))
    proof = float(np.nanmean(np.sum(1.0 / (g * lam + rho_t * 100 / 2), axis=1)))
    tol_i = float(Z * s.rel_gap_se[i] + allowance(m[i]))
    rows.append(
        Row(
            f"Theorem 2 statement with g = 1/sigma^2 = {g:g} m^-2: (1/g) sum 1/(lambda_i(F_G) "
            "+ rho M~/2), M~ = 100",
            stated,
            exact_g,
            se=float(s.exact_se[i]) / g,
            tol=tol_i,
        )
    )
    rows.append(
        Row(
            "erratum 2: proof's last line, sum 1/(lambda_i(F) + rho M~/2) with F = g F_G, M~ = 100",
            proof,
            exact_g,
            se=float(s.exact_se[i]) / g,
            tol=tol_i,
            verdict="ERRATUM",
            note="the proof factors g out (F_G + (rho M~/2) I) but then calls lambda_i "
            "eigenvalues of F and drops 1/g; correct for g = 1 only. Corrected: lambda_i of "
            "F_G and the factor 1/g, as in the statement (row above)",
        )
    )
    return rows


def _exact_route_rows() -> list[Row]:
    """The exact route itself against the core API on one deployment (independent assembly),
    and erratum 2b (Appendix A's 1/g)."""
    rows: list[Row] = []
    g = 1.0 / SIGMA**2
    P, Q, Qn = uniform_deployments(1, (N_AGENTS, N_ANCHORS, 100), SIZE, rng=SEED + 1)
    G = _graph(P[0], np.concatenate([Q[0], Qn[0]]), RADIUS, SIZE)
    core = network_bounds(G, Gaussian(SIGMA)).trace
    F1 = add_blocks(
        geometry_matrices(P, Q, RADIUS, torus=SIZE), link_blocks(P, Qn, RADIUS, torus=SIZE)
    )
    rows.append(
        Row(
            "exact route: batched trace / g vs crlb.network_bounds on one deployment",
            float(trace_inverse(F1)[0]) / g,
            float(core),
            tol=1e-9,  # two factorizations of the same 40 x 40 matrix
            note="same positions; the graph is built independently and assembled by "
            "crlb.fisher_matrix",
        )
    )
    F_core = fisher_matrix(G, Gaussian(SIGMA))
    ratio = float(np.sum(F_core * geometry_matrix(G)) / np.sum(geometry_matrix(G) ** 2))
    rows.append(
        Row(
            "erratum 2b: Appendix A's F = (1/g)[E1^T D_R^2 E1 ...] (Gaussian sigma = 2 m)",
            1.0 / g,
            ratio,
            tol=1e-12,
            verdict="ERRATUM",
            note=f"F / F_G = {ratio:g} = g = 1/sigma^2 (Theorem 1; Weiss et al.'s 1/sigma^2 is "
            f"g for a Gaussian), not 1/g = {1 / g:g}; Appendix A then drops the scalar, so its "
            "conclusions on F_G stand",
        )
    )
    return rows


if __name__ == "__main__":
    check_main(main)
