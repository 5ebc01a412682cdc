r"""Check of Theorem 3 (scaling law for agents), its corollary, and Appendix B.

Claim (paper's notation). Adding ``N~`` agents that measure only to the
existing N agents and M anchors within R, for large ``N~`` the Fisher matrix
of the existing agents (the Schur complement of the enlarged ``F~``) is

    F~ = F + (1/g) (rho N~/2) ((1 - 1/(rho(N+M))) I_2N
                               - (1/(rho(N+M))) blockdiag(1 1^T, 1 1^T)),

and (corollary, "for large N", F full rank)
``Tr(F~^-1) = (1/g) sum_i 1/(lambda_i + rho N~/2)``. Appendix B derives it
with ``E[cos^4] = 3/8``, ``E[cos^2 sin^2] = 1/8`` and, for k != l, the angles
from a new agent to two existing agents independent, so the xx block of
``Delta12 Delta12^T`` tends to ``N~/4`` off the diagonal; with a radius R,
"N is replaced by rho(N+M) and N~ by rho N~" throughout.

What this script computes (range links, N = 20 existing agents, field 100 m;
deployments whose existing ``F_G`` is singular are skipped and counted):

1. full connectivity (rho = 1), torus and square, M = 10 and M = 4: the exact
   ``Tr(S^-1)`` (S the Schur complement onto the existing agents,
   :func:`crlb.scaling.law_study`) against Theorem 3 (with the factor
   g, see 3) and against the corollary; the gain along the common
   translation of the agents;
2. finite radius (R = 35 m; R = 25 m for the structure, so that many pairs
   are farther apart than 2R): Theorem 3 is not an information matrix (its
   translation eigenvalue is negative when ``rho (N + M) < N + 1``); the exact
   gain's structure: no coupling between agents farther apart than 2R (the
   law couples every pair), its coupling within 2R, its diagonal; the corollary;
3. erratum: the correction is multiplied by g, not 1/g -- the Schur
   complement of ``g F~_G`` is g times that of ``F~_G`` (computed with
   :func:`crlb.scaling.schur_complement` on a network assembled by
   :func:`crlb.fisher_matrix`);
4. Appendix B's moments: ``E[cos^4] = 3/8``, ``E[cos^2 sin^2] = 1/8`` (true for
   uniform angles, i.e. within a disk; not for the direction to a uniform
   point of a square field), and the independence of the angles to two
   agents at distance d, which fails with a finite radius;
5. the validity condition ``rho (N + M) >= N + 1`` (M = 0: the exact gain along
   a translation is 0 by invariance, the law's is negative).

Tolerances: 4 standard errors, plus ``1/K`` (``K = rho (N + M)``) for the
law: it keeps terms of relative order ``1/K`` while its derivation (replacing
each new agent's own 2 x 2 information by its mean) neglects others of the
same order. Disagreements beyond that are ERRATUM rows with the corrected
statement.

Run ``python paper_checks/check_agent_law.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx
import numpy as np

from crlb.fisher import fisher_matrix, geometry_matrix
from crlb.noise import Gaussian
from crlb.paper import CheckResult, Row, check_main
from crlb.scaling import (
    AgentTrials,
    LawNotApplicableError,
    agent_law_correction,
    agent_law_eigenvalues,
    law_study,
    rho_square,
    rho_torus,
    schur_complement,
    uniform_deployments,
)
from crlb.sweep import run_sweep
from crlb.sweep import task as sweep_task

N, SIZE, RADIUS = 20, 100.0, 35.0  # existing agents, field side [m], finite radius [m]
R_STRUCT = 25.0  # [m] for the structure rows: on a 100 m torus many pairs are > 2R apart
Z = 4.0  # standard errors
SEED = 20240604


def translation_gain(gain: np.ndarray, n_new: int) -> tuple[float, float]:
    """Mean gain per new agent along the common translations (x and y), and its s.e."""
    n = gain.shape[-1] // 2
    v = np.zeros((2, 2 * n))
    v[0, :n] = v[1, n:] = 1.0 / math.sqrt(n)
    per = np.einsum("ai,bij,aj->b", v, gain, v) / (2 * n_new)
    return float(per.mean()), float(per.std(ddof=1) / math.sqrt(per.size))


def pair_couplings(P: np.ndarray, gain: np.ndarray, radius: float, n_new: int):
    """Per-new-agent xx couplings of distinct agents on the torus: (mean within 2R per
    deployment, all entries beyond 2R)."""
    n = P.shape[1]
    d = P[:, :, None, :] - P[:, None, :, :]
    d -= SIZE * np.round(d / SIZE)
    dist = np.hypot(d[..., 0], d[..., 1])
    off = ~np.eye(n, dtype=bool)[None]
    xx = gain[:, :n, :n] / n_new
    near = off & (dist <= 2 * radius)
    far = off & (dist > 2 * radius)
    per_near = np.array([xx[b][near[b]].mean() for b in range(P.shape[0])])
    return per_near, xx[far]


def _row_vs_exact(claim, pred, summ, i, K, note_bad, note=""):
    tol = Z * float(summ.rel_gap_se[i]) + 1.0 / K
    ok = abs(float(summ.rel_gap[i])) <= tol
    return Row(
        claim,
        float(pred[i]),
        float(summ.exact_mean[i]),
        se=float(summ.exact_se[i]),
        tol=tol,
        verdict="PASS" if ok else "ERRATUM",
        note=(note + "; " if note else "")
        + f"gap {summ.rel_gap[i]:+.4f} +- {summ.rel_gap_se[i]:.4f}, allowance 1/K = {1 / K:.4f}"
        + ("" if ok else "; " + note_bad)
        + f"; {summ.n_used} deployments ({summ.n_skipped} skipped: singular F_G)",
    )


def _enlarged_network(P, Q, Z_, torus: float) -> tuple[nx.Graph, nx.Graph]:
    """Existing agents + anchors (full connectivity), and the same with new agents linked to
    every existing node but not to each other."""
    base = nx.Graph(torus=torus)
    base.add_nodes_from((("u", k), {"pos": tuple(p)}) for k, p in enumerate(P))
    base.add_nodes_from((("a", a), {"pos": tuple(q), "anchor": True}) for a, q in enumerate(Q))
    existing = list(base.nodes)
    base.add_edges_from(
        (u, v)
        for i, u in enumerate(existing)
        for v in existing[i + 1 :]
        if u[0] == "u" or v[0] == "u"
    )
    big = base.copy()
    big.add_nodes_from((("z", j), {"pos": tuple(z)}) for j, z in enumerate(Z_))
    big.add_edges_from((("z", j), e) for j in range(len(Z_)) for e in existing)
    return base, big


def study(cases, levels, n_deployments: int, quick: bool) -> list[AgentTrials]:
    """Exact Schur complements on the same deployments for every case ``(M, radius, torus)``
    (N agents, field SIZE), through crlb.sweep: in-process when ``quick``, else every core."""
    return law_study(
        "agents",
        [
            {"n_agents": N, "n_anchors": M, "radius": R, "size": SIZE, "torus": t}
            for M, R, t in cases
        ],
        levels,
        n_deployments=n_deployments,
        seed=SEED,
        workers=1 if quick else None,
        quiet=quick,
    )


MOMENTS = ("cos4", "cos2sin2", "xx", "xy")


@sweep_task("paper_checks.check_agent_law:angle_moments_task")  # its name in crlb 0.1
def angle_moments_task(params, rng) -> dict[str, float]:
    """Sums over ``params["samples"]`` draws of the quantities of :func:`angle_moments`, for
    :func:`crlb.sweep.run_sweep`: ``count`` kept draws, ``<name>_sum`` and ``<name>_sumsq``."""
    d_over_r, angle_deg = params["d_over_r"], params["angle_deg"]
    ul = d_over_r * np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))])
    z = rng.uniform(-1.0, 1.0, size=(params["samples"], 2))  # inside the first agent's box
    ek, el = z, z - ul
    rk, rl = np.hypot(*ek.T), np.hypot(*el.T)
    keep = (rk <= 1.0) & (rl <= 1.0) & (rk > 0) & (rl > 0)
    ck, sk = ek[keep, 0] / rk[keep], ek[keep, 1] / rk[keep]
    cl, sl = el[keep, 0] / rl[keep], el[keep, 1] / rl[keep]
    vals = {
        "cos4": ck**4,
        "cos2sin2": ck**2 * sk**2,
        "xx": ck**2 * cl**2 + ck * sk * cl * sl,
        "xy": ck**2 * cl * sl + ck * sk * sl**2,
    }
    out = {"count": int(keep.sum())}
    for k, v in vals.items():
        out[f"{k}_sum"], out[f"{k}_sumsq"] = float(v.sum()), float(np.dot(v, v))
    return out


def angle_moments(points, n: int, quick: bool) -> list[dict[str, tuple[float, float]]]:
    """Moments of the directions from a uniform point within R of two agents at distance d.

    Agents at the origin and at ``d (cos a, sin a)`` for each ``(d, a)`` of
    ``points``; the new agent is uniform on the intersection of the two disks
    of radius 1, ``n`` draws of the square around the first disk through
    crlb.sweep (:func:`angle_moments_task`). Returns, per point, mean and s.e. of
    ``cos^4 phi_k``, ``cos^2 phi_k sin^2 phi_k``, the xx term
    ``c_k^2 c_l^2 + c_k s_k c_l s_l`` and the xy term
    ``c_k^2 c_l s_l + c_k s_k s_l^2`` of ``Delta12 Delta12^T``.
    """
    per_unit = 50_000  # draws per sweep unit (about 10 ms)
    ds = run_sweep(
        angle_moments_task,
        [{"d_over_r": d, "angle_deg": a, "samples": per_unit} for d, a in points],
        replicates=max(1, n // per_unit),
        seed=SEED + 4,
        workers=1 if quick else None,
        quiet=quick,
    )
    out = []
    for i in range(len(points)):
        m = float(ds["count"].values[i].sum())
        res = {}
        for k in MOMENTS:
            mean = float(ds[f"{k}_sum"].values[i].sum()) / m
            var = (float(ds[f"{k}_sumsq"].values[i].sum()) - m * mean * mean) / (m - 1)
            res[k] = (mean, math.sqrt(var / m))
        out.append(res)
    return out


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Exact Schur complements against Theorem 3, its corollary, and Appendix B.

    Parameters
    ----------
    quick : bool
        30 deployments and ``N~ = 100, 1000`` (a few seconds) instead of 300
        deployments, ``N~`` up to 3000, and N = 40 for the corollary.
    out : path, optional
        Directory for ``check_agent_law.md`` and ``.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    B = 30 if quick else 300
    levels = [100, 1000] if quick else [30, 100, 300, 1000, 3000]
    top = levels[-1]

    rows = _full_connectivity_rows(B, levels, quick)
    if not quick:
        rows += _large_network_rows(B, top)
    rows += _finite_radius_rows(B, levels, quick)
    rows += _structure_rows(top, quick)
    rows += _g_scaling_rows()
    rows += _moment_rows(quick)
    rows += _validity_rows(quick)
    result = CheckResult(
        name="check_agent_law",
        claim="Theorem 3 and its corollary: Schur complement of N~ new agents onto the existing "
        "ones",
        rows=rows,
    )
    return result.finish(out)


def _full_connectivity_rows(B: int, levels: list[int], quick: bool) -> list[Row]:
    """1. Full connectivity: Theorem 3 and its corollary against exact traces."""
    top = levels[-1]
    rows: list[Row] = []
    full = ((10, math.inf, True), (4, math.inf, True), (10, math.inf, False))
    for (M, _, torus), tr in zip(full, study(full, levels, B, quick)):
        field = "torus" if torus else "square"
        K = float(N + M)
        law, cor = tr.summary(1.0, kind="law"), tr.summary(1.0, kind="corollary")
        t_exact, t_se = translation_gain(tr.gain[tr.localizable], top)
        _, t_law = agent_law_eigenvalues(N, M, 1, 1.0)
        rows.append(
            _row_vs_exact(
                f"full connectivity, {field}, M = {M}: Theorem 3 vs exact Tr(S^-1), N~ = {top}",
                law.law_mean,
                law,
                -1,
                K,
                f"the law's translation eigenvalue (M - 1)/(2K) = {float(t_law):.4f} per new agent "
                f"vs exact {t_exact:.4f} +- {t_se:.4f} (leading order M/(2K) = {M / (2 * K):.4f}); "
                "its 1/K terms are not consistent there (the gap ~ 1/(M^2 - 1) on a torus)"
                if torus
                else "in a bounded field the directions from a uniform new agent are not "
                "uniform (the law ignores boundary effects)",
            )
        )
        rows.append(
            _row_vs_exact(
                f"full connectivity, {field}, M = {M}: corollary vs exact Tr(S^-1), N~ = {top}",
                cor.law_mean,
                cor,
                -1,
                K,
                f"the corollary drops the 1/K terms, in particular the 1 1^T coupling that leaves "
                f"the common translation only ~M/(2K) per new agent instead of 1/2; as N~ grows "
                f"its relative error tends to about -1/(M + 1) = {-1 / (M + 1):.3f} whatever N: it "
                "needs M >> 1, not N >> 1",
            )
        )
        if M == 4 and torus:
            rows.append(
                Row(
                    "full connectivity, torus, M = 4: gain per new agent along the common "
                    "translation",
                    float(t_law),
                    t_exact,
                    se=t_se,
                    tol=Z * t_se / t_exact + 1.0 / K,
                    verdict="ERRATUM"
                    if abs(float(t_law) - t_exact) > (Z * t_se + t_exact / K)
                    else "PASS",
                    note=f"law (rho/2)(1 - (N+1)/K) = (M-1)/(2K); a translation moves the existing "
                    "agents relative to the anchors only, so the exact gain is the parallel sum "
                    f"of the new agent's agent and anchor information, ~ M/(2K) = "
                    f"{M / (2 * K):.4f}",
                )
            )
    return rows


def _large_network_rows(B: int, top: int) -> list[Row]:
    """1b. The corollary for N = 40 (full size only): its error is set by M, not N."""
    rows: list[Row] = []
    (tr,) = law_study(
        "agents", [{"n_agents": 40, "n_anchors": 4, "radius": math.inf, "size": SIZE,
                    "torus": True}], [top], n_deployments=B // 3, seed=SEED,
    )  # fmt: skip
    cor = tr.summary(1.0, kind="corollary")
    rows.append(
        _row_vs_exact(
            f"full connectivity, torus, N = 40, M = 4: corollary vs exact, N~ = {top}",
            cor.law_mean,
            cor,
            -1,
            44.0,
            "doubling N does not help (compare N = 20): the error is set by M",
        )
    )
    return rows


def _finite_radius_rows(B: int, levels: list[int], quick: bool) -> list[Row]:
    """2. Finite radius: the law's correction is indefinite; the corollary against exact traces."""
    top = levels[-1]
    rows: list[Row] = []
    finite = ((4, RADIUS, True), (4, RADIUS, False))
    for (M, _, torus), tr in zip(finite, study(finite, levels, B, quick)):
        field = "torus" if torus else "square"
        rho = (rho_torus if torus else rho_square)(RADIUS, SIZE)
        K = rho * (N + M)
        t_exact, t_se = translation_gain(tr.gain, top)
        _, t_law = agent_law_eigenvalues(N, M, 1, rho)
        try:
            tr.law(rho)
            raised = ""
        except LawNotApplicableError as exc:
            raised = f"LawNotApplicableError: {exc.condition} fails (K = {K:.3g})"
        rows.append(
            Row(
                f"R = {RADIUS:g} m, {field}: Theorem 3's correction is an information gain "
                "(translation eigenvalue per new agent)",
                float(t_law),
                t_exact,
                se=t_se,
                tol=Z * t_se / t_exact,
                verdict="ERRATUM",
                note=f"rho = {rho:.4f}, K = rho (N + M) = {K:.3g} < N + 1 = {N + 1}: the law's "
                f"eigenvalue (rho/2)(1 - (N+1)/K) is negative, so F + g C is indefinite for large "
                f"N~; {raised}. The exact gain is PSD",
            )
        )
        cor = tr.summary(rho, kind="corollary")
        rows.append(
            _row_vs_exact(
                f"R = {RADIUS:g} m, {field}, M = 4: corollary vs exact Tr(S^-1), N~ = {top}",
                cor.law_mean,
                cor,
                -1,
                K,
                "finite radius: the gain couples only agents within 2R, and the common translation "
                "gains far less than rho/2",
                note=f"rho = {rho:.4f}",
            )
        )
    return rows


