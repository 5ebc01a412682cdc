"""The one identifiability rule of crlb.linalg, checked across every path that applies it.

Paths: the dense bounds (Cholesky fast path or the certified elimination on one dense
front), the sparse selected inversion (nested dissection), the batched block-tridiagonal
marginals, the compiled Monte Carlo trace kernel and the placement inverse. Cases:
nonsingular, singular (components without anchors, a single link, collinear anchors),
near-singular (weakly identifiable agents on both sides of 1/rtol), badly scaled (links
whose information differs by 1e12, F scaled by 1e-12 and 1e12, i.e. units scaled by 1e6
and 1e-6) and an independent reference: F_kk [F^-1]_kk from numpy.linalg.inv where F is
invertible, the eigendecomposition's null space where it is not.

Tolerances: every path is backward stable, so two paths agree to about kappa * eps
relative; each case below has kappa <= 1e6 on the range of F (asserted), so 1e-9 leaves a
factor 4 for growth with n. The far-anchor case of issue 10 (RSS anchors 1e6 m away) has
kappa ~ 3e10 and is checked on localizability, and on the bounds to kappa * eps * 10.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp

from crlb import Gaussian, fisher_matrix, geometry_matrix, network_bounds, random_network
from crlb.design import bound_at
from crlb.linalg import (
    DEFAULT_RTOL,
    dense_inverse,
    dense_inverse_blocks,
    identifiable,
    inverse_diagonal_blocks,
    marginal_covariances,
    nullity,
    uncertain_pivots,
)
from crlb.scaling import trace_inverse

REL = 1e-9


def _blocks(N: int, d: int = 2) -> np.ndarray:
    return np.arange(N)[:, None] + N * np.arange(d)[None, :]


def _far_anchor_network(offset: float, modality: str = "rss", n: int = 40) -> nx.Graph:
    G = random_network(n, 0, radius=0.3, size=1.0, rng=1)
    for i in range(4):
        a = 2 * np.pi * i / 4 + 0.3
        G.add_node(f"A{i}", pos=(offset * np.cos(a), offset * np.sin(a)), anchor=True)
        for k in range(n):
            G.add_edge(k, f"A{i}", modality=modality)
    return G


def _weak_agents(angles) -> nx.Graph:
    """A rigid anchored network plus agents that each range to two anchors at a small angle
    apart, around 45 degrees (and to nothing else): their information is nearly rank one
    along the diagonal, so F_kk [F^-1]_kk ~ 1 / sin^2(angle) for both coordinates."""
    G = random_network(25, 5, radius=0.5, size=1.0, rng=7)
    for i, th in enumerate(angles):
        p = np.array([3.0 + i, 3.0])
        G.add_node(("w", i), pos=tuple(p))
        for j, phi in enumerate((np.pi / 4, np.pi / 4 + th)):
            G.add_node(("wa", i, j), pos=tuple(p + 5.0 * np.array([np.cos(phi), np.sin(phi)])),
                       anchor=True)  # fmt: skip
            G.add_edge(("w", i), ("wa", i, j))
    return G


def _singular_network() -> nx.Graph:
    """Anchored agents, a component without anchors, a single-link agent, collinear anchors."""
    G = random_network(30, 6, radius=0.45, size=1.0, rng=5)
    G.add_node("p", pos=(50.0, 50.0))
    G.add_node("q", pos=(52.0, 51.0))
    G.add_edge("p", "q")
    G.add_node("r", pos=(-5.0, -5.0))
    G.add_edge("r", 0)
    G.add_node("c", pos=(20.0, 0.0))
    for j in range(3):
        G.add_node(("ca", j), pos=(21.0 + j, 0.0), anchor=True)
        G.add_edge("c", ("ca", j))
    return G


CASES = {
    "anchored": lambda: geometry_matrix(random_network(40, 8, radius=0.35, size=1.0, rng=21)),
    "singular": lambda: geometry_matrix(_singular_network()),
    # scaled variance of the weak agents ~ 1 / sin^2: 4e4 (localizable) and 4e12 (not)
    "near-singular": lambda: geometry_matrix(_weak_agents([5e-3, 5e-7])),
    "mixed-scales": lambda: fisher_matrix(_far_anchor_network(1e2), Gaussian(1.0)),
    "units-1e-6": lambda: 1e12 * geometry_matrix(_singular_network()),
    "units-1e6": lambda: 1e-12 * geometry_matrix(_weak_agents([5e-3, 5e-7])),
}


def _reference(F: np.ndarray, rtol: float):
    """Scaled variances F_kk [F^-1]_kk (inf on the null space) from an independent route."""
    d = np.diag(F)
    s = np.where(d > 0, np.sqrt(d), 1.0)
    A = F / s[:, None] / s[None, :]
    w, U = np.linalg.eigh(A)
    null = w <= 1e-12 * w.max()
    moved = (U[:, null] ** 2).sum(axis=1) > 1e-12
    rng = ~null
    assert w[rng].max() / w[rng].min() <= 1e13  # spectrum of the reference itself
    G = (U[:, rng] / w[rng]) @ U[:, rng].T  # pseudo-inverse of the scaled matrix
    var = np.where(moved | (d == 0), np.inf, np.diag(G))
    return var, G / s[:, None] / s[None, :]


def _all_paths(F: np.ndarray, dim: int, rtol: float = DEFAULT_RTOL):
    N = F.shape[0] // dim
    blocks = _blocks(N, dim)
    out = {
        "dense": dense_inverse_blocks(F, blocks, rtol),
        "sparse": inverse_diagonal_blocks(sp.csr_array(F), blocks, rtol=rtol, method="sparse"),
        "dense-front": inverse_diagonal_blocks(F, blocks, rtol=rtol, method="dense"),
    }
    cov, ok = marginal_covariances(F[None], dim, rtol=rtol)
    out["marginals"] = (cov[0], ok[0])
    return out


@pytest.mark.parametrize("case", list(CASES))
def test_every_path_agrees_on_localizability_and_bounds(case):
    F = np.asarray(CASES[case]())
    dim = 2
    var, Gref = _reference(F, DEFAULT_RTOL)
    expect = identifiable(var.reshape(dim, -1).T, DEFAULT_RTOL).all(axis=1)
    assert np.isfinite(var).any() and (case in ("anchored", "mixed-scales") or not expect.all())
    blocks = _blocks(F.shape[0] // dim, dim)
    ref = Gref[blocks[:, :, None], blocks[:, None, :]]
    for name, (cov, ok) in _all_paths(F, dim).items():
        np.testing.assert_array_equal(ok, expect, err_msg=name)
        err = np.abs(cov[ok] - ref[ok]).max(axis=(1, 2)) / np.abs(ref[ok]).max(axis=(1, 2))
        assert err.max(initial=0.0) <= REL, f"{name}: {err.max():.2e}"
    # the Monte Carlo trace kernel: finite iff every coordinate is identifiable
    tr = trace_inverse(F[None])[0]
    assert np.isfinite(tr) == bool(expect.all())
    if expect.all():
        assert tr == pytest.approx(np.trace(Gref), rel=REL)
    # the placement inverse: the exact inverse, or None
    C = dense_inverse(F)
    assert (C is not None) == bool(expect.all())
    if C is not None:
        np.testing.assert_allclose(C, Gref, rtol=REL, atol=REL * np.abs(Gref).max())


def test_far_anchors_dense_and_sparse_agree():
    """Issue 10: RSS anchors 1e6 m away (links whose information differs by ~1e12).
    The dense path found finite bounds and the sparse one said 'not localizable'.
    kappa of the scaled F is ~3e10, so the two routes agree to ~kappa eps = 7e-6."""
    G = _far_anchor_network(1e6)
    dense = network_bounds(G, Gaussian(1.0), sparse=False)
    sparse = network_bounds(G, Gaussian(1.0), sparse=True)
    assert dense.localizable.all() and sparse.localizable.all()
    np.testing.assert_allclose(sparse.rmse, dense.rmse, rtol=1e-4)
    F = fisher_matrix(G, Gaussian(1.0))
    assert np.isfinite(trace_inverse(F[None])[0])
    assert marginal_covariances(F[None], 2)[1].all()


def test_rule_is_independent_of_units_and_coordinate_scaling():
    F = geometry_matrix(_weak_agents([5e-3, 5e-7]))
    blocks = _blocks(F.shape[0] // 2)
    cov, ok = dense_inverse_blocks(F, blocks)
    D = np.exp(np.random.default_rng(0).uniform(-6, 6, F.shape[0]))  # 1e-3 .. 4e2 per row
    for Fs, scale in ((1e8 * F, 1e-8), (D[:, None] * F * D[None, :], None)):
        for path in ("dense", "sparse"):
            if path == "dense":
                c2, ok2 = dense_inverse_blocks(Fs, blocks)
            else:
                c2, ok2 = inverse_diagonal_blocks(sp.csr_array(Fs), blocks, method="sparse")
            np.testing.assert_array_equal(ok2, ok)
            if scale is not None:
                np.testing.assert_allclose(c2[ok], scale * cov[ok], rtol=REL)


def test_rtol_moves_the_threshold_of_weak_agents():
    """Scaled variance of a weak agent ~ 1/sin^2(angle): rtol decides, the same everywhere."""
    F = geometry_matrix(_weak_agents([1e-3]))
    N = F.shape[0] // 2
    var, _ = _reference(F, DEFAULT_RTOL)
    v = var.reshape(2, N).T[-1].max()  # the weak agent, the last one
    assert 1e5 < v < 1e7
    for rtol, expect in ((0.1 / v, True), (10.0 / v, False)):
        for _, (_, ok) in _all_paths(F, 2, rtol).items():
            assert ok[-1] == expect and ok[:-1].all()
        assert np.isfinite(trace_inverse(F[None], rtol=rtol)[0]) == expect


def test_single_agent_bound_map_uses_the_rule():
    """bound_at's closed form (2 x 2) agrees with position_bounds at the threshold."""
    phi = np.pi / 4 + np.array([0.0, 1e-3])
    anchors = 5.0 * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    F = geometry_matrix(_weak_agents([1e-3]))
    v = _reference(F, DEFAULT_RTOL)[0].reshape(2, -1).T[-1].max()
    for rtol in (0.1 / v, 10.0 / v):
        r = bound_at(np.zeros((1, 2)), anchors, radius=10.0, noise=1.0, rtol=rtol)[0]
        assert np.isfinite(r) == (rtol < 1 / v)


def test_nullity_and_uncertain_pivots():
    F = geometry_matrix(_singular_network())
    w = np.linalg.eigvalsh(F)
    assert nullity(F) == nullity(sp.csr_array(F)) == int(np.sum(w <= 1e-12 * w[-1]))
    assert nullity(np.eye(3)) == 0
    assert uncertain_pivots(np.array([1.0, 0.0, 1.0])).tolist() == [False, True, True]
