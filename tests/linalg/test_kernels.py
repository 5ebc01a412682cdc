"""Tests of the dense kernels of the selected inversion against numpy / scipy.linalg.

The LAPACK / BLAS-3 wrappers (:mod:`crlb.linalg._blas`) work on blocks of
C-ordered arrays (an offset and a row length); each is checked on a block
inside a larger array, so that a wrong offset or leading dimension shows.
The front elimination (:func:`crlb.linalg._multifrontal._eliminate_front`)
is checked on SPD and on singular fronts, with more pivots than one panel.

Tolerances: the fronts are built with condition number <= 1e4, so
backward-stable routes agree to ``kappa eps ~ 2e-12`` relative; ``1e-10``
leaves a factor 50 for the growth of round-off with the size.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from crlb.linalg._blas import (
    lauum_upper,
    symm_upper,
    syr2k_upper,
    syrk_upper,
    trsm_upper,
    trtri_upper,
)
from crlb.linalg._kernels import _NB
from crlb.linalg._multifrontal import _eliminate_front
from crlb.linalg._selinv import _asymmetry

REL = 1e-10


def _spd(rng, n, kappa=1e3):
    """A random SPD matrix with condition number ``kappa``."""
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return (Q * np.geomspace(1.0, 1.0 / kappa, n)) @ Q.T


def _close(a, b, rel=REL):
    if np.size(b) == 0:
        return
    scale = max(np.abs(b).max(), 1e-300)
    assert np.abs(a - b).max() <= rel * scale, np.abs(a - b).max() / scale


def _embed(rng, block, m, at):
    """``block`` written into a random ``m x m`` array at ``(at, at)``; (array, flat offset)."""
    A = rng.normal(size=(m, m))
    A[at : at + block.shape[0], at : at + block.shape[1]] = block
    return A, at * m + at


# --------------------------------------------------------------------------- #
# BLAS / LAPACK wrappers
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("n", [1, 7, 70])
def test_trsm_trtri_lauum_on_blocks(n):
    rng = np.random.default_rng(n)
    m = n + 13
    R = np.triu(rng.normal(size=(n, n))) + 3 * np.eye(n)
    B = rng.normal(size=(n, 5))
    for trans in (True, False):
        for unit in (True, False):
            A = rng.normal(size=(m, m))
            A[:n, :n] = R
            A[:n, n : n + 5] = B
            trsm_upper(A.reshape(-1), 0, n, n, 5, m, trans, unit)
            Ru = np.triu(R, 1) + np.eye(n) if unit else R
            ref = sla.solve_triangular(Ru, B, lower=False, trans="T" if trans else "N")
            _close(A[:n, n : n + 5], ref)
    U = np.triu(rng.normal(size=(n, n)) * 0.3, 1) + np.eye(n)
    A, off = _embed(rng, U, m, 4)
    low = np.tril(A, -1).copy()
    assert trtri_upper(A.reshape(-1), off, n, m) == 0
    _close(np.triu(A[4 : 4 + n, 4 : 4 + n]), np.linalg.inv(U))
    np.testing.assert_array_equal(np.tril(A, -1), low)  # the other triangle is not touched
    Y = np.triu(rng.normal(size=(n, n)))
    A, off = _embed(rng, Y, m, 2)
    assert lauum_upper(A.reshape(-1), off, n, m) == 0
    _close(np.triu(A[2 : 2 + n, 2 : 2 + n]), np.triu(Y @ Y.T))


@pytest.mark.parametrize(("k", "n"), [(1, 1), (6, 9), (70, 40)])
def test_syrk_symm_syr2k_on_blocks(k, n):
    rng = np.random.default_rng(k * 100 + n)
    m = k + n + 3
    A = rng.normal(size=(m, m))
    W = A[:k, k : k + n].copy()
    C = A[k : k + n, k : k + n].copy()
    syrk_upper(A.reshape(-1), k, k, n, k * m + k, m)
    _close(np.triu(A[k : k + n, k : k + n]), np.triu(C - W.T @ W))
    # C := -M S with S symmetric (upper read), the layout of G_JR = -LhT G_RR
    S = rng.normal(size=(n, n))
    S = S + S.T
    M = rng.normal(size=(k, n))
    G = rng.normal(size=(m, m))
    G[k : k + n, k : k + n] = np.triu(S) + np.tril(rng.normal(size=(n, n)), -1)  # lower: junk
    symm_upper(G.reshape(-1), k * m + k, n, m, M, k, G.reshape(-1), k, m)
    _close(G[:k, k : k + n], -M @ S)
    # upper triangle of C - (M B^T + B M^T) / 2 (= C - M B^T when that is symmetric)
    H = rng.normal(size=(m, m))
    B = H[:k, k : k + n].copy()
    C0 = H[:k, :k].copy()
    syr2k_upper(M, k, n, H.reshape(-1), k, m, H.reshape(-1), 0, m)
    P = M @ B.T
    _close(np.triu(H[:k, :k]), np.triu(C0 - 0.5 * (P + P.T)))


# --------------------------------------------------------------------------- #
# the front elimination
# --------------------------------------------------------------------------- #
def _cert(A):
    """Certificate arrays of a front that is the whole matrix (one supernode, no rows)."""
    m = A.shape[0]
    low = sp.csc_array(np.tril(A))
    i0 = np.zeros(1, dtype=np.int64)
    return (
        0,
        0,
        np.zeros(1, dtype=np.int64),
        np.array([m], dtype=np.int64),
        np.zeros(2, dtype=np.int64),
        i0,
        np.zeros(0),
        np.zeros(2, dtype=np.int64),
        low.indptr.astype(np.int64),
        low.indices.astype(np.int64),
        low.data,
    )


def _eliminate(F, ns):
    A = np.triu(F)  # the fronts are assembled upper only
    D, neg, zeroed = np.zeros(ns), np.zeros(ns), np.zeros(ns)
    kappa, X = _eliminate_front(A, ns, np.diag(F)[:ns].copy(), D, neg, zeroed, 0.0, _cert(F))
    return A, D, neg, zeroed, kappa, X


@pytest.mark.parametrize(("ns", "nr"), [(1, 0), (3, 4), (_NB, 10), (_NB + 1, 0), (150, 90)])
def test_eliminate_front_spd_against_dense(ns, nr):
    rng = np.random.default_rng(ns * 1000 + nr)
    F = _spd(rng, ns + nr)
    A, D, neg, zeroed, kappa, X = _eliminate(F, ns)
    F11, F12, F22 = F[:ns, :ns], F[:ns, ns:], F[ns:, ns:]
    _close(np.triu(A[:ns, :ns]), np.triu(np.linalg.inv(F11)))
    _close(A[:ns, ns:], np.linalg.solve(F11, F12))
    _close(np.triu(A[ns:, ns:]), np.triu(F22 - F12.T @ np.linalg.solve(F11, F12)))
    _close(D, np.diag(np.linalg.cholesky(F11)) ** 2)  # pivots of L D L^T
    assert not neg.any() and not zeroed.any() and X.size == 0
    assert kappa == pytest.approx(np.max(np.diag(F11) / D))


@pytest.mark.parametrize(("ns", "rank"), [(5, 3), (_NB + 6, _NB - 1), (140, 120)])
def test_eliminate_front_singular_against_dense(ns, rank):
    """A PSD front of the given rank (null space spread over all unknowns): as many zero
    pivots as the nullity, ``F G F = F`` for the computed ``G``, and ``X = U^{-1}`` kept."""
    rng = np.random.default_rng(ns + rank)
    B = rng.normal(size=(ns, rank))
    F = B @ B.T
    F /= np.abs(F).max()
    A, D, *_, X = _eliminate(F, ns)
    Gi = np.triu(A) + np.triu(A, 1).T
    assert np.count_nonzero(D == 0.0) == ns - rank
    _close(F @ Gi @ F, F, rel=1e-8)
    assert X.shape == (ns, ns)
    np.testing.assert_array_equal(np.tril(X, -1), 0.0)
    # L^T v = e_j for a zero pivot j: v = X e_j is a null vector of F
    for j in np.flatnonzero(D == 0.0):
        v = X[:, j]
        assert np.linalg.norm(F @ v) <= 1e-8 * np.linalg.norm(v)


def test_eliminate_front_zero_rows():
    """Unknowns without information (zero rows) get zero pivots and zero rows of G."""
    rng = np.random.default_rng(1)
    F = np.zeros((80, 80))
    keep = rng.permutation(80)[:70]
    F[np.ix_(keep, keep)] = _spd(rng, 70)
    A, D, *_ = _eliminate(F, 80)
    zero = np.setdiff1d(np.arange(80), keep)
    np.testing.assert_array_equal(np.sort(np.flatnonzero(D == 0.0)), zero)
    Gi = np.triu(A) + np.triu(A, 1).T
    _close(Gi[np.ix_(keep, keep)], np.linalg.inv(F[np.ix_(keep, keep)]))


# --------------------------------------------------------------------------- #
# the one-pass symmetry check
# --------------------------------------------------------------------------- #
def test_asymmetry_against_dense():
    rng = np.random.default_rng(0)
    for t in range(400):
        n = int(rng.integers(1, 12))
        A = sp.random(n, n, density=rng.uniform(0.05, 0.9), random_state=rng).toarray()
        A = A + A.T
        if t % 2:  # break the symmetry of one entry (value or pattern)
            i, j = rng.integers(0, n, 2)
            A[i, j] += rng.normal()
        F = sp.csr_array(A)
        F.sort_indices()
        worst, i, j = _asymmetry(F.indptr, F.indices, F.data)
        ref = np.abs(A - A.T).max()
        assert worst == pytest.approx(ref, abs=1e-15)
        if ref > 0:
            assert abs(A[i, j] - A[j, i]) == pytest.approx(ref, abs=1e-15)
