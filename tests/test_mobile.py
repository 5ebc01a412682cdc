"""Tests of crlb.mobile and crlb.linalg: the mobile CRLB (paper Section V, Appendix C).

Independent routes:
- F_INS against J^T J / sigma^2 built from the dense difference matrix, and against
  a Monte Carlo estimate of the score outer product;
- the recursions against dense inversion of the whole F (full bound) and of each
  prefix built from scratch (causal bound);
- a covariance-form Kalman filter / Rauch-Tung-Striebel smoother written here;
- singular cases against a dense eigen-analysis of F.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st

from crlb import Gaussian, fisher_matrix, position_bounds
from crlb._lib.jsonio import json_ready
from crlb.errors import InvalidNetworkError, InvalidParameterError
from crlb.linalg import (
    block_tridiagonal_matrix,
    filtered_information,
    marginal_covariances,
    smoothed_information,
)
from crlb.mobile import (
    MobileBounds,
    block_tridiagonal_bounds,
    displacement_sigma,
    ins_information,
    mobile_bounds,
    mobile_fisher,
)
from crlb.mobile_files import mobile_summary, read_mobile, run_mobile, write_mobile

ROOT = Path(__file__).resolve().parents[1]
FULL = os.environ.get("CRLB_FULL") == "1"

# Dense inversion of a matrix with condition number kappa is accurate to about
# kappa * n * eps. The random cases below keep kappa(F) below ~1e4 (eigenvalues of
# the blocks in [0.1, 10] or 0, link information in [0.2, 5]), so both routes agree
# to ~1e-11; 1e-9 (the brief's target) leaves a margin of 100.
RTOL = 1e-9


# --- independent references -------------------------------------------------------------------


def difference_matrix(T: int, n: int) -> np.ndarray:
    """Jacobian of s_t = u_t - u_{t-1} (t = 2..T) w.r.t. [u_1; ...; u_T], shape ((T-1) n, T n)."""
    J = np.zeros(((T - 1) * n, T * n))
    for t in range(T - 1):
        J[t * n : (t + 1) * n, t * n : (t + 1) * n] = -np.eye(n)
        J[t * n : (t + 1) * n, (t + 1) * n : (t + 2) * n] = np.eye(n)
    return J


def dense_F(G: np.ndarray, q: float) -> np.ndarray:
    """blockdiag(G_t) + q J^T J, assembled without crlb."""
    T, n, _ = G.shape
    J = difference_matrix(T, n)
    return sla.block_diag(*G) + q * J.T @ J


def agent_rows(n: int, dim: int) -> np.ndarray:
    N = n // dim
    return np.arange(N)[:, None] + N * np.arange(dim)[None, :]


def agent_blocks(C: np.ndarray, dim: int) -> np.ndarray:
    """Per-agent (d x d) blocks of an (n x n) covariance in the ordering [x..., y...]."""
    idx = agent_rows(C.shape[0], dim)
    return C[idx[:, :, None], idx[:, None, :]]


def dense_full_cov(G: np.ndarray, q: float, dim: int) -> np.ndarray:
    T, n, _ = G.shape
    Finv = np.linalg.inv(dense_F(G, q))
    return np.stack(
        [agent_blocks(Finv[t * n : (t + 1) * n, t * n : (t + 1) * n], dim) for t in range(T)]
    )


def dense_causal_cov(G: np.ndarray, q: float, dim: int) -> np.ndarray:
    """Step t: the last block of the inverse of the Fisher matrix of steps 1..t, data up to t."""
    T, n, _ = G.shape
    out = []
    for t in range(1, T + 1):
        Finv = np.linalg.inv(dense_F(G[:t], q))
        out.append(agent_blocks(Finv[(t - 1) * n :, (t - 1) * n :], dim))
    return np.stack(out)


def dense_identifiable(F: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Which agents (rows: (N, d) indices into F) are identifiable, from eigh of F.

    The test cases are built so that the spectrum is cleanly split (checked
    here): numerical zeros below 1e-12 lambda_max, information above 1e-6
    lambda_max, and each agent's largest coordinate share of the null space is
    either below 1e-12 or above 1e-4, so the classification does not depend on
    the thresholds.
    """
    w, V = np.linalg.eigh(F)
    top = max(w[-1], 1e-300)
    assert not np.any((w > 1e-12 * top) & (w < 1e-6 * top)), "ambiguous spectrum"
    null = V[:, w <= 1e-12 * top]
    weight = np.max(np.sum(null**2, axis=1)[rows], axis=1)  # largest share of each agent
    assert not np.any((weight > 1e-12) & (weight < 1e-4)), "ambiguous null-space weights"
    return weight <= 1e-8


def kalman_rts(G: np.ndarray, q: float, P1: np.ndarray):
    """Covariance-form Kalman filter and RTS smoother for u_t = u_{t-1} + s_t - w_t.

    State: all coordinates; the INS reading s_t is a known control input (it
    shifts the mean, not the covariance); process noise covariance I/q; at step t
    a linear observation with information G_t. P1 is the filtered covariance at
    step 1. Returns the filtered and smoothed covariances (T, n, n).
    """
    T, n, _ = G.shape
    filt, pred = [P1], [None]
    for t in range(1, T):
        Pp = filt[-1] + np.eye(n) / q
        pred.append(Pp)
        filt.append(np.linalg.inv(np.linalg.inv(Pp) + G[t]))
    smooth = [None] * T
    smooth[-1] = filt[-1]
    for t in range(T - 2, -1, -1):
        C = filt[t] @ np.linalg.inv(pred[t + 1])
        smooth[t] = filt[t] + C @ (smooth[t + 1] - pred[t + 1]) @ C.T
    return np.stack(filt), np.stack(smooth)


def random_psd(n: int, rank: int, rng, *, lo: float = 0.1, hi: float = 10.0) -> np.ndarray:
    """Random PSD matrix of the given rank with nonzero eigenvalues in [lo, hi]."""
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    w = np.zeros(n)
    w[:rank] = rng.uniform(lo, hi, rank)
    return (V * w) @ V.T


