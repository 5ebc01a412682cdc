r"""Beyond the paper: the scaling laws that hold in bounded fields (squares, rectangles, polygons).

Claim. Theorems 2 and 3 ignore boundary effects, so in a bounded field the
anchor law stays 10-32% off whatever ``M~`` (``check_anchor_law``) and the
agent law is not an information matrix at finite radius
(``check_agent_law``). Replacing the average ``rho/2 I`` by what a random
node really gives each agent in the field restores laws whose error shrinks
like the torus law's, ``~ 1/(rho M~)``:

* anchors: ``Tr(F~^-1) ~ (1/g) Tr((F_G + M~ D)^-1)``, ``D = blockdiag(Phi(u_k))``,
  ``Phi(u) = (1/|A|) int_{A ∩ B(u, R)} e e^T da`` (exact disk-polygon
  integrals, :func:`crlb.scaling.anchor_coverage`);
* agents (new agents ranging to the existing nodes within R):
  ``(1/g) Tr((F_G + N~ Gamma)^-1)``, ``Gamma = E_w[S(w)]`` the expected Schur
  increment of one new agent (:func:`crlb.scaling.agent_increment`), PSD
  by construction.

Both are ``Tr(E[F~]^-1)`` exactly, so they lie below the exact mean by a
Jensen gap only.

What this script computes:

1. the integrals: a disk inside the field (``pi R^2/|A| I/2``), the torus
   (``rho_torus/2 I``, also for ``R > L/2``; the bounded law is then Theorem
   2), Monte Carlo of the coverage moments in an L-shaped field with their
   standard errors, ``rho_field`` of a square given as a polygon against
   ``rho_square``;
2. the anchor law: N = 20, M = 6, R = 30 m, in a 100 m square, a 200 x 50 m
   rectangle and an L shape of the same area (10^4 m^2), ``M~ = 10..10^4``:
   the exact mean (:func:`crlb.scaling.law_study`, same deployments) against
   the bounded law and Theorem 2 with the field's mean link probability
   (``rho_field``), and the log-log slope of the bounded law's gap;
3. the agent law at R = 35 m (N = 20, M = 4; a torus and the square), where
   Theorem 3 is not an information matrix: the gain per new agent along the
   common translation, the PSD increment and its support (no coupling beyond
   2R), the finite-radius law against the exact ``Tr(S^-1)``, and full
   connectivity in the square;
4. first order in ``N~``: the exact bound when the new agents also range to
   each other, next to the law.

Tolerances (not tuned): ``4`` standard errors plus the Jensen allowance. For
the anchor law, :func:`crlb.scaling.anchor_law_allowance`, ``J/M~ +
(7/4)(J/M~)^2`` with ``J = sum_k Q_k / sum_k Tr(Phi_k^-1)`` (leading order,
``F_G`` neglected; on the torus exactly Theorem 2's ``2/m + 7/m^2``); for
Theorem 2 in the field, ``2/m + 7/m^2`` at ``m = rho_field M~``. For the
agent law, the second-order term of the same expansion,
``a = N~ E_w[Tr(G Y G Y G)] / Tr(G)`` with ``G = (F_G + N~ Gamma)^-1`` and
``Y = S(w) - Gamma`` (estimated over random ``w``), plus ``(7/4) a^2``.
Where the allowance exceeds :data:`NO_CLAIM` = 1/2 (``rho M~`` below about
8) neither law makes a claim: the neglected orders of the expansion are then
as large as the allowance, and the exact mean is dominated by the rare
deployments whose network is barely localizable (strictly it does not exist:
an agent with two links at angle theta has a trace ``~ 1/sin^2 theta``). The
same threshold marks the design tool's law answers as unreliable. (At 1000
deployments the 4:1 rectangle's mean at ``M~ = 30``, ``rho M~ = 5.9``, was
``154 +- 140`` m^2, the law 94% below it.)

Run ``python paper_checks/check_bounded_laws.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from crlb.linalg import dense_inverse_blocks
from crlb.paper import CheckResult, Row, check_main
from crlb.scaling import (
    AgentTrials,
    AnchorTrials,
    Field,
    agent_law_eigenvalues,
    anchor_coverage,
    anchor_law,
    bounded_anchor_law,
    coverage_moments,
    geometry_matrices,
    law_study,
    new_agent_gain,
    rho_field,
    rho_square,
    rho_torus,
    trace_inverse,
)

N_AGENTS, N_ANCHORS, RADIUS = 20, 6, 30.0  # the anchor-law study (as check_anchor_law)
AREA = 1.0e4  # m^2, every field
_A = math.sqrt(AREA / 3.0)  # the L shape: a 2a x 2a square without its top-right a x a
FIELDS = (
    ("square", Field.square(100.0)),
    ("rectangle 4:1", Field.rectangle(200.0, 50.0)),
    (
        "L shape",
        Field.polygon([(0, 0), (2 * _A, 0), (2 * _A, _A), (_A, _A), (_A, 2 * _A), (0, 2 * _A)]),
    ),
)
AGENT_N, AGENT_M, AGENT_R = 20, 4, 35.0  # the agent-law study (as check_agent_law)
NO_CLAIM = 0.5  # a Jensen allowance above this: the expansion, and the mean, are not to be trusted
Z = 4.0  # standard errors
SEED = 20240605


def theorem2_allowance(m: np.ndarray) -> np.ndarray:
    """``2/m + 7/m^2``, ``m = rho M~`` (the allowance of ``check_anchor_law``)."""
    return 2.0 / m + 7.0 / m**2


def fit_slope(levels, gap, se) -> tuple[float, float]:
    """Weighted least-squares slope of ``log|gap|`` against ``log M~`` and its s.e."""
    x, y = np.log(levels), np.log(np.abs(gap))
    w = (np.abs(gap) / se) ** 2
    X = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(X.T @ (w[:, None] * X))
    beta = cov @ X.T @ (w * y)
    return float(beta[1]), float(math.sqrt(cov[1, 1]))


def anchor_study(levels, n_deployments: int, quick: bool) -> list[AnchorTrials]:
    """The exact Monte Carlo and both anchor laws in every field of :data:`FIELDS`."""
    cases = [
        {"n_agents": N_AGENTS, "n_anchors": N_ANCHORS, "radius": RADIUS, "field": f}
        for _, f in FIELDS
    ]
    return law_study(
        "anchors", cases, levels, n_deployments=n_deployments, seed=SEED, bounded=True,
        workers=1 if quick else None, quiet=quick,
    )  # fmt: skip


def agent_study(fields, levels, n_deployments: int, quick: bool, *, n_anchors=AGENT_M,
                radius=AGENT_R) -> list[AgentTrials]:  # fmt: skip
    """The exact Schur complements and the finite-radius law in each field."""
    cases = [
        {"n_agents": AGENT_N, "n_anchors": n_anchors, "radius": radius, "field": f} for f in fields
    ]
    return law_study(
        "agents", cases, levels, n_deployments=n_deployments, seed=SEED + 1, bounded=True,
        workers=1 if quick else None, quiet=quick,
    )  # fmt: skip


def agent_allowance(t: AgentTrials, draws: int, rng) -> np.ndarray:
    """The second-order Jensen term of the finite-radius law at each level, pooled.

    ``sum_b N~ E_w[Tr(G Y G Y G)] / sum_b Tr(G)``, ``G = (F_G + N~ Gamma)^-1``,
    ``Y = S(w) - Gamma``; ``E_w`` over ``draws`` uniform new agents per deployment.
    """
    f = t.field()
    L = f.size if f.is_torus else None
    num = np.zeros(t.n_new_agents.size)
    den = np.zeros(t.n_new_agents.size)
    for b in np.flatnonzero(t.localizable):
        w = f.sample(rng, draws)
        P = np.broadcast_to(t.agents[b], (draws, *t.agents[b].shape))
        Q = np.broadcast_to(t.anchors[b], (draws, *t.anchors[b].shape))
        S = new_agent_gain(P, Q, w[:, None, :], t.params["radius"], torus=L)  # (draws, n, n)
        for i, n_new in enumerate(t.n_new_agents):
            G = np.linalg.inv(t.base[b] + n_new * t.increment[b])
            SG = S @ G
            second = np.einsum("dij,dji->d", G @ SG, SG).mean()  # E Tr(G S G S G)
            mean_part = np.trace(G @ t.increment[b] @ G @ t.increment[b] @ G)
            num[i] += n_new * (second - mean_part)
            den[i] += np.trace(G)
    a = num / den
    return a + 1.75 * a * a


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """The bounded-field laws against exact Monte Carlo in a square, a rectangle and an L shape.

    Parameters
    ----------
    quick : bool
        100 deployments and ``M~`` up to 3000, 12 agent deployments (seconds)
        instead of 1000 deployments up to ``10^4`` and 60 agent deployments.
    out : path, optional
        Directory for ``check_bounded_laws.md`` and ``.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    rng = np.random.default_rng(SEED)
    rows = _integral_rows(quick, rng)
    B = 100 if quick else 1000
    levels = [10, 30, 100, 300, 1000, 3000] + ([] if quick else [10000])
    for (name, _), t in zip(FIELDS, anchor_study(levels, B, quick)):
        rows += _anchor_rows(name, t)
    agent_rows, square = _agent_rows(quick, rng)
    rows += agent_rows
    rows += _link_rows(square, quick)
    result = CheckResult(
        name="check_bounded_laws",
        claim="beyond the paper: in bounded fields Tr((F_G + M~ D)^-1), D the per-agent expected "
        "information, has a gap ~ 1/(rho M~); Theorem 3 at finite radius with the exact "
        "expected Schur increment",
        rows=rows,
    )
    return result.finish(out)