def _structure_rows(top: int, quick: bool) -> list[Row]:
    """The structure of the exact gain at R_STRUCT (torus), from the gain itself."""
    rows: list[Row] = []
    rho = rho_torus(R_STRUCT, SIZE)
    K = rho * (N + 4)
    (tr,) = study([(4, R_STRUCT, True)], [top], 10 if quick else 60, quick)
    Ps, gain = tr.agents, tr.gain
    near, far = pair_couplings(Ps, gain, R_STRUCT, top)
    law_off = -0.5 * rho / K
    rows.append(
        Row(
            f"R = {R_STRUCT:g} m, torus: xx coupling per new agent of agents farther apart than 2R",
            law_off,
            float(np.abs(far).max()) if far.size else 0.0,
            tol=0.0,
            verdict="ERRATUM",
            note=f"the law's dense -rho/(2K) 1 1^T couples every pair; two agents farther "
            f"than 2R never share a new agent, so the exact entry is 0 ({far.size} "
            "entries, largest |value| shown). Corrected: the coupling of k and l is "
            "-(2/K) E[(e_k.e_l) e_k e_l^T; both within R], supported on |u_k - u_l| <= 2R",
        )
    )
    se_near = float(near.std(ddof=1) / math.sqrt(near.size))
    tol = Z * se_near / abs(float(near.mean())) + 1.0 / K
    rows.append(
        Row(
            f"R = {R_STRUCT:g} m, torus: mean xx coupling per new agent of agents within 2R",
            law_off,
            float(near.mean()),
            se=se_near,
            tol=tol,
            verdict="PASS" if abs(law_off / near.mean() - 1) <= tol else "ERRATUM",
            note="the law's 'N -> rho (N + M)' keeps the full coupling -rho/(2K) for "
            "every pair, while only a lens of the disk is shared",
        )
    )
    diag = np.einsum("bii->b", gain) / (2 * N * top)
    se_d = float(diag.std(ddof=1) / math.sqrt(diag.size))
    law_d = 0.5 * rho * (1.0 - 2.0 / K)
    rows.append(
        Row(
            f"R = {R_STRUCT:g} m, torus: mean diagonal gain per new agent",
            law_d,
            float(diag.mean()),
            se=se_d,
            tol=Z * se_d / float(diag.mean()) + 1.0 / K,
            note="(rho/2)(1 - 2/K), the I and 1 1^T terms together: the law's diagonal is "
            "right; its off-diagonal structure is not",
        )
    )
    return rows