def random_blocks(T: int, n: int, rng, *, first_full: bool = True) -> np.ndarray:
    G = np.stack([random_psd(n, int(rng.integers(0, n + 1)), rng) for _ in range(T)])
    if first_full:
        G[0] = random_psd(n, n, rng)
    return G


# --- F_INS ------------------------------------------------------------------------------------


def test_ins_information_end_blocks_and_interior():
    sigma, N, T, d = 0.1, 3, 5, 2
    F = ins_information(N, T, sigma, dim=d).toarray()
    n = d * N
    q = 1 / sigma**2
    blk = lambda a, b: F[a * n : (a + 1) * n, b * n : (b + 1) * n]  # noqa: E731
    # first and last steps: one velocity reading each, 1/sigma^2
    np.testing.assert_allclose(blk(0, 0), q * np.eye(n), rtol=1e-15)
    np.testing.assert_allclose(blk(T - 1, T - 1), q * np.eye(n), rtol=1e-15)
    for t in range(1, T - 1):  # interior: two readings
        np.testing.assert_allclose(blk(t, t), 2 * q * np.eye(n), rtol=1e-15)
    for t in range(T - 1):
        np.testing.assert_allclose(blk(t, t + 1), -q * np.eye(n), rtol=1e-15)
        np.testing.assert_allclose(blk(t + 1, t), -q * np.eye(n), rtol=1e-15)
    for t in range(T - 2):
        assert not blk(t, t + 2).any()


@pytest.mark.parametrize("T", [1, 2, 3, 7])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_ins_information_is_jacobian_gram(T, dim):
    sigma, N = 0.37, 2
    F = ins_information(N, T, sigma, dim=dim)
    assert F.format == "csr" and F.shape == (T * dim * N, T * dim * N)
    J = difference_matrix(T, dim * N)
    np.testing.assert_allclose(F.toarray(), J.T @ J / sigma**2, rtol=1e-14, atol=0)


def test_ins_information_single_step_and_no_ins():
    assert ins_information(4, 1, 0.5).nnz == 0
    assert ins_information(4, 1, 0.5).shape == (8, 8)
    assert ins_information(2, 3, math.inf).nnz == 0


@pytest.mark.slow
def test_ins_information_monte_carlo_score():
    """E[score score^T] of the Gaussian velocity likelihood, by Monte Carlo."""
    T, n, sigma = 4, 2, 0.5
    R = 400_000 if FULL else 40_000
    rng = np.random.default_rng(np.random.SeedSequence(20240611).spawn(1)[0])
    J = difference_matrix(T, n)
    w = rng.normal(0.0, sigma, size=(R, (T - 1) * n))
    score = w @ J / sigma**2  # d/d eta of -|s - J eta|^2 / (2 sigma^2) at the truth
    est = score.T @ score / R
    # standard error of the mean of score_i score_j: std of the product / sqrt(R)
    prod = score[:, :, None] * score[:, None, :]
    se = prod.std(axis=0) / np.sqrt(R)
    exact = ins_information(1, T, sigma, dim=n).toarray()
    assert np.all(np.abs(est - exact) <= 5 * se + 1e-12)  # 5 SE: false alarm ~ 1e-6 per entry


def test_ins_information_errors():
    with pytest.raises(InvalidParameterError, match="n_agents"):
        ins_information(0, 3, 1.0)
    with pytest.raises(InvalidParameterError, match="n_steps"):
        ins_information(2, 2.5, 1.0)
    with pytest.raises(InvalidParameterError, match="sigma"):
        ins_information(2, 3, 0.0)
    with pytest.raises(InvalidParameterError, match="dim"):
        ins_information(2, 3, 1.0, dim=4)


# --- units -------------------------------------------------------------------------------------


def test_displacement_sigma_units():
    assert displacement_sigma(sigma_ins=1.0, dt=0.1) == pytest.approx(0.1, rel=1e-15)
    assert displacement_sigma(sigma_displacement=0.3) == 0.3
    assert displacement_sigma(sigma_ins=math.inf, dt=0.1) == math.inf


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({}, "sigma_ins .m/s. together with dt"),
        ({"sigma_ins": 1.0}, "together with dt"),
        ({"dt": 0.1}, "together with dt"),
        ({"sigma_ins": 1.0, "dt": 0.1, "sigma_displacement": 0.1}, "not both"),
        ({"dt": 0.1, "sigma_displacement": 0.1}, "not both"),
        ({"sigma_ins": -1.0, "dt": 0.1}, "sigma_ins must be > 0"),
        ({"sigma_ins": 1.0, "dt": 0.0}, "dt must be finite and > 0"),
        ({"sigma_ins": 1.0, "dt": math.inf}, "dt must be finite"),
        ({"sigma_displacement": math.nan}, "sigma_displacement"),
        ({"sigma_displacement": "big"}, "sigma_displacement must be a number"),
        ({"sigma_displacement": True}, "sigma_displacement"),
    ],
)
def test_displacement_sigma_errors(kw, match):
    with pytest.raises(InvalidParameterError, match=match):
        displacement_sigma(**kw)


# --- graphs ------------------------------------------------------------------------------------


def road_step(t: int, *, lonely: bool = False) -> nx.Graph:
    """Three cars and two anchors; car 'c' starts seeing an anchor at step 3.

    ``lonely`` adds a car 'd' that never measures anything.
    """
    G = nx.Graph()
    G.add_node("a", pos=(0.0 + 2.0 * t, 0.0))
    G.add_node("b", pos=(10.0 - 1.5 * t, 4.0))
    G.add_node("c", pos=(20.0 + t, -3.0))
    if lonely:
        G.add_node("d", pos=(30.0 - t, 3.0))
    G.add_node("A1", pos=(5.0, 10.0), anchor=True)
    G.add_node("A2", pos=(15.0, -10.0), anchor=True)
    G.add_edge("a", "A1", link_class="sat")
    G.add_edge("a", "A2", link_class="sat")
    G.add_edge("a", "b", link_class="veh")
    if t >= 3:
        G.add_edge("c", "A2", link_class="sat")
    return G


NOISE = {"veh": Gaussian(1.0), "sat": Gaussian(3.0)}


