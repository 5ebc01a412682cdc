"""crlb._motion_recursion: the per-step kernels of crlb.motion against dense, independent routes.

tests/test_motion.py checks the bounds end to end (Kalman/RTS, PCRB Riccati, dense
inversion, the INS path); these check the pieces that make a step fast (the blocked
triangular inverse, the Kronecker products, the packed store, the buffers reused from
step to step) and the link's exact zeros for an agent nothing informs.
"""

import numpy as np
import pytest
from scipy.linalg import lapack

from crlb._motion_recursion import (
    Link,
    Marginals,
    PackedSymmetric,
    Workspace,
    add_kron_eye,
    kron_left,
    kron_right,
    tri_inverse,
)
from crlb.linalg import dense_inverse_blocks
from crlb.motion import constant_velocity, motion_block_bounds


def _psd(rng, n, rank=None):
    X = rng.standard_normal((n, rank or n))
    return X @ X.T


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("n", [1, 5, 32, 33, 64, 100, 128, 131])
def test_tri_inverse_by_halves_is_lapacks_inverse(n):
    """The in-place inverse by halves equals LAPACK's dtrtri (to rounding) and stays lower."""
    rng = np.random.default_rng(n)
    c, info = lapack.dpotrf(_psd(rng, n) + n * np.eye(n), lower=1, clean=1)
    assert info == 0
    want = lapack.dtrtri(c, lower=1)[0]
    got = np.asfortranarray(c.copy())
    tri_inverse(got)
    assert _rel(got, want) < 1e-13  # cond(c) ~ 3: rounding of the products only
    assert not np.triu(got, 1).any()
    np.testing.assert_allclose(got @ c, np.eye(n), atol=1e-13)


def test_kronecker_products_match_dense_kron():
    rng = np.random.default_rng(1)
    k, N = 3, 5
    X, Z = rng.standard_normal((k, k)), rng.standard_normal((k * N, k * N))
    XJ = np.kron(X, np.eye(N))
    out = np.empty_like(Z)
    kron_left(X, Z, out)
    np.testing.assert_allclose(out, XJ @ Z, rtol=0, atol=1e-13)
    kron_right(Z, np.ascontiguousarray(X.T), out)
    np.testing.assert_allclose(out, Z @ XJ, rtol=0, atol=1e-13)
    for order in ("C", "F"):
        M = np.array(Z, order=order)
        add_kron_eye(M, X, N)
        np.testing.assert_array_equal(M, Z + XJ)


def test_packed_store_round_trip_is_exact():
    rng = np.random.default_rng(2)
    Y = np.stack([_psd(rng, 7) for _ in range(3)])
    store = PackedSymmetric(3, 7)
    for t in range(3):
        store.put(t, Y[t])
    out = np.empty((7, 7))
    for t in range(3):
        np.testing.assert_array_equal(store.get(t, out), Y[t])
    assert store.data.shape == (3, 28)  # the lower triangle only


def _dense_link(W, M):
    return W @ np.linalg.solve(M + W, M)


def test_link_is_the_dense_formula_and_reuses_its_buffers():
    """H + H^T is the symmetric part of W (M + W)^-1 M, step after step on the same buffers."""
    rng = np.random.default_rng(3)
    s, N = 4, 6
    m = constant_velocity(1.0, 0.5, 2)
    link = Link(m.A, m.Q, N)
    WJ = np.kron(link.W, np.eye(N))
    for _ in range(3):
        M = _psd(rng, s * N)
        want = _dense_link(WJ, M)
        H = link.through(M.copy(), 2)
        assert _rel(H + H.T, 0.5 * (want + want.T)) < 1e-12
        Y, out = _psd(rng, s * N), np.zeros((s * N, s * N))
        AinvJ = np.kron(link.Ainv, np.eye(N))
        link.forward(Y, 2, out)
        Yt = AinvJ.T @ Y @ AinvJ
        assert _rel(out, _dense_link(WJ, Yt)) < 1e-12
        np.testing.assert_array_equal(out, out.T)
        Z = np.empty_like(out)
        link.backward(M.copy(), 2, Z)
        AJ = np.kron(link.A, np.eye(N))
        assert _rel(Z, AJ.T @ _dense_link(WJ, M) @ AJ) < 1e-12
        np.testing.assert_array_equal(Z, Z.T)


def test_link_passes_exactly_nothing_for_an_agent_nothing_informs():
    """An agent with no information (zero rows) gets exactly zero rows through the link:
    the formula W (M + W)^-1 M carries the round-off of M, not of W."""
    rng = np.random.default_rng(4)
    s, N = 4, 5
    m = constant_velocity(1.0, 0.1, 2)
    link = Link(m.A, m.Q, N)
    seen = np.ones(s * N, dtype=bool)
    seen[np.arange(s) * N + 2] = False  # agent 2: every slot
    M = np.zeros((s * N, s * N))
    M[np.ix_(seen, seen)] = _psd(rng, int(seen.sum())) * 1e3
    out = np.zeros_like(M)
    link.forward(M, 2, out)
    assert not out[~seen].any() and not out[:, ~seen].any()
    Z = np.empty_like(M)
    link.backward(M.copy(), 2, Z)
    assert not Z[~seen].any() and not Z[:, ~seen].any()
    assert out[np.ix_(seen, seen)].any() and Z[np.ix_(seen, seen)].any()


def test_marginals_fast_path_and_fallback():
    rng = np.random.default_rng(5)
    n = 8
    blocks = np.arange(4)[:, None] + 4 * np.arange(2)[None, :]
    marg = Marginals(blocks, 1e-10, Workspace(n))
    Y, Z = _psd(rng, n), _psd(rng, n, rank=2)
    cov, ok = marg(Y, Z)
    inv = np.linalg.inv(Y + Z)
    assert ok.all()
    assert _rel(cov, np.stack([inv[np.ix_(b, b)] for b in blocks])) < 1e-12
    singular = _psd(rng, n, rank=5)  # fallback: dense_inverse_blocks' answer
    got, want = marg(singular), dense_inverse_blocks(singular, blocks, 1e-10)
    np.testing.assert_array_equal(got[1], want[1])
    np.testing.assert_array_equal(got[0][want[1]], want[0][want[1]])
    with pytest.raises(ValueError, match="run of unknowns"):
        Marginals(blocks[::-1], 1e-10, Workspace(n))


def test_causal_only_sweep_keeps_two_buffers_and_agrees():
    """Without the smoother nothing is kept per step; the causal bound is the same."""
    rng = np.random.default_rng(6)
    G = np.stack([_psd(rng, 6) for _ in range(7)])
    m = constant_velocity(0.5, 0.2, 2, sigma_ins=1.0)
    both = motion_block_bounds(G, m)
    causal = motion_block_bounds(G, m, smoothing=False)
    full = motion_block_bounds(G, m, causal=False)
    np.testing.assert_array_equal(causal.causal_cov, both.causal_cov)
    np.testing.assert_array_equal(full.full_cov, both.full_cov)
    assert causal.full_cov is None and full.causal_cov is None