# ------------------------------------------------------------------ 1. the integrals


def _integral_rows(quick: bool, rng) -> list[Row]:
    rows: list[Row] = []
    sq = Field.square(100.0)
    Phi = anchor_coverage(np.array([[50.0, 50.0]]), RADIUS, sq)[0]
    disk = math.pi * RADIUS**2 / AREA / 2.0
    rows.append(
        Row(
            "Phi(u) of a disk inside the field = pi R^2/|A| I/2 (closed form)",
            disk,
            float(Phi[0, 0]),
            tol=1e-13,  # a sum of four closed-form edge terms
            note=f"largest entry error {np.abs(Phi - disk * np.eye(2)).max():.1e}",
        )
    )
    for R in (30.0, 70.0):
        Pt = anchor_coverage(np.zeros((1, 2)), R, Field.torus(100.0))[0]
        ref = rho_torus(R, 100.0) / 2.0
        rows.append(
            Row(
                f"torus: Phi = rho_torus/2 I, R = {R:g} m ({'>' if R > 50 else '<='} L/2)",
                ref,
                float(Pt[0, 0]),
                tol=1e-13,
                note=f"largest entry error {np.abs(Pt - ref * np.eye(2)).max():.1e}",
            )
        )
    rows.append(_torus_reduction_row(rng))
    L_shape = FIELDS[2][1]
    U = np.array([[1.2 * _A, 0.8 * _A], [0.9 * _A, 0.9 * _A], [0.5 * _A, 1.9 * _A], [5.0, 5.0]])
    m = coverage_moments(U, 60.0, L_shape)
    n = 400_000 if quick else 4_000_000
    acc, acc2 = np.zeros_like(m), np.zeros_like(m)
    for _ in range(n // 200_000):
        X = L_shape.sample(rng, 200_000)
        d = X[None] - U[:, None]
        phi = np.arctan2(d[..., 1], d[..., 0])
        inside = np.hypot(d[..., 0], d[..., 1]) <= 60.0
        v = np.stack([inside * f(k * phi) for k, f in ((0, np.cos), (2, np.cos), (2, np.sin),
                                                       (4, np.cos), (4, np.sin))], -1)  # fmt: skip
        acc += v.sum(axis=1)
        acc2 += (v * v).sum(axis=1)
    mean = acc / n
    se = np.sqrt(np.maximum(acc2 / n - mean**2, 0.0) / n)
    names = ("at the reflex corner", "near the reflex corner", "near an edge", "in a corner")
    for k, where in enumerate(names):
        zmax = float(np.max(np.abs(m[k] - mean[k]) / se[k]))
        rows.append(
            Row(
                f"L shape, R = 60 m, agent {where}: coverage |A ∩ B(u,R)|/|A| vs Monte Carlo",
                float(m[k, 0]),
                float(mean[k, 0]),
                se=float(se[k, 0]),
                tol=Z * float(se[k, 0] / mean[k, 0]),
                verdict="PASS" if zmax <= Z else "FAIL",
                note=f"all five moments (1, cos 2phi, sin 2phi, cos 4phi, sin 4phi) within "
                f"{zmax:.2f} s.e. of {n} uniform anchors",
            )
        )
    poly_sq = Field.polygon(sq.vertices)
    rows.append(
        Row(
            "rho_field of the square given as a polygon = rho_square (closed form)",
            rho_field(RADIUS, poly_sq),
            rho_square(RADIUS, 100.0),
            tol=1e-5,  # the composite rule's error, ~1e-6 absolute
            note="the integral of the exact coverage over a triangulation",
        )
    )
    return rows


def _torus_reduction_row(rng) -> Row:
    P = rng.uniform(0.0, 100.0, size=(1, N_AGENTS, 2))
    Q = rng.uniform(0.0, 100.0, size=(1, N_ANCHORS, 2))
    F = geometry_matrices(P, Q, RADIUS, torus=100.0)[0]
    D = anchor_coverage(P[0], RADIUS, Field.torus(100.0))
    levels = [10, 100, 1000]
    new = bounded_anchor_law(F, D, levels)
    old = anchor_law(F, levels, rho=rho_torus(RADIUS, 100.0))
    return Row(
        "torus: the bounded law is Theorem 2 (one deployment, M~ = 10, 100, 1000)",
        float(old[0]),
        float(new[0]),
        tol=1e-10,
        note=f"largest relative difference {np.max(np.abs(new / old - 1)):.1e}",
    )


# ------------------------------------------------------------------ 2. the anchor law


_BOUNDARY = (
    "; tends to a constant: agents near the boundary see fewer anchors, from fewer directions; "
    "the bounded law gives each its own Phi(u)"
)


def _anchor_rows(name: str, t: AnchorTrials) -> list[Row]:
    rows: list[Row] = []
    f = t.field()
    rho = t.rho()
    new, paper = t.summary(kind="bounded"), t.summary(rho)
    allow = t.allowance()
    m = rho * new.levels
    for i, M in enumerate(new.levels):
        vacuous = allow[i] > NO_CLAIM
        tol = math.inf if vacuous else Z * new.rel_gap_se[i] + allow[i]
        rows.append(
            Row(
                f"{name}: bounded anchor law, M~ = {M}",
                float(new.law_mean[i]),
                float(new.exact_mean[i]),
                se=float(new.exact_se[i]),
                tol=float(tol),
                note=f"gap {new.rel_gap[i]:+.4f} +- {new.rel_gap_se[i]:.4f}, Jensen allowance "
                f"{allow[i]:.4f} (rho M~ = {m[i]:.1f})"
                + (f"; no claim here: the allowance exceeds {NO_CLAIM:g}" if vacuous else "")
                + f"; {f.describe()}, {new.n_used} deployments ({new.n_skipped} skipped)",
            )
        )
        p_allow = theorem2_allowance(m[i])
        ptol = math.inf if p_allow > NO_CLAIM else Z * paper.rel_gap_se[i] + p_allow
        ok = abs(paper.rel_gap[i]) <= ptol
        rows.append(
            Row(
                f"{name}: Theorem 2 with rho = rho_field = {rho:.4f}, M~ = {M}",
                float(paper.law_mean[i]),
                float(paper.exact_mean[i]),
                se=float(paper.exact_se[i]),
                tol=float(ptol),
                verdict="PASS" if ok else "ERRATUM",
                note=f"gap {paper.rel_gap[i]:+.4f} +- {paper.rel_gap_se[i]:.4f}"
                + (
                    f"; no claim here: 2/m + 7/m^2 exceeds {NO_CLAIM:g}"
                    if p_allow > NO_CLAIM
                    else ""
                )
                + ("" if ok else _BOUNDARY),
            )
        )
    fit = (m >= 100) & (np.abs(new.rel_gap) > 2 * new.rel_gap_se)
    if fit.sum() >= 2:
        slope, slope_se = fit_slope(new.levels[fit], new.rel_gap[fit], new.rel_gap_se[fit])
        M0 = float(new.levels[fit].min())
        lam = float(np.mean(t.eigenvalues[t.localizable]))
        q, tr = t.jensen[t.localizable].sum(axis=0)
        x = float(q / tr) / M0
        y = lam / (M0 * rho / 2.0)  # F_G against the anchors' information (mean tr Phi / 2)
        pre = 2.0 * y / (1.0 + y) + 1.75 * x / (1.0 + 1.75 * x)
        rows.append(
            Row(
                f"{name}: bounded law's gap ~ 1/M~ (log-log slope over rho M~ >= 100)",
                -1.0,
                slope,
                se=slope_se,
                tol=(Z * slope_se + pre) / abs(slope),
                note=f"fitted over M~ = {', '.join(str(v) for v in new.levels[fit])}; allowance "
                f"{pre:.3f}: the local slope of the leading terms (F_G damping and the "
                f"(7/4)(J/M~)^2 term) differs from -1 by at most that",
            )
        )
    return rows


# ------------------------------------------------------------------- 3. the agent law


def _agent_rows(quick: bool, rng) -> tuple[list[Row], AgentTrials]:
    """3. The finite-radius agent law on a torus and in the square (and full connectivity);
    returns the rows and the square's trials (for the rows of 4.)."""
    rows: list[Row] = []
    levels = [100, 1000] if quick else [30, 100, 300, 1000]
    # about 100% of the torus deployments and 35% of the square's are localizable
    sizes = ((Field.torus(100.0), 6 if quick else 60), (Field.square(100.0), 24 if quick else 200))
    trials = [agent_study([f], levels, B, quick)[0] for f, B in sizes]
    for (f, _), t in zip(sizes, trials):
        rows += _increment_rows(f, t)
        allow = agent_allowance(t, 300 if quick else 1000, rng)
        s = t.summary(kind="bounded")
        for i, n_new in enumerate(s.levels):
            tol = Z * s.rel_gap_se[i] + allow[i]
            rows.append(
                Row(
                    f"R = {AGENT_R:g} m, {f.kind}: finite-radius agent law vs exact Tr(S^-1), "
                    f"N~ = {n_new}",
                    float(s.law_mean[i]),
                    float(s.exact_mean[i]),
                    se=float(s.exact_se[i]),
                    tol=float(tol),
                    note=f"gap {s.rel_gap[i]:+.4f} +- {s.rel_gap_se[i]:.4f}, Jensen allowance "
                    f"{allow[i]:.4f}; Theorem 3 raises LawNotApplicableError here, its corollary "
                    f"is {t.summary(kind='corollary').rel_gap[i]:+.3f} off; {s.n_used} "
                    f"deployments ({s.n_skipped} skipped)",
                )
            )
    (full,) = agent_study([Field.square(100.0)], levels[-1:], 6 if quick else 60, quick,
                          n_anchors=10, radius=math.inf)  # fmt: skip
    s, law3 = full.summary(kind="bounded"), full.summary(1.0, kind="law")
    rows.append(
        Row(
            f"full connectivity, square, M = 10: finite-radius law (R = inf) vs exact, "
            f"N~ = {levels[-1]}",
            float(s.law_mean[0]),
            float(s.exact_mean[0]),
            se=float(s.exact_se[0]),
            tol=float(Z * s.rel_gap_se[0] + 1.0 / (AGENT_N + 10)),
            note=f"gap {s.rel_gap[0]:+.4f} +- {s.rel_gap_se[0]:.4f} (allowance 1/K as in "
            f"check_agent_law); Theorem 3 in the square: {law3.rel_gap[0]:+.4f}",
        )
    )
    return rows, trials[1]


def _increment_rows(f: Field, t: AgentTrials) -> list[Row]:
    rows: list[Row] = []
    n = AGENT_N
    v = np.zeros((2, 2 * n))
    v[0, :n] = v[1, n:] = 1.0 / math.sqrt(n)
    ok = t.localizable
    law_t = np.einsum("ai,bij,aj->b", v, t.increment[ok], v) / 2
    top = int(t.n_new_agents[-1])
    exact_t = np.einsum("ai,bij,aj->b", v, t.gain[ok], v) / (2 * top)
    se = float(exact_t.std(ddof=1) / math.sqrt(exact_t.size))
    rho = rho_torus(AGENT_R, 100.0) if f.is_torus else rho_square(AGENT_R, 100.0)
    _, th3 = agent_law_eigenvalues(AGENT_N, AGENT_M, 1, rho)
    rows.append(
        Row(
            f"R = {AGENT_R:g} m, {f.kind}: gain per new agent along the common translation, "
            "E_w[S(w)] (quadrature) vs exact",
            float(law_t.mean()),
            float(exact_t.mean()),
            se=se,
            tol=Z * se / abs(float(exact_t.mean())) + 2e-3,  # + the quadrature's error
            note=f"Theorem 3's eigenvalue there is {float(th3):+.4f} (not an information matrix); "
            f"the same {exact_t.size} deployments and {top} new agents each",
        )
    )
    lam = np.linalg.eigvalsh(t.increment[ok])
    worst = float(np.min(lam[:, 0] / lam[:, -1]))
    rows.append(
        Row(
            f"R = {AGENT_R:g} m, {f.kind}: Gamma = E_w[S(w)] is PSD (smallest eigenvalue over its "
            "largest, worst deployment)",
            worst,
            0.0,
            tol=0.0,
            verdict="PASS" if worst >= -1e-12 else "FAIL",
            note="a positive combination of PSD Schur complements; Theorem 3's correction has "
            f"the negative eigenvalue {float(th3):.4f} per new agent",
        )
    )
    d = t.agents[:, :, None, :] - t.agents[:, None, :, :]
    if f.is_torus:
        d -= f.size * np.round(d / f.size)
    far = np.hypot(d[..., 0], d[..., 1]) > 2 * AGENT_R
    far &= ok[:, None, None]
    Gxx = np.nan_to_num(t.increment[:, :n, :n])
    biggest = float(np.abs(Gxx[far]).max()) if far.any() else 0.0
    rows.append(
        Row(
            f"R = {AGENT_R:g} m, {f.kind}: Gamma couples no agents farther apart than 2R",
            0.0,
            biggest,
            tol=0.0,
            note=f"{int(far.sum())} such pairs; largest |Gamma_kl| among them (Theorem 3: "
            f"-rho/(2K) = {-0.5 * rho / (rho * (AGENT_N + AGENT_M)):.4f})",
        )
    )
    return rows


# ---------------------------------------------------------- 4. first order in N~


def _link_rows(t: AgentTrials, quick: bool) -> list[Row]:
    """New agents that also range to each other: the exact bound vs the first-order law, on
    the square's deployments of 3. (fresh new agents; at most 10 deployments)."""
    rows: list[Row] = []
    f = t.field()
    top = 300 if quick else 1000  # a dense (2(N + N~))^2 factorization per level
    keep = t.n_new_agents <= top
    levels = [int(v) for v in t.n_new_agents[keep]]
    rng = np.random.default_rng(SEED + 2)
    ok = np.flatnonzero(t.localizable)[:10]
    law = t.bounded_law()[ok][:, keep]
    without = np.empty_like(law)
    linked = np.empty_like(law)
    for j, b in enumerate(ok):
        P, Q = t.agents[b][None], t.anchors[b][None]
        Zn = f.sample(rng, levels[-1])
        gain = new_agent_gain(P, Q, Zn[None], AGENT_R, levels=levels)[0]
        without[j] = trace_inverse(t.base[b][None] + gain)
        for i, n_new in enumerate(levels):
            X = np.concatenate([P[0], Zn[:n_new]])[None]
            F = geometry_matrices(X, Q, AGENT_R)[0]
            K = X.shape[1]
            blocks = np.stack([np.arange(AGENT_N), np.arange(AGENT_N) + K], axis=1)
            cov, okb = dense_inverse_blocks(F, blocks)
            linked[j, i] = np.trace(cov, axis1=1, axis2=2).sum() if okb.all() else np.inf
    for i, n_new in enumerate(levels):
        lm, wm, km = (float(np.mean(a[:, i])) for a in (law, without, linked))
        rows.append(
            Row(
                f"new agents ranging to each other too, square, N~ = {n_new}: exact Tr(S^-1) "
                "<= exact without those links",
                wm,
                km,
                tol=math.inf,  # a property of every deployment, checked one by one
                verdict="PASS" if np.all(linked[:, i] <= without[:, i] * (1 + 1e-9)) else "FAIL",
                note=f"first-order law {lm:.4g}, exact without new-new links {wm:.4g}, with them "
                f"{km:.4g} m^2 (law {lm / km - 1:+.3f} relative to the linked network; "
                f"{len(ok)} deployments; every deployment checked); the law is first order "
                "in N~: it ignores the links among the new agents",
            )
        )
    return rows


if __name__ == "__main__":
    check_main(main)