def test_mobile_fisher_structure():
    graphs = [road_step(t) for t in range(1, 6)]
    F = mobile_fisher(graphs, NOISE, sigma_ins=1.0, dt=0.1)
    T, n = 5, 6
    assert F.format == "csr" and F.shape == (T * n, T * n)
    D = F.toarray()
    # symmetric up to the summation order of the core's assembly
    np.testing.assert_allclose(D, D.T, rtol=0, atol=1e-15 * np.abs(D).max())
    for a in range(T):
        for b in range(T):
            blk = D[a * n : (a + 1) * n, b * n : (b + 1) * n]
            if abs(a - b) > 1:
                assert not blk.any()  # block tridiagonal
            elif a == b:  # F_G(t) plus the INS diagonal (1 or 2 readings)
                k = 1 if a in (0, T - 1) else 2
                expect = fisher_matrix(graphs[a], NOISE) + k * 100.0 * np.eye(n)
                np.testing.assert_allclose(blk, expect, rtol=1e-13)
            else:  # only the INS couples steps: F_G is block diagonal
                np.testing.assert_allclose(blk, -100.0 * np.eye(n), rtol=1e-13)


def test_mobile_fisher_matches_bounds_dense():
    graphs = [road_step(t, lonely=True) for t in range(1, 7)]
    F = mobile_fisher(graphs, NOISE, sigma_displacement=0.5).toarray()
    b = mobile_bounds(graphs, NOISE, sigma_displacement=0.5)
    n = 8
    rows = agent_rows(n, 2)
    ok = dense_identifiable(F, np.concatenate([rows + t * n for t in range(6)]))
    # 'c' is seen from step 3 on, and the smoother carries that back; 'd' never is
    np.testing.assert_array_equal(ok.reshape(6, 4), [[True, True, True, False]] * 6)
    Fp = np.linalg.pinv(F, rcond=1e-12, hermitian=True)
    for t in range(6):
        okt = ok[t * 4 : (t + 1) * 4]
        np.testing.assert_array_equal(b.full_localizable[t], okt)
        ref = agent_blocks(Fp[t * n : (t + 1) * n, t * n : (t + 1) * n], 2)
        np.testing.assert_allclose(b.full_cov[t][okt], ref[okt], rtol=RTOL)
        assert np.all(np.isinf(b.full_cov[t][~okt])) and np.all(np.isinf(b.full_rmse[t][~okt]))


def test_mobile_fisher_errors_name_the_step():
    g1 = road_step(1)
    g2 = road_step(2)
    g2.remove_node("b")
    with pytest.raises(InvalidNetworkError, match=r"graphs\[1\] \(step t = 2\).*missing 'b'"):
        mobile_fisher([g1, g2], NOISE, sigma_displacement=1.0)
    g3 = road_step(2)
    g3.add_node("d", pos=(1.0, 2.0))
    with pytest.raises(InvalidNetworkError, match="extra 'd'"):
        mobile_bounds([g1, g3], NOISE, sigma_displacement=1.0)
    g4 = nx.Graph()
    for node in ["b", "a", "c", "A1", "A2"]:
        g4.add_node(node, **g1.nodes[node])
    with pytest.raises(InvalidNetworkError, match=r"different node order.*position 0: 'b'"):
        mobile_bounds([g1, g4], NOISE, sigma_displacement=1.0)
    g5 = nx.Graph()
    for node in ["a", "b", "c"]:
        g5.add_node(node, pos=(0.0, 0.0, float(len(g5))))
    with pytest.raises(InvalidNetworkError, match=r"3-D but graphs\[0\] is 2-D"):
        mobile_bounds([g1, g5], NOISE, sigma_displacement=1.0)
    bad = road_step(2)
    del bad.nodes["a"]["pos"]
    with pytest.raises(InvalidNetworkError, match=r"graphs\[1\] \(step t = 2\): node 'a'"):
        mobile_bounds([g1, bad], NOISE, sigma_displacement=1.0)
    with pytest.raises(InvalidParameterError, match="non-empty sequence"):
        mobile_bounds([], NOISE, sigma_displacement=1.0)
    with pytest.raises(InvalidParameterError, match="a single graph"):
        mobile_fisher(g1, NOISE, sigma_displacement=1.0)
    with pytest.raises(InvalidParameterError, match="together with dt"):
        mobile_bounds([g1], NOISE, sigma_ins=1.0)
    with pytest.raises(InvalidNetworkError, match="link_class 'veh'"):
        mobile_bounds([g1], {"sat": Gaussian(1.0)}, sigma_displacement=1.0)


def test_no_anchor_yet_is_inf_then_finite():
    """t = 1, 2: car 'c' has no information; the causal bound is inf, then finite; never raises."""
    graphs = [road_step(t) for t in range(1, 8)]
    b = mobile_bounds(graphs, NOISE, sigma_ins=1.0, dt=0.1)
    c = b.agents.index("c")
    assert b.agents == ("a", "b", "c")
    # one range per step to one anchor: rank 1 per step; identifiable once two
    # different directions are seen (steps 3 and 4, since the car moves)
    assert not b.causal_localizable[:3, c].any()
    assert np.all(np.isinf(b.causal_rmse[:3, c]))
    assert b.causal_localizable[3:, c].all()
    assert np.all(np.isfinite(b.causal_rmse[3:, c]))
    # the smoother carries the later fixes back to steps 1-2
    assert b.full_localizable[:, c].all()


# --- recursions vs dense -------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_recursions_match_dense_inversion(seed):
    rng = np.random.default_rng(seed)
    T = int(rng.integers(1, 31))
    N = int(rng.integers(1, 7))
    dim = int(rng.integers(1, 4))
    n = dim * N
    G = random_blocks(T, n, rng)
    q = float(rng.uniform(0.2, 5.0))
    b = block_tridiagonal_bounds(G, q, dim=dim)
    assert b.full_localizable.all() and b.causal_localizable.all()
    np.testing.assert_allclose(b.full_cov, dense_full_cov(G, q, dim), rtol=RTOL)
    np.testing.assert_allclose(b.causal_cov, dense_causal_cov(G, q, dim), rtol=RTOL)
    np.testing.assert_allclose(
        b.full_rmse, np.sqrt(np.trace(b.full_cov, axis1=2, axis2=3)), rtol=1e-15
    )