def _g_scaling_rows() -> list[Row]:
    """3. The increment scales with g, not 1/g (erratum 3)."""
    rows: list[Row] = []
    P, Q, Zn = uniform_deployments(1, (N, 10, 200), SIZE, rng=SEED + 3)
    base, big = _enlarged_network(P[0], Q[0], Zn[0], SIZE)
    n_big = len(big) - 10
    keep = list(range(N)) + list(range(n_big, n_big + N))
    sigma = 0.5
    g = 1.0 / sigma**2
    inc_g = schur_complement(fisher_matrix(big, Gaussian(sigma)), keep) - fisher_matrix(
        base, Gaussian(sigma)
    )
    inc_1 = schur_complement(geometry_matrix(big), keep) - geometry_matrix(base)
    ratio = float(np.sum(inc_g * inc_1) / np.sum(inc_1 * inc_1))
    resid = float(np.abs(inc_g - ratio * inc_1).max() / np.abs(inc_g).max())
    rows.append(
        Row(
            f"erratum 3: Schur increment with g = {g:g} over the increment with g = 1 "
            "(Theorem 3 prints 1/g)",
            1.0 / g,
            ratio,
            tol=1e-10,
            verdict="ERRATUM",
            note=f"exact Schur complements of the assembled network (N = {N}, M = 10, N~ = 200, "
            f"Gaussian sigma = {sigma} m); increment_g = {ratio:.12g} x increment_1 (max residual "
            f"{resid:.1e}). Corrected: F~ = F + g (rho N~/2)(...), i.e. g (F_G + C)",
        )
    )
    rows.append(Row("corrected: the increment scales as g", g, ratio, tol=1e-10))
    return rows


