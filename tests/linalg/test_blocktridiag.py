"""Tests of the large-block route of the block-tridiagonal recursions.

From ``n = _LARGE`` unknowns per step the recursions call LAPACK one block at
a time (``dpotrs`` for the link, ``dpotrf`` for the Cholesky factors) instead
of the products and numpy's batched Cholesky that are faster for small
blocks. Each large-block step is checked against the small-block step and
against the plain formula ``Q - Q (M + Q)^{-1} Q`` (scipy's ``solve``), on
singular ``M`` too (a null vector of ``M`` must stay one of the carried
information: the form ``Q (M + Q)^{-1} M`` has no cancellation).

Tolerances: ``M + Q`` has condition number below ``1e4`` here, so the
backward-stable routes agree to ``kappa eps ~ 2e-12`` of the largest entry;
``1e-10`` leaves a factor 50 for the growth of round-off with ``n``.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import crlb.linalg._blocktridiag as bt
from crlb.linalg import dense_inverse_blocks, filtered_information, marginal_covariances

REL = 1e-10
N_LARGE = bt._LARGE + 4  # just above the switch, with a dim-divisible size


def _psd(rng, n, rank):
    """A random PSD matrix of the given rank, entries O(1)."""
    A = rng.normal(size=(n, rank)) / np.sqrt(rank)
    return A @ A.T


def _carried(M, Q):
    """``Q - Q (M + Q)^{-1} Q`` by a general solve (the independent route)."""
    Qm = Q * np.eye(M.shape[0]) if np.ndim(Q) == 0 else Q
    return Qm - Qm @ sla.solve(M + Qm, Qm, assume_a="pos")


@pytest.mark.parametrize("block", [False, True])
def test_large_link_step_equals_plain_formula_and_small_route(block):
    rng = np.random.default_rng(0)
    n = N_LARGE
    M = _psd(rng, n, n - 5)  # singular: five null vectors
    Q = 2.0 if not block else _psd(rng, n, n) + np.eye(n)
    large = bt._through_link(M, Q, 2)
    c, info = sla.lapack.dpotrf(M + (Q * np.eye(n) if not block else Q), lower=1, clean=1)
    assert info == 0
    X_small, _ = bt._solve_small(c.copy(), M)
    X_large, _ = bt._solve_large(c, M)
    scale = np.abs(large).max()
    assert np.abs(X_large - X_small).max() <= REL * np.abs(X_small).max()
    assert np.abs(large - _carried(M, Q)).max() <= REL * scale
    assert np.array_equal(large, large.T)
    # the null space of M is carried exactly (up to the rounding of M v)
    _, V = np.linalg.eigh(M)
    null = V[:, :5]
    assert np.abs(large @ null).max() <= 1e-12 * scale


def test_large_link_step_refuses_indefinite_information():
    rng = np.random.default_rng(1)
    n = N_LARGE
    M = _psd(rng, n, n) - 10.0 * np.eye(n)
    with pytest.raises(bt.InvalidParameterError, match="step t = 3 is not positive semidefinite"):
        bt._through_link(M, 1.0, 3)


def test_large_batched_cholesky_matches_numpy_and_flags_failures():
    rng = np.random.default_rng(2)
    n = N_LARGE
    A = np.stack([_psd(rng, n, n) + np.eye(n), -np.eye(n), _psd(rng, n, n) + np.eye(n)])
    good = np.ones(3, dtype=bool)
    L = bt._batched_cholesky(A, good)
    assert good.tolist() == [True, False, True]
    assert not L[1].any()  # a failed factor is left as zeros
    for i in (0, 2):
        ref = np.linalg.cholesky(A[i])
        assert np.abs(L[i] - ref).max() <= REL * np.abs(ref).max()


def test_large_marginals_match_dense_inverse_blocks_per_step(monkeypatch):
    """Chunks of one step (the byte budget of a chunk is made tiny) and a singular step."""
    rng = np.random.default_rng(3)
    dim, n = 2, N_LARGE
    Y = np.stack([_psd(rng, n, n) + 0.1 * np.eye(n), _psd(rng, n, n), _psd(rng, n, n)])
    lost = [0, n // dim]  # agent 0 has no information at step 2
    Y[1][lost, :] = 0.0
    Y[1][:, lost] = 0.0
    monkeypatch.setattr(bt, "_CHUNK_BYTES", 1)
    assert bt._chunk(n) == 1
    cov, ok = marginal_covariances(Y, dim)
    blocks = np.arange(n // dim)[:, None] + (n // dim) * np.arange(dim)[None, :]
    for t in range(3):
        ref, ref_ok = dense_inverse_blocks(Y[t], blocks)
        assert np.array_equal(ok[t], ref_ok)
        fin = ref_ok
        assert np.abs(cov[t][fin] - ref[fin]).max() <= 1e-8 * np.abs(ref[fin]).max()
        assert np.all(np.isinf(cov[t][~fin]))
    assert not ok[1, 0] and ok[1, 1:].all() and ok[[0, 2]].all()


def test_filtered_information_same_on_both_sides_of_the_switch(monkeypatch):
    """The whole forward recursion: large route (n >= _LARGE) = small route (threshold moved)."""
    rng = np.random.default_rng(4)
    n = 40
    G = np.stack([_psd(rng, n, r) for r in (n, n - 3, 10, n)])
    small = filtered_information(G, 3.0)
    monkeypatch.setattr(bt, "_LARGE", 8)
    large = filtered_information(G, 3.0)
    assert np.abs(large - small).max() <= REL * np.abs(small).max()


def test_chunk_budget():
    assert bt._chunk(64) == 256  # 256 blocks of 64 x 64 doubles = 8 MB
    assert bt._chunk(1024) == 1
    assert bt._chunk(5000) == 1  # never zero


def test_scale_benchmark_blocks_are_real_fisher_matrices():
    """bench_mobile's swarm blocks (part 3) equal crlb.fisher_matrix of the same scenes."""
    import importlib.util
    import math
    from pathlib import Path

    import networkx as nx

    from crlb import Gaussian, fisher_matrix

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_mobile.py"
    spec = importlib.util.spec_from_file_location("bench_mobile", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    N, T = 40, 3
    G, q = bench.swarm_blocks(N, T, rng=5)
    assert q == 100.0
    gen = np.random.default_rng(5)  # the benchmark's draws, in its order
    n_anchors = max(N // 20, 3)
    radius = math.sqrt(10.0 / (math.pi * (N + n_anchors)))
    agents = gen.uniform(0.0, 1.0, size=(N, 2))
    anchors = gen.uniform(0.0, 1.0, size=(n_anchors, 2))
    for t in range(T):
        net = nx.Graph()
        for k in range(N):
            net.add_node(k, pos=tuple(agents[k]))
        for j in range(n_anchors):
            net.add_node(f"A{j}", pos=tuple(anchors[j]), anchor=True)
        pos = {v: np.array(d["pos"]) for v, d in net.nodes(data=True)}
        nodes = list(net.nodes)
        for i, a in enumerate(nodes):
            for b in nodes[i + 1 :]:
                both_anchors = isinstance(a, str) and isinstance(b, str)
                if not both_anchors and np.linalg.norm(pos[a] - pos[b]) <= radius:
                    net.add_edge(a, b)
        F = fisher_matrix(net, Gaussian(1.0))
        np.testing.assert_allclose(G[t], F, rtol=1e-12, atol=1e-14)
        agents = np.clip(agents + gen.normal(0.0, 0.01 * radius, size=agents.shape), 0.0, 1.0)