def test_information_matrices_match_schur_complements():
    """J_t is the Schur complement of F onto block t; Y_t that of the causal prefix."""
    rng = np.random.default_rng(7)
    T, n, q = 6, 4, 0.8
    G = random_blocks(T, n, rng)
    F = dense_F(G, q)
    J = smoothed_information(G, q)
    Y = filtered_information(G, q)
    for t in range(T):
        keep = np.arange(t * n, (t + 1) * n)
        rest = np.setdiff1d(np.arange(T * n), keep)
        S = F[np.ix_(keep, keep)] - F[np.ix_(keep, rest)] @ np.linalg.solve(
            F[np.ix_(rest, rest)], F[np.ix_(rest, keep)]
        )
        np.testing.assert_allclose(J[t], S, rtol=1e-10, atol=1e-12 * np.abs(S).max())
        Fp = dense_F(G[: t + 1], q)
        r = np.arange(t * n)
        S = (
            Fp[np.ix_(keep, keep)]
            - Fp[np.ix_(keep, r)] @ np.linalg.solve(Fp[np.ix_(r, r)], Fp[np.ix_(r, keep)])
            if t
            else Fp
        )
        np.testing.assert_allclose(Y[t], S, rtol=1e-10, atol=1e-12 * np.abs(S).max())


def test_block_tridiagonal_matrix_assembly():
    rng = np.random.default_rng(3)
    G = random_blocks(5, 3, rng)
    np.testing.assert_allclose(
        block_tridiagonal_matrix(G, 2.5).toarray(), dense_F(G, 2.5), rtol=1e-15
    )
    Qb = np.stack([random_psd(3, 3, rng) for _ in range(4)])
    F = block_tridiagonal_matrix(G, Qb).toarray()
    np.testing.assert_allclose(F[3:6, 6:9], -Qb[1], rtol=1e-15)
    np.testing.assert_allclose(F[3:6, 3:6], G[1] + Qb[0] + Qb[1], rtol=1e-14)


@pytest.mark.parametrize("seed", range(4))
def test_singular_steps_inf_exactly_where_dense_eigen_analysis_says(seed):
    """Agents without information early on (and one never observed) get inf, others exact."""
    rng = np.random.default_rng(100 + seed)
    T, N, dim = int(rng.integers(4, 12)), int(rng.integers(2, 6)), 2
    n = dim * N
    rows = agent_rows(n, dim)
    G = np.zeros((T, n, n))
    start = rng.integers(0, T, size=N)  # agent k is observed (in 2-D) from step start[k] on
    start[-1] = T + 5  # the last agent is never observed
    for t in range(T):
        seen = np.flatnonzero(start <= t)
        if seen.size:
            idx = rows[seen].ravel()
            G[t][np.ix_(idx, idx)] = random_psd(idx.size, idx.size, rng)
    # plus a rank-one range-like term between two unobserved coordinates at step 0,
    # so that a null space is not aligned with the axes
    u = rng.standard_normal(2)
    G[0][np.ix_(rows[-1], rows[-1])] = 0.0
    G[0][np.ix_(rows[-1], rows[-1])] += 0.5 * np.outer(u, u)  # agent N-1: rank 1 at step 1
    q = float(rng.uniform(0.2, 5.0))
    b = block_tridiagonal_bounds(G, q, dim=dim)

    F = dense_F(G, q)
    all_rows = np.concatenate([rows + t * n for t in range(T)])
    ok = dense_identifiable(F, all_rows).reshape(T, N)
    np.testing.assert_array_equal(b.full_localizable, ok)
    Fp = np.linalg.pinv(F, rcond=1e-12, hermitian=True)
    for t in range(T):
        ref = agent_blocks(Fp[t * n : (t + 1) * n, t * n : (t + 1) * n], dim)
        np.testing.assert_allclose(b.full_cov[t][ok[t]], ref[ok[t]], rtol=RTOL)
        assert np.all(np.isinf(b.full_cov[t][~ok[t]]))
    for t in range(T):
        Ft = dense_F(G[: t + 1], q)
        okc = dense_identifiable(Ft, rows + t * n)
        np.testing.assert_array_equal(b.causal_localizable[t], okc)
        Fp = np.linalg.pinv(Ft, rcond=1e-12, hermitian=True)
        ref = agent_blocks(Fp[t * n :, t * n :], dim)
        np.testing.assert_allclose(b.causal_cov[t][okc], ref[okc], rtol=RTOL)
        assert np.all(np.isinf(b.causal_rmse[t][~okc]))
    assert not b.full_localizable[:, -1].any()  # never observed in 2-D


def test_all_zero_information_is_inf_not_an_error():
    b = block_tridiagonal_bounds(np.zeros((3, 4, 4)), 1.0)
    assert not b.full_localizable.any() and not b.causal_localizable.any()
    assert np.all(np.isinf(b.full_rmse)) and np.all(np.isinf(b.causal_cov))


def test_marginal_covariances_agree_with_position_bounds():
    """Batched fast path and singular path give what position_bounds gives step by step."""
    rng = np.random.default_rng(11)
    n, dim = 6, 2
    Y = np.stack([random_psd(n, r, rng) for r in (6, 6, 5, 0, 6, 3, 6, 4)])
    Y[1] *= 1e6  # scaling does not matter (unit-diagonal scaling)
    cov, ok = marginal_covariances(Y, dim)
    for t in range(Y.shape[0]):
        pb = position_bounds(Y[t], dim=dim, allow_singular=True)
        np.testing.assert_array_equal(ok[t], pb.localizable)
        np.testing.assert_allclose(cov[t][ok[t]], pb.covariance[ok[t]], rtol=1e-12)
    assert ok[0].all() and not ok[3].any()