def _moment_rows(quick: bool) -> list[Row]:
    """4. Appendix B's angle moments, and their independence within a radius."""
    rows: list[Row] = []
    n = 200_000 if quick else 2_000_000
    pairs = ((0.25, 0.0), (1.0, 0.0), (1.5, 0.0))
    m0, *moms, m45 = angle_moments([(0.0, 0.0), *pairs, (1.0, 45.0)], n, quick)
    for key, exact_val, label in (
        ("cos4", 3 / 8, "E[cos^4] = 3/8"),
        ("cos2sin2", 1 / 8, "E[cos^2 sin^2] = 1/8"),
    ):
        mean, se = m0[key]
        rows.append(
            Row(
                f"{label}, directions to a uniform new agent within R (Monte Carlo)",
                exact_val,
                mean,
                se=se,
                tol=Z * se / mean,
            )
        )
    rows.append(
        Row(
            "E[cos^4] for the direction to a uniform point of a square field (full connectivity)",
            3 / 8,
            0.75 - math.pi / 8,
            tol=1e-9,
            verdict="ERRATUM",
            note="closed form 3/4 - pi/8 = 0.3573 (and E[cos^2 sin^2] = pi/8 - 1/4 = 0.1427): "
            "directions to a uniform point of a square are not U(0, 2 pi)",
        )
    )
    for (d, _), mom in zip(pairs, moms):
        mean, se = mom["xx"]
        rows.append(
            Row(
                f"independence k != l: xx term E[c_k^2 c_l^2 + c_k s_k c_l s_l | both within R], "
                f"|u_k - u_l| = {d:g} R",
                0.25,
                mean,
                se=se,
                tol=Z * se / mean,
                verdict="PASS" if abs(0.25 - mean) <= Z * se else "ERRATUM",
                note="paper: 1/4 (independent uniform angles); with a radius the directions to "
                "two agents are correlated: 1/2 as d -> 0, up to 1 as d -> 2R along x",
            )
        )
    mean, se = m45["xy"]
    rows.append(
        Row(
            "independence k != l: xy term E[c_k^2 c_l s_l + c_k s_k s_l^2 | both within R], "
            "d = R at 45 deg",
            0.0,
            mean,
            se=se,
            tol=Z * se / abs(mean),
            verdict="PASS" if abs(mean) <= Z * se else "ERRATUM",
            note="paper: -> 0; the exact coupling has xy blocks along the pair's direction",
        )
    )
    return rows


