r"""Check of the mobile case (Section V, Theorem "Mobile case", Appendix C).

Claim (paper's notation). With ``eta = [u_R1; u_I1; ...; u_RT; u_IT]``,
independent ranging noise and INS velocity readings
``s_t(m) = u_t(m) - u_{t-1}(m) + w_t(m)``, ``w_t(m) ~ N(0, sigma_INS^2)``,

    F = g(p_NOISE) F_G + (1 / sigma_INS^2) F_INS,

where (Appendix C) ``F_G = blockdiag(F_G(1), ..., F_G(T))`` and ``F_INS`` has
``2 / sigma_INS^2`` on the diagonal, ``-1 / sigma_INS^2`` between consecutive
steps of the same coordinate, zeros elsewhere.

What this script computes, on a small moving network (two anchors, agents on
a road, Gaussian ranging, sigma_INS = 1 m/s, dt = 100 ms as in Section VI):

1. structure: the ranging part of ``F`` is block diagonal and ``F`` block
   tridiagonal (exact zeros);
2. ``F_INS`` from the Jacobian of the readings, ``J^T J / sigma^2`` (``J`` the
   difference matrix), against Appendix C entry by entry, and against a Monte
   Carlo estimate of ``E[score score^T]`` of the Gaussian velocity likelihood
   (through :mod:`crlb.sweep`, :func:`ins_score_task`);
3. the errata:

   * the first and last steps are in one reading each, so their diagonal
     blocks are ``1 / sigma^2``, not ``2 / sigma^2`` (Appendix C puts 2 on
     every block);
   * Appendix C's ``F_INS`` already holds ``1 / sigma_INS^2``; the theorem
     multiplies it by ``1 / sigma_INS^2`` again (an entry of m^-4, not an
     information);
   * units: ``sigma_INS`` is quoted in m/s (Section VI: 1 m/s, dt = 100 ms),
     but ``w_t`` adds to a displacement; the per-step displacement variance is
     ``(sigma_INS dt)^2``, a factor ``1/dt^2 = 100`` in information;

4. the full and causal bounds of :func:`crlb.mobile.mobile_bounds` (the
   block-tridiagonal recursions) against inversion of the whole ``F`` and of
   each causal prefix in 50-digit arithmetic (mpmath), and the infinite
   bounds of agents that have not seen an anchor yet against a dense
   eigen-analysis.

Also: the theorem's text refers to "Appendix D" for ``F_G``; the arXiv version
has appendices A to C only (``F_G(t)`` is the static matrix of Appendix A).

Run ``python paper_checks/check_mobile.py [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

import mpmath as mp
import networkx as nx
import numpy as np

from crlb.mobile import displacement_sigma, ins_information, mobile_bounds, mobile_fisher
from crlb.noise import Gaussian
from crlb.paper import CheckResult, Row, check_main
from crlb.sweep import run_sweep
from crlb.sweep import task as sweep_task

SIGMA_INS, DT = 1.0, 0.1  # Section VI: 1 m/s, 100 ms
NOISE = {"veh": Gaussian(1.0), "anchor": Gaussian(2.0)}


def scenario(n_steps: int) -> list[nx.Graph]:
    """Four cars on a road (two per direction) and two anchors; car 3 sees an anchor late.

    Cars 0 and 1 range to both anchors from the start; car 2 ranges to car 0
    only; car 3 has no link until step 4, then ranges to anchor B. So at step 1
    cars 2 and 3 cannot be localized causally (one range, or none).
    """
    graphs = []
    for t in range(n_steps):
        G = nx.Graph()
        G.add_node(0, pos=(1.34 * t, 0.0))
        G.add_node(1, pos=(5.0 + 1.34 * t, 4.0))
        G.add_node(2, pos=(40.0 - 1.34 * t, 8.0))
        G.add_node(3, pos=(60.0 - 1.34 * t, 12.0))
        G.add_node("A", pos=(10.0, -15.0), anchor=True)
        G.add_node("B", pos=(30.0, 25.0), anchor=True)
        G.add_edges_from([(0, "A"), (0, "B"), (1, "A"), (1, "B")], link_class="anchor")
        G.add_edges_from([(0, 1), (0, 2)], link_class="veh")
        if t >= 3:
            G.add_edge(3, "B", link_class="anchor")
        graphs.append(G)
    return graphs


def difference_jacobian(T: int, n: int) -> np.ndarray:
    """d s / d eta for s_t = u_t - u_{t-1}, t = 2..T: shape ((T-1) n, T n)."""
    D = np.diff(np.eye(T), axis=0)  # row t: -e_t + e_{t+1}
    return np.kron(D, np.eye(n))


ENTRIES = (((0, 0), "t = 1"), ((1, 1), "t = 2"), ((0, 1), "(1, 2)"))  # of E[score score^T]


@sweep_task("paper_checks.check_mobile:ins_score_task")  # its name in crlb 0.1
def ins_score_task(params, rng) -> dict[str, np.ndarray]:
    """Sweep unit: sums over ``samples`` draws of the products of the INS score entries in
    :data:`ENTRIES`, and of their squares (one coordinate, ``T`` steps, ``sigma`` [m])."""
    T, sigma = params["T"], params["sigma"]
    J1 = difference_jacobian(T, 1)
    w = rng.normal(0.0, sigma, size=(params["samples"], T - 1))
    score = w @ J1 / sigma**2  # gradient of the log-likelihood at the true eta
    prod = np.stack([score[:, i] * score[:, j] for (i, j), _ in ENTRIES], axis=1)
    return {"n": params["samples"], "sum": prod.sum(axis=0), "sumsq": (prod**2).sum(axis=0)}


def _agent_blocks(C: np.ndarray, N: int, d: int) -> np.ndarray:
    idx = np.arange(N)[:, None] + N * np.arange(d)[None, :]
    return C[idx[:, :, None], idx[:, None, :]]


def _mp_inverse_blocks(F: np.ndarray, starts: list[int], n: int, N: int, d: int) -> np.ndarray:
    """Agent blocks of the diagonal blocks ``[start, start + n)`` of (F + 1e-30 I)^{-1}, 50 digits.

    The double-precision inverse of these ill-conditioned matrices (kappa ~ 1e7:
    an agent ranging to one anchor is localized along the tangent by its motion
    only) is itself accurate to ~kappa eps ~ 1e-9, so the reference is computed
    in 50-digit arithmetic. The 1e-30 I regularization makes singular F (agents
    not identifiable yet) invertible; it changes identifiable blocks C by about
    1e-30 ||C||^2, far below double precision, and the 50 digits cover the
    1e30 entries it creates in the non-identifiable directions.
    """
    with mp.workdps(50):
        M = mp.matrix(F.tolist()) + mp.mpf("1e-30") * mp.eye(F.shape[0])
        Minv = M**-1
        out = []
        for s in starts:
            C = np.array([[float(Minv[s + i, s + j]) for j in range(n)] for i in range(n)])
            out.append(_agent_blocks(C, N, d))
    return np.stack(out)


def _dense_identifiable(F: np.ndarray, rows: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eigh(F)
    null = V[:, w <= 1e-12 * w[-1]]
    return np.max(np.sum(null**2, axis=1)[rows], axis=1) <= 1e-8


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Compute both sides of each claim, print the table, return the result.

    Parameters
    ----------
    quick : bool
        Small sizes (T = 6, 2e4 Monte Carlo samples) instead of T = 16, 4e5.
    out : str or Path, optional
        Directory for ``check_mobile.md`` and ``check_mobile.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    T = 6 if quick else 16
    R = 20_000 if quick else 400_000
    graphs = scenario(T)
    N, d = 4, 2
    n = N * d
    sigma = displacement_sigma(sigma_ins=SIGMA_INS, dt=DT)  # 0.1 m
    F = mobile_fisher(graphs, NOISE, sigma_ins=SIGMA_INS, dt=DT).toarray()
    FINS = ins_information(N, T, sigma, dim=d).toarray()
    rows = _structure_rows(F, FINS, T, n)
    rows += _ins_rows(FINS, T, n, sigma)
    rows += _score_rows(T, R, sigma, quick)
    rows += _bound_rows(graphs, F, T, N, d)
    result = CheckResult(
        name="check_mobile",
        claim="Mobile case: F = g F_G + F_INS, block tridiagonal; full and causal CRLB",
        rows=rows,
    )
    return result.finish(out)


def _structure_rows(F: np.ndarray, FINS: np.ndarray, T: int, n: int) -> list[Row]:
    """1. Structure: F_G block diagonal, F block tridiagonal (blocks of size ``n``)."""
    rows: list[Row] = []
    FG = F - FINS
    off_g, off_f = 0.0, 0.0
    for a in range(T):
        for b in range(T):
            blk = np.abs(F[a * n : (a + 1) * n, b * n : (b + 1) * n]).max()
            if a != b:
                off_g = max(off_g, np.abs(FG[a * n : (a + 1) * n, b * n : (b + 1) * n]).max())
            if abs(a - b) > 1:
                off_f = max(off_f, blk)
    rows.append(Row("F_G block diagonal: max abs F_G(t, t'), t != t'", 0.0, off_g, tol=0.0))
    rows.append(Row("F block tridiagonal: max abs F(t, t'), abs(t - t') > 1", 0.0, off_f, tol=0.0))
    return rows


def _ins_rows(FINS: np.ndarray, T: int, n: int, sigma: float) -> list[Row]:
    """2. F_INS: the Jacobian route, Appendix C's entries, the theorem's scale and units."""
    rows: list[Row] = []
    J = difference_jacobian(T, n)
    exact = J.T @ J / sigma**2
    np_gap = np.abs(FINS - exact).max() / np.abs(exact).max()
    rows.append(
        Row(
            "crlb F_INS = J^T J / sigma^2 (max entry gap)",
            1.0 + np_gap,
            1.0,
            tol=1e-14,
            note="J: difference matrix of s_t = u_t - u_{t-1}",
        )
    )
    q = 1.0 / sigma**2
    rows.append(
        Row("F_INS interior diagonal (1 < t < T) = 2/sigma^2", 2 * q, exact[n, n], tol=1e-14)
    )
    rows.append(Row("F_INS off-diagonal (t, t+1) = -1/sigma^2", -q, exact[0, n], tol=1e-14))
    end_note = "one velocity reading involves u_{1} (u_{T}), two involve interior steps: 1/sigma^2"
    rows.append(
        Row(
            "F_INS diagonal at t = 1 (Appendix C: 2/sigma^2)",
            2 * q,
            exact[0, 0],
            tol=1e-14,
            verdict="ERRATUM",
            note=end_note,
        )
    )
    last = (T - 1) * n
    rows.append(
        Row(
            "F_INS diagonal at t = T (Appendix C: 2/sigma^2)",
            2 * q,
            exact[last, last],
            tol=1e-14,
            verdict="ERRATUM",
            note=end_note,
        )
    )
    # Theorem: (1/sigma_INS^2) F_INS with F_INS of Appendix C (which holds 1/sigma^2 already)
    rows.append(
        Row(
            "Theorem: interior diagonal of F_INS/sigma^2 = 2/sigma^4",
            2 * q**2,
            exact[n, n],
            tol=1e-14,
            verdict="ERRATUM",
            note=f"scale counted twice: 2/sigma^4 = {2 * q**2:g} m^-4 vs 2/sigma^2 = {2 * q:g} "
            "m^-2 at sigma = 0.1 m; F = g F_G + F_INS with F_INS of Appendix C",
        )
    )
    rows.append(
        Row(
            "Units: interior information with w ~ N(0, sigma_INS^2) in m (sigma_INS = 1)",
            2 / SIGMA_INS**2,
            exact[n, n],
            tol=1e-14,
            verdict="ERRATUM",
            note="sigma_INS = 1 m/s and dt = 0.1 s give a displacement sigma of "
            f"{sigma:g} m: 2/(sigma_INS dt)^2 = {2 * q:g} m^-2, not 2 m^-2",
        )
    )
    return rows


def _score_rows(T: int, R: int, sigma: float, quick: bool) -> list[Row]:
    """3. F_INS by Monte Carlo of the score outer product (one coordinate, T steps, R draws)."""
    rows: list[Row] = []
    per_unit = 20_000
    ds = run_sweep(
        ins_score_task,
        {"T": [T], "sigma": [sigma], "samples": [per_unit]},
        replicates=R // per_unit,
        seed=20240611,
        workers=1 if quick else None,
        quiet=quick,
    )
    draws = float(ds["n"].sum())
    means = ds["sum"].values.reshape(-1, len(ENTRIES)).sum(axis=0) / draws
    msq = ds["sumsq"].values.reshape(-1, len(ENTRIES)).sum(axis=0) / draws
    J1 = difference_jacobian(T, 1)
    for k, ((i, j), label) in enumerate(ENTRIES):
        est, se = means[k], np.sqrt((msq[k] - means[k] ** 2) / draws)
        paper = (J1.T @ J1 / sigma**2)[i, j]
        rows.append(
            Row(
                f"F_INS {label} entry by Monte Carlo of E[score score^T]",
                paper,
                est,
                se=se,
                tol=5 * se / abs(est),
                note="5 standard errors",
            )
        )
    return rows


def _bound_rows(graphs: list[nx.Graph], F: np.ndarray, T: int, N: int, d: int) -> list[Row]:
    """4. Bounds: the recursions against inversion in 50-digit arithmetic, and the
    non-identifiable pairs against a dense eigen-analysis."""
    rows: list[Row] = []
    n = N * d
    b = mobile_bounds(graphs, NOISE, sigma_ins=SIGMA_INS, dt=DT)
    rowsN = np.arange(N)[:, None] + N * np.arange(d)[None, :]
    ok = _dense_identifiable(F, np.concatenate([rowsN + t * n for t in range(T)])).reshape(T, N)
    full_ref = _mp_inverse_blocks(F, [t * n for t in range(T)], n, N, d)
    gap_full = np.abs(b.full_cov[ok] - full_ref[ok]).max() / np.abs(full_ref[ok]).max()
    rows.append(
        Row(
            "full CRLB: recursion vs F^-1 blocks in 50 digits (max gap)",
            1.0 + gap_full,
            1.0,
            tol=1e-9,
            note=f"{int(ok.sum())} of {ok.size} (step, agent) pairs identifiable",
        )
    )
    rows.append(
        Row(
            "full CRLB: non-identifiable (step, agent) pairs, dense eigh vs recursion",
            float((~ok).sum()),
            float((~b.full_localizable).sum()),
            tol=0.0,
        )
    )
    gap_c, n_inf, same = 0.0, 0, True
    for t in range(1, T + 1):
        Ft = mobile_fisher(graphs[:t], NOISE, sigma_ins=SIGMA_INS, dt=DT).toarray()
        okt = _dense_identifiable(Ft, rowsN + (t - 1) * n)
        n_inf += int((~okt).sum())
        same &= bool(np.array_equal(okt, b.causal_localizable[t - 1]))
        ref = _mp_inverse_blocks(Ft, [(t - 1) * n], n, N, d)[0]
        if okt.any():
            gap = np.abs(b.causal_cov[t - 1][okt] - ref[okt]).max() / np.abs(ref[okt]).max()
            gap_c = max(gap_c, gap)
    rows.append(
        Row(
            "causal CRLB: recursion vs inverse of each prefix in 50 digits (max gap)",
            1.0 + gap_c,
            1.0,
            tol=1e-9,
            note="prefix: steps 1..t, measurements and readings up to t",
        )
    )
    rows.append(
        Row(
            "causal CRLB: non-identifiable (step, agent) pairs, dense eigh vs recursion",
            float(n_inf),
            float((~b.causal_localizable).sum()),
            tol=0.0,
            verdict=None if same else "FAIL",
            note="inf at t = 1 for cars 2 and 3 (one range, or none); same pattern: "
            f"{'yes' if same else 'NO'}",
        )
    )
    return rows


if __name__ == "__main__":
    check_main(main)