# --- Kalman filter / RTS smoother ---------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_kalman_filter_and_rts_smoother(seed):
    """Causal bound = KF covariance, full bound = RTS covariance (linear-Gaussian model)."""
    rng = np.random.default_rng(200 + seed)
    T, N, dim = int(rng.integers(2, 25)), int(rng.integers(1, 5)), 2
    n = dim * N
    G = random_blocks(T, n, rng)  # G_1 positive definite: the diffuse prior is exact
    q = float(rng.uniform(0.2, 5.0))
    filt, smooth = kalman_rts(G, q, np.linalg.inv(G[0]))
    b = block_tridiagonal_bounds(G, q, dim=dim)
    for t in range(T):
        np.testing.assert_allclose(b.causal_cov[t], agent_blocks(filt[t], dim), rtol=RTOL)
        np.testing.assert_allclose(b.full_cov[t], agent_blocks(smooth[t], dim), rtol=RTOL)


def test_kalman_with_large_prior_for_singular_start():
    """Singular G_1: a KF with prior information eps I converges to the bound as eps -> 0.

    A prior of information eps I changes a covariance C by about eps C^2, i.e.
    by eps ||C|| relatively: the deviation must shrink linearly with eps (ratio
    0.1 per decade, accepted in [0.05, 0.2]) and stay below 10 eps max||C||. The
    prior cannot be made arbitrarily vague in covariance form: at eps = 1e-8
    the covariance-form RTS smoother already loses all digits (the 1/eps
    entries cancel), so the smoother is checked at eps = 1e-5 only; the exact
    singular full bound is checked against dense pseudo-inversion elsewhere.
    """
    rng = np.random.default_rng(5)
    T, N, dim = 10, 3, 2
    n = dim * N
    G = random_blocks(T, n, rng, first_full=False)
    G[0] = 0.0
    G[1] = random_psd(n, 2, rng)
    q = 1.5
    b = block_tridiagonal_bounds(G, q, dim=dim)
    assert not b.causal_localizable[:2].any() and b.causal_localizable[2:].all()
    scale = max(np.abs(b.full_cov).max(), np.abs(b.causal_cov[2:]).max())

    def deviation(eps):
        filt, smooth = kalman_rts(G, q, np.eye(n) / eps)
        kf = np.stack([agent_blocks(f, dim) for f in filt])
        rts = np.stack([agent_blocks(f, dim) for f in smooth])
        for t in range(2):  # not identifiable: the KF variance is of order 1/eps
            assert np.all(np.trace(kf[t], axis1=1, axis2=2) > 0.1 / eps)
        d_kf = np.abs(kf[2:] - b.causal_cov[2:]).max() / scale
        return d_kf, np.abs(rts - b.full_cov).max() / scale

    (kf5, rts5), (kf6, _) = deviation(1e-5), deviation(1e-6)
    assert 0.05 <= kf6 / kf5 <= 0.2
    assert kf6 <= 10 * 1e-6 * scale
    assert rts5 <= 10 * 1e-5 * scale


@pytest.mark.slow
def test_kalman_estimates_attain_the_bounds_monte_carlo():
    """Simulated data: the KF and RTS errors have the causal and full bounds as covariance.

    Linear-Gaussian model, positions deterministic (known motion), y_t = u_t + v_t
    with Cov v_t = G_t^{-1}, INS s_t = u_t - u_{t-1} + w_t used as the control
    input. The KF and the RTS smoother are unbiased and efficient here, so the
    sample variance of each coordinate's error estimates the bound with relative
    standard error sqrt(2/R); the tolerance is 5 SE.
    """
    rng = np.random.default_rng(9)
    T, n, dim, q = 6, 4, 2, 2.0
    G = np.stack([random_psd(n, n, rng) for _ in range(T)])
    R = 40_000 if FULL else 4_000
    sim = np.random.default_rng(np.random.SeedSequence(77).spawn(1)[0])
    u = np.cumsum(rng.normal(0.0, 3.0, (T, n)), axis=0)  # true positions [m]
    Lv = [np.linalg.cholesky(np.linalg.inv(g)) for g in G]
    y = u[None] + np.stack([sim.standard_normal((R, n)) @ L.T for L in Lv], axis=1)  # (R, T, n)
    s = np.diff(u, axis=0)[None] + sim.standard_normal((R, T - 1, n)) / np.sqrt(q)
    # KF (means; the covariances do not depend on the data)
    x = np.empty((R, T, n))
    x[:, 0] = y[:, 0]  # diffuse prior: the first estimate is the first observation
    P, Pf, Pp_all = np.linalg.inv(G[0]), [np.linalg.inv(G[0])], [None]
    for t in range(1, T):
        xp = x[:, t - 1] + s[:, t - 1]
        Pp = P + np.eye(n) / q
        K = Pp @ np.linalg.inv(Pp + np.linalg.inv(G[t]))
        x[:, t] = xp + (y[:, t] - xp) @ K.T
        P = (np.eye(n) - K) @ Pp
        Pf.append(P)
        Pp_all.append(Pp)
    xs = x.copy()
    for t in range(T - 2, -1, -1):
        C = Pf[t] @ np.linalg.inv(Pp_all[t + 1])
        xs[:, t] = x[:, t] + (xs[:, t + 1] - (x[:, t] + s[:, t])) @ C.T
    b = block_tridiagonal_bounds(G, q, dim=dim)
    tol = 5 * np.sqrt(2 / R)
    rows = agent_rows(n, dim)
    for est, cov in ((x, b.causal_cov), (xs, b.full_cov)):
        err = est - u[None]
        var = err.var(axis=0)[:, rows]  # (T, N, d)
        bound = np.diagonal(cov, axis1=2, axis2=3)
        assert np.all(np.abs(var - bound) <= tol * bound)