def _validity_rows(quick: bool) -> list[Row]:
    """5. The validity condition: M = 0, and the smallest eigenvalue of C."""
    rows: list[Row] = []
    (tr0,) = study([(0, math.inf, True)], [200], 5, quick)
    gain0 = tr0.gain
    t0, _ = translation_gain(gain0, 200)
    scale = float(np.mean(np.einsum("bii->b", gain0)) / (2 * N * 200))
    _, t_law0 = agent_law_eigenvalues(N, 0, 1, 1.0)
    try:
        agent_law_correction(N, 0, 200, 1.0)
        raised = "no error raised"
    except LawNotApplicableError as exc:
        raised = f"LawNotApplicableError ({exc.condition})"
    rows.append(
        Row(
            "M = 0, full connectivity: gain per new agent along the common translation",
            float(t_law0),
            t0,
            tol=1e-12 * scale,
            verdict="ERRATUM",
            note=f"exact: 0 to rounding (|value| {abs(t0):.1e}, diagonal scale {scale:.3g}) by "
            f"translation invariance; the law's is -1/(2N), and F_G is itself singular along "
            f"translations when M = 0, so F + g C is indefinite for every N~ > 0; crlb raises "
            f"{raised}",
        )
    )
    C = agent_law_correction(N, 10, 100, 1.0)
    lam = np.linalg.eigvalsh(C)
    bulk, trans = agent_law_eigenvalues(N, 10, 100, 1.0)
    rows.append(
        Row(
            "validity condition: smallest eigenvalue of C = (rho N~/2)(1 - (N+1)/(rho(N+M)))",
            float(trans),
            float(lam[0]),
            tol=1e-12,
            note=f"C is PSD iff rho (N + M) >= N + 1; bulk eigenvalue {float(bulk):g} "
            f"(eigvalsh: {lam[2]:g})",
        )
    )
    return rows


if __name__ == "__main__":
    check_main(main)