# --- properties ----------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), T=st.integers(1, 12), N=st.integers(1, 4))
def test_smoothing_never_hurts(seed, T, N):
    rng = np.random.default_rng(seed)
    G = random_blocks(T, 2 * N, rng, first_full=False)
    b = block_tridiagonal_bounds(G, float(rng.uniform(0.2, 5.0)))
    # full <= causal: J_t = Y_t + Z_t with Z_t PSD; 1e-10 relative covers rounding
    fin = b.causal_localizable
    assert np.all(b.full_localizable >= b.causal_localizable)
    assert np.all(b.full_rmse[fin] <= b.causal_rmse[fin] * (1 + 1e-10))
    # the last step has no future data: the two bounds coincide
    np.testing.assert_allclose(b.full_cov[-1][fin[-1]], b.causal_cov[-1][fin[-1]], rtol=1e-12)
    np.testing.assert_array_equal(b.full_localizable[-1], b.causal_localizable[-1])


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), T=st.integers(2, 10), N=st.integers(1, 4))
def test_bounds_decrease_with_better_ins_and_more_links(seed, T, N):
    rng = np.random.default_rng(seed)
    n = 2 * N
    G = random_blocks(T, n, rng)
    q = float(rng.uniform(0.2, 5.0))
    base = block_tridiagonal_bounds(G, q)
    better_ins = block_tridiagonal_bounds(G, q * float(rng.uniform(1.1, 10.0)))
    H = G.copy()
    t = int(rng.integers(0, T))
    H[t] += random_psd(n, 1, rng)  # one more link
    more = block_tridiagonal_bounds(H, q)
    for other in (better_ins, more):
        assert np.all(other.full_rmse <= base.full_rmse * (1 + 1e-10))
        assert np.all(other.causal_rmse <= base.causal_rmse * (1 + 1e-10))
    # the added link cannot affect the causal bound before it happens
    np.testing.assert_array_equal(more.causal_cov[:t], base.causal_cov[:t])


def test_cut_links_give_static_bounds():
    rng = np.random.default_rng(2)
    G = random_blocks(4, 4, rng)
    G[1:] = [random_psd(4, 4, rng) for _ in range(3)]
    b = block_tridiagonal_bounds(G, 0.0)
    for t in range(4):
        pb = position_bounds(G[t], dim=2)
        np.testing.assert_allclose(b.full_cov[t], pb.covariance, rtol=1e-12)
        np.testing.assert_allclose(b.causal_cov[t], pb.covariance, rtol=1e-12)


def test_coupling_forms_agree():
    rng = np.random.default_rng(4)
    T, n = 5, 4
    G = random_blocks(T, n, rng)
    a = block_tridiagonal_bounds(G, 1.7)
    b = block_tridiagonal_bounds(G, np.full(T - 1, 1.7))
    c = block_tridiagonal_bounds(G, np.stack([1.7 * np.eye(n)] * (T - 1)))
    for x in (b, c):
        np.testing.assert_allclose(x.full_cov, a.full_cov, rtol=1e-13)
        np.testing.assert_allclose(x.causal_cov, a.causal_cov, rtol=1e-13)
    # per-step scalars and general blocks against dense inversion
    qs = rng.uniform(0.2, 5.0, T - 1)
    Qb = np.stack([random_psd(n, n, rng, lo=0.2, hi=5.0) for _ in range(T - 1)])
    for Q in (qs, Qb):
        F = block_tridiagonal_matrix(G, Q).toarray()
        Finv = np.linalg.inv(F)
        d = block_tridiagonal_bounds(G, Q)
        for t in range(T):
            ref = agent_blocks(Finv[t * n : (t + 1) * n, t * n : (t + 1) * n], 2)
            np.testing.assert_allclose(d.full_cov[t], ref, rtol=RTOL)


def test_single_step_is_static_bound():
    rng = np.random.default_rng(8)
    G = random_psd(6, 6, rng)[None]
    b = block_tridiagonal_bounds(G, 3.0, dim=3)
    pb = position_bounds(G[0], dim=3)
    np.testing.assert_allclose(b.full_cov[0], pb.covariance, rtol=1e-12)
    np.testing.assert_allclose(b.causal_cov[0], pb.covariance, rtol=1e-12)


def test_flags_and_labels():
    rng = np.random.default_rng(1)
    G = random_blocks(3, 4, rng)
    b = block_tridiagonal_bounds(G, 1.0, smoothing=False, agents=["p", "q"])
    assert isinstance(b, MobileBounds) and b.agents == ("p", "q")
    assert b.full_cov is None and b.full_rmse is None and b.causal_cov.shape == (3, 2, 2, 2)
    assert b.n_steps == 3
    b = block_tridiagonal_bounds(G, 1.0, causal=False)
    assert b.causal_rmse is None and b.full_rmse.shape == (3, 2)
    with pytest.raises(AttributeError):
        b.agents = ()  # frozen


@pytest.mark.parametrize(
    ("args", "kw", "match"),
    [
        ((np.zeros((3, 4)), 1.0), {}, r"shape \(T, n, n\)"),
        ((np.zeros((2, 4, 4)), 1.0), {"dim": 3}, "not a multiple of dim=3"),
        ((np.full((2, 2, 2), np.nan), 1.0), {}, r"measurement_blocks\[0\] \(step t = 1\)"),
        ((np.zeros((3, 2, 2)), -1.0), {}, r"coupling\[0\].*>= 0"),
        ((np.zeros((3, 2, 2)), np.ones(3)), {}, r"shape \(T-1,\) = \(2,\)"),
        ((np.zeros((3, 2, 2)), np.zeros((2, 2, 2))), {}, "positive definite"),
        ((np.zeros((2, 2, 2)), 1.0), {"agents": ["x", "y"]}, "2 agent labels for 1"),
        ((np.zeros((2, 2, 2)), 1.0), {"rtol": 2.0}, "rtol"),
    ],
)
def test_block_bounds_errors(args, kw, match):
    with pytest.raises(InvalidParameterError, match=match):
        block_tridiagonal_bounds(*args, **kw)


def test_block_bounds_rejects_asymmetric_and_indefinite_blocks():
    G = np.zeros((3, 2, 2))
    G[1] = [[1.0, 0.5], [0.0, 1.0]]
    with pytest.raises(InvalidParameterError, match=r"measurement_blocks\[1\] .* not symmetric"):
        block_tridiagonal_bounds(G, 1.0)
    G[1] = [[1.0, 0.0], [0.0, -0.01]]
    with pytest.raises(InvalidParameterError, match=r"step t = 2\) is not positive semidefinite"):
        block_tridiagonal_bounds(G, 1.0)


# --- files and CLI entry point --------------------------------------------------------------------


def test_write_read_run_roundtrip(tmp_path):
    graphs = [road_step(t) for t in range(1, 5)]
    path = tmp_path / "road.json"
    write_mobile(path, graphs, sigma_ins=1.0, dt=0.1)
    doc = json.loads(path.read_text())
    assert set(doc) == {"sigma_ins", "dt", "graphs"} and "edges" in doc["graphs"][0]
    back, ins = read_mobile(path)
    assert ins == {"sigma_ins": 1.0, "dt": 0.1}
    assert [list(g.nodes) for g in back] == [list(g.nodes) for g in graphs]
    out = run_mobile(path, NOISE)
    ref = mobile_bounds(graphs, NOISE, sigma_ins=1.0, dt=0.1)
    assert out["agents"] == ["a", "b", "c"] and out["n_steps"] == 4
    assert out["sigma_displacement"] == pytest.approx(0.1)
    json.dumps(out, allow_nan=False)  # strict JSON: inf became None
    rm = out["causal"]["rmse"]
    for t in range(4):
        for k in range(3):
            v = ref.causal_rmse[t, k]
            assert (rm[t][k] is None) == (not np.isfinite(v))
            if np.isfinite(v):
                assert rm[t][k] == pytest.approx(v, rel=1e-15)
    assert out["causal"]["mean_rmse"][0] is None
    over = run_mobile(path, NOISE, sigma_displacement=0.5, smoothing=False)
    assert over["full"] is None and over["sigma_displacement"] == 0.5
    text = mobile_summary(out, limit=3).splitlines()
    assert len(text) == 4 and text[0].split()[:2] == ["step", "full"]
    assert [line.split()[0] for line in text[1:]] == ["1", "3", "4"]  # first and last kept
    assert text[1].split()[-2:] == ["inf", "1/3"]  # causal, t = 1: only 'a' (b: one range)


def test_graphs_may_be_any_iterable():
    graphs = [road_step(t) for t in range(1, 4)]
    a = mobile_bounds(iter(graphs), NOISE, sigma_displacement=0.2)
    b = mobile_bounds(tuple(graphs), NOISE, sigma_displacement=0.2)
    np.testing.assert_array_equal(a.full_cov, b.full_cov)
    with pytest.raises(InvalidParameterError, match="got 123"):
        mobile_bounds(123, NOISE, sigma_displacement=0.2)


def test_read_mobile_errors(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text('{"dt": 0.1,\n "graphs": [}')
    with pytest.raises(InvalidNetworkError, match="line 2 column"):
        read_mobile(p)
    p.write_text('{"dt": 0.1}')
    with pytest.raises(InvalidNetworkError, match="'graphs' list"):
        read_mobile(p)
    p.write_text('{"dt": 0.1, "graphs": [{"edges": []}]}')
    with pytest.raises(InvalidNetworkError, match=r"graphs\[0\]"):
        read_mobile(p)
    write_mobile(p, [road_step(1)], sigma_displacement=1.0)
    doc = json.loads(p.read_text())
    del doc["sigma_displacement"]
    p.write_text(json.dumps(doc))
    with pytest.raises(InvalidParameterError, match=r"bad\.json: .*sigma_ins"):
        run_mobile(p, NOISE)
    with pytest.raises(InvalidParameterError, match="not both"):
        write_mobile(p, [road_step(1)], sigma_ins=1.0, dt=0.1, sigma_displacement=1.0)


# --- scripts -----------------------------------------------------------------------------------


def _load(rel: str):
    spec = importlib.util.spec_from_file_location(Path(rel).stem, ROOT / rel)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_benchmark_blocks_are_real_fisher_matrices():
    """The benchmark's vectorized blocks equal crlb.fisher_matrix of the same scene."""
    bench = _load("benchmarks/bench_mobile.py")
    G, q = bench.road_blocks(3, 8, rng=0)
    assert q == pytest.approx(100.0)
    gen = np.random.default_rng(0)
    x0 = gen.uniform(0.0, bench.RING, 8)
    lane = np.arange(8) % 4
    v = np.where(lane < 2, bench.SPEED, -bench.SPEED)
    for t in range(3):
        net = nx.Graph(torus=(bench.RING, math.inf))
        x = (x0 + v * bench.DT * t) % bench.RING
        for k in range(8):
            net.add_node(k, pos=(x[k], 4.0 * lane[k]))
        for j, a in enumerate(bench.ANCHORS):
            net.add_node(f"A{j}", pos=tuple(a), anchor=True)
        for k in range(8):
            for m in range(k + 1, 8):
                dx = (x[k] - x[m] + bench.RING / 2) % bench.RING - bench.RING / 2
                if math.hypot(dx, 4.0 * (lane[k] - lane[m])) <= bench.RADIUS:
                    net.add_edge(k, m, link_class="veh")
            for j, a in enumerate(bench.ANCHORS):
                dx = (x[k] - a[0] + bench.RING / 2) % bench.RING - bench.RING / 2
                if math.hypot(dx, 4.0 * lane[k] - a[1]) <= bench.ANCHOR_RADIUS:
                    net.add_edge(k, f"A{j}", link_class="anc")
        F = fisher_matrix(net, {"veh": Gaussian(bench.SIGMA_R), "anc": Gaussian(bench.SIGMA_A)})
        F += np.eye(16) / bench.SIGMA_GPS**2
        np.testing.assert_allclose(G[t], F, rtol=1e-12, atol=1e-14)


def test_paper_check_quick():
    from crlb.paper.checks.check_mobile import main

    r = main(quick=True)
    assert r.passed
    verdicts = {row.claim: row.verdict for row in r.rows}
    assert sum(v == "ERRATUM" for v in verdicts.values()) >= 2
    assert all(v in ("PASS", "ERRATUM") for v in verdicts.values())


def test_figure_quick(tmp_path):
    from crlb.paper.figures.fig_mobile_bounds import main

    paths = main(tmp_path, quick=True)
    assert {p.suffix for p in paths} == {".png", ".pdf"}
    assert all(p.exists() and p.stat().st_size > 1000 for p in paths)


def test_mobile_bounds_compare_hash_and_stay_read_only():
    from crlb.mobile import block_tridiagonal_bounds

    b = block_tridiagonal_bounds(np.ones((3, 1, 1)), 1.0, dim=1)
    assert b == b and hash(b) == hash(b)
    assert b != block_tridiagonal_bounds(np.ones((3, 1, 1)), 1.0, dim=1)
    with pytest.raises(ValueError, match="read-only"):
        b.full_rmse[0, 0] = 99.0
    with pytest.raises(ValueError, match="read-only"):
        b.causal_cov[0, 0, 0, 0] = 99.0


# ----------------------------------------------- extreme magnitudes (issue 11, class 4)


@pytest.mark.parametrize("sigma", [1e-300, 1e300, 1e-155, 2e153])
def test_ins_noise_outside_the_float_range_is_refused(sigma):
    """sigma_displacement = 1e-300 raised ZeroDivisionError and 1e300 OverflowError: its
    information 1/sigma^2 must be a normal float, so sigma in [1e-154, 1e153] m (or inf)."""
    graphs = [road_step(t) for t in range(1, 4)]
    with pytest.raises(InvalidParameterError, match=r"must be in \[1e-154, 1e\+153\] m") as e:
        mobile_bounds(graphs, NOISE, sigma_displacement=sigma)
    assert e.value.param == "sigma_displacement"
    with pytest.raises(InvalidParameterError, match=r"must be in \[1e-154"):
        ins_information(2, 3, sigma)
    with pytest.raises(InvalidParameterError, match="overflows"):
        mobile_bounds(graphs, NOISE, sigma_ins=1e300, dt=1e300)  # inf, not "no INS"
    with pytest.raises(InvalidParameterError, match="sigma_ins \\* dt"):
        mobile_bounds(graphs, NOISE, sigma_ins=1e-200, dt=1e-200)
    for ok in (1e-154, 1e153, np.inf):
        mobile_bounds(graphs, NOISE, sigma_displacement=ok)
    assert ins_information(2, 3, np.inf).nnz == 0


@pytest.mark.parametrize("k", [-480, -200, 200, 480])
def test_block_tridiagonal_bounds_are_scale_free(k):
    """Measurement and link information 4^k times larger give covariances 4^-k times
    smaller, bit for bit (the recursions run at an even power-of-two scale)."""
    rng = np.random.default_rng(5)
    G = random_blocks(6, 4, rng, first_full=False)
    ref = block_tridiagonal_bounds(G, 0.7)
    b = block_tridiagonal_bounds(np.ldexp(G, 2 * k), np.ldexp(0.7, 2 * k))
    for got, want in ((b.full_cov, ref.full_cov), (b.causal_cov, ref.causal_cov)):
        np.testing.assert_array_equal(got, np.ldexp(want, -2 * k))
    np.testing.assert_array_equal(b.full_localizable, ref.full_localizable)


def test_mobile_bounds_with_tiny_noise_scale():
    """sigma = 1e-150 m ranging (g = 1e300) with an INS 1e-50 m used to fail 'not positive
    semidefinite' in the recursion; it is the sigma = 1 m problem scaled by 1e-150."""
    graphs = [road_step(t) for t in range(1, 5)]
    ref = mobile_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3)
    b = mobile_bounds(graphs, Gaussian(1e-150), sigma_displacement=0.3e-150)
    np.testing.assert_array_equal(b.full_localizable, ref.full_localizable)
    np.testing.assert_allclose(b.full_rmse, 1e-150 * ref.full_rmse, rtol=1e-13)


def test_ins_and_ranging_of_incomparable_scales_are_refused():
    """q / g beyond 1e308: the ratio of the two informations is not a float."""
    graphs = [road_step(t) for t in range(1, 4)]
    with pytest.raises(InvalidParameterError, match="differ by more than the float range"):
        mobile_bounds(graphs, Gaussian(1e150), sigma_displacement=1e-150)
    with pytest.raises(InvalidParameterError, match="differ by more than the float range"):
        mobile_bounds(graphs, Gaussian(1e-150), sigma_displacement=1e153)


@pytest.mark.parametrize("sigma", [0.1, 1e6, 1e12, 1e50, 1e100, 1e153])
def test_an_ins_far_below_the_ranging_keeps_the_rule(sigma):
    """An INS 1e13 or more times weaker than the ranging is below the round-off of the
    measurement information: the round-off of a singular step used to pass through the
    link as information (a never-localizable agent was called localizable at some steps,
    or the recursion failed). Car 'a' sees two anchors at steps 1 and 3 and car 'p' only
    ranges to it: 'p' is moved by a null vector at every step, 'a' is tied by the INS."""

    def step(seen):
        G = nx.Graph()
        G.add_node("a", pos=(0.0, 0.0))
        G.add_node("p", pos=(3.0, 1.0))
        G.add_node("A", pos=(10.0, 0.0), anchor=True)
        G.add_node("B", pos=(0.0, 10.0), anchor=True)
        if seen:
            G.add_edges_from([("a", "A"), ("a", "B"), ("p", "a")])
        return G

    b = mobile_bounds([step(t % 2 == 0) for t in range(4)], Gaussian(1.0), sigma_displacement=sigma)
    expect = np.array([[True, False]] * 4)
    np.testing.assert_array_equal(b.full_localizable, expect)
    np.testing.assert_array_equal(b.causal_localizable[[0, 2]], expect[[0, 2]])


def test_step_bounds_and_summaries_follow_the_rule():
    graphs = [road_step(t) for t in range(1, 5)]
    b = mobile_bounds(graphs, NOISE, sigma_ins=1.0, dt=0.1)
    d = b.to_dict()
    for which in ("full", "causal"):
        for t in range(b.n_steps):
            s = b.at(t, which)
            assert s.agents == b.agents and s.n_localizable == d[which]["n_localizable"][t]
            assert json_ready(s.mean_rmse) == d[which]["mean_rmse"][t]
            assert s.mean_rmse_localizable == d[which]["mean_rmse_localizable"][t]
    assert d["causal"]["mean_rmse"][0] is None and d["causal"]["n_localizable"][0] == 1
    for bad, match in (((9, "full"), "step must be in 0..3"), ((0, "both"), "which")):
        with pytest.raises(InvalidParameterError, match=match):
            b.at(*bad)
