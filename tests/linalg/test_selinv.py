"""Tests of crlb.linalg (selected inversion) and crlb.linalg (nested dissection).

Every result is checked against dense linear algebra: ``numpy.linalg.inv`` and
``scipy.linalg.cho_solve`` for nonsingular matrices, an eigendecomposition
(null space and pseudo-inverse) for singular ones.

Tolerances: both routes are backward stable, so block entries agree to about
``kappa(F) * eps`` relative (``eps = 2.2e-16``). Every helper below asserts
``kappa <= 1e5`` (for a singular ``F``: largest over smallest nonzero
eigenvalue), so ``kappa * eps <= 2.2e-11`` and the tolerance ``1e-9`` leaves
a factor 45 for the growth of round-off with ``n``.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from crlb.errors import InvalidParameterError
from crlb.linalg import (
    cholesky_nnz,
    column_counts,
    elimination_tree,
    inverse_diagonal_blocks,
    nested_dissection,
    postorder,
)
from crlb.linalg._selinv import _inverse_diagonal_blocks

REL = 1e-9  # relative agreement of blocks (see module docstring)
KAPPA_MAX = 1e5  # largest condition number for which REL is justified


# --------------------------------------------------------------------------- #
# test matrices
# --------------------------------------------------------------------------- #
def fisher_from_links(P, links, anchors, *, prior=None):
    """Fisher matrix of range measurements, ordering [x_1..x_N, y_1..y_N(, z_1..z_N)].

    ``links``: (L, 2) agent pairs; each adds ``a a^T`` to blocks (k,k), (m,m) and
    ``-a a^T`` to (k,m), (m,k), with ``a`` the unit direction from k to m.
    ``anchors``: (agent, unit direction) pairs adding ``b b^T`` to block (k,k).
    ``prior``: optional (N, d, d) symmetric blocks added to the diagonal blocks.
    """
    P = np.asarray(P, dtype=float)
    N, d = P.shape
    links = np.asarray(links, dtype=np.int64).reshape(-1, 2)
    k, m = links[:, 0], links[:, 1]
    a = P[m] - P[k]
    a /= np.linalg.norm(a, axis=1)[:, None]
    rows, cols, vals = [], [], []
    for i in range(d):
        for j in range(d):
            v = a[:, i] * a[:, j]
            rows += [i * N + k, i * N + m, i * N + k, i * N + m]
            cols += [j * N + k, j * N + m, j * N + m, j * N + k]
            vals += [v, v, -v, -v]
    if len(anchors):
        ag = np.array([t[0] for t in anchors], dtype=np.int64)
        b = np.array([t[1] for t in anchors], dtype=float)
        b /= np.linalg.norm(b, axis=1)[:, None]
        for i in range(d):
            for j in range(d):
                rows.append(i * N + ag)
                cols.append(j * N + ag)
                vals.append(b[:, i] * b[:, j])
    if prior is not None:
        for i in range(d):
            for j in range(d):
                rows.append(i * N + np.arange(N))
                cols.append(j * N + np.arange(N))
                vals.append(prior[:, i, j])
    F = sp.csr_array(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(d * N, d * N)
    )
    F.sum_duplicates()
    return F


def agent_blocks(N, d):
    """Blocks ``[k, N + k, (2N + k)]`` of the [x.., y.., z..] ordering."""
    return np.stack([np.arange(N) + i * N for i in range(d)], axis=1)


def random_geometric_fisher(N, d=2, degree=10.0, anchor_frac=0.05, rng=None, box=1.0):
    """Agents uniform in a square/cube, links within the radius of the given mean degree.

    Returns ``(F, blocks, P)``; about ``anchor_frac * N`` random agents get one
    anchor range (a random unit direction).
    """
    rng = np.random.default_rng(rng)
    P = rng.random((N, d)) * box
    vol = np.pi if d == 2 else 4.0 / 3.0 * np.pi
    r = box * (degree / (vol * N)) ** (1.0 / d)
    links = cKDTree(P).query_pairs(r, output_type="ndarray")
    na = max(1, round(anchor_frac * N))
    ag = rng.choice(N, na, replace=False)
    anchors = [(int(k), rng.normal(size=d)) for k in ag]
    return fisher_from_links(P, links, anchors), agent_blocks(N, d), P


def dense_reference(F, blocks):
    """Pseudo-inverse blocks and identifiable mask from an eigendecomposition.

    The spectrum must have a clear gap: null eigenvalues <= 1e-12 lambda_max
    (round-off of exact zeros) and all others >= lambda_max / KAPPA_MAX. A
    block is identifiable iff the orthonormal null basis has norm <= 1e-6 on
    its rows: structural null vectors have entries of order 1/sqrt(size) or
    round-off (~1e-14), nothing in between.
    """
    A = F.toarray()
    w, U = np.linalg.eigh(A)
    lam = w.max()
    null = w <= 1e-12 * lam
    assert np.all(w[~null] >= lam / KAPPA_MAX), "test matrix too ill-conditioned for REL"
    Nb = U[:, null]
    touch = np.linalg.norm(Nb[blocks], axis=(1, 2)) if Nb.shape[1] else np.zeros(len(blocks))
    assert np.all((touch <= 1e-10) | (touch >= 1e-3)), "null basis not clear-cut"
    Ur = U[:, ~null]
    G = (Ur / w[~null]) @ Ur.T
    ref = G[blocks[:, :, None], blocks[:, None, :]]
    return ref, touch <= 1e-6


def assert_blocks_close(cov, ref, rel=REL):
    """Each block agrees with its reference to ``rel`` of the reference block's norm."""
    err = np.linalg.norm(cov - ref, axis=(1, 2))
    scale = np.linalg.norm(ref, axis=(1, 2))
    worst = np.max(err / scale) if len(scale) else 0.0
    assert worst <= rel, f"worst relative block error {worst:.2e} > {rel:g}"


def check_against_dense(F, blocks, **kw):
    ref, ident = dense_reference(F, blocks)
    for method in ("sparse", "dense"):
        cov, ok = inverse_diagonal_blocks(F, blocks, method=method, **kw)
        np.testing.assert_array_equal(ok, ident)
        assert_blocks_close(cov[ok], ref[ok])
    return ident


# --------------------------------------------------------------------------- #
# nonsingular matrices against numpy.linalg.inv and cho_solve
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("N", [5, 60, 400])
def test_spd_matches_dense_inverse(N, d):
    rng = np.random.default_rng(N * 10 + d)
    F, blocks, P = random_geometric_fisher(N, d, degree=8.0, rng=rng)
    # a weak random SPD prior per agent makes F nonsingular whatever the graph
    h = rng.normal(size=(N, d, d))
    prior = 0.05 * (h @ h.transpose(0, 2, 1) + 0.1 * np.eye(d))
    F = F + fisher_from_links(P, np.empty((0, 2)), [], prior=prior)
    A = F.toarray()
    w = np.linalg.eigvalsh(A)
    assert w[-1] / w[0] <= KAPPA_MAX
    Z = np.linalg.inv(A)
    ref = Z[blocks[:, :, None], blocks[:, None, :]]
    for method in ("sparse", "dense", "auto"):
        cov, ok = inverse_diagonal_blocks(F, blocks, method=method)
        assert ok.all()
        assert_blocks_close(cov, ref)
    # an independent route: Cholesky solves for the block columns of a few agents
    c = sla.cho_factor(A, lower=True)
    pick = rng.choice(N, min(N, 10), replace=False)
    cov, _ = inverse_diagonal_blocks(F, blocks, method="sparse")
    for k in pick:
        E = np.zeros((d * N, d))
        E[blocks[k], np.arange(d)] = 1.0
        assert_blocks_close(cov[k][None], sla.cho_solve(c, E)[blocks[k]][None])


def test_anchored_network_medium():
    """N = 800 agents, 10% anchors: the sparse engine against the dense reference."""
    F, blocks, _ = random_geometric_fisher(800, 2, rng=7, anchor_frac=0.1)
    ident = check_against_dense(F, blocks)
    # random networks at degree 10 have a few weakly attached agents; most are fine
    assert ident.mean() > 0.97


def test_interleaved_blocks_and_unlisted_indices():
    """Blocks need not follow [x.., y..]; indices outside ``blocks`` still count."""
    rng = np.random.default_rng(3)
    F, blocks, _ = random_geometric_fisher(120, 2, rng=rng, anchor_frac=0.3)
    perm = rng.permutation(F.shape[0])  # new index of old dof i: inv[i]
    inv = np.empty_like(perm)
    inv[perm] = np.arange(perm.size)
    Fp = F[perm][:, perm]
    bp = inv[blocks]
    cov, ok = inverse_diagonal_blocks(F, blocks, method="sparse")
    covp, okp = inverse_diagonal_blocks(Fp, bp, method="sparse")
    np.testing.assert_array_equal(ok, okp)
    assert_blocks_close(covp[ok], cov[ok])
    # only every third agent requested: same blocks as in the full run
    sub = np.arange(0, 120, 3)
    covs, oks = inverse_diagonal_blocks(F, blocks[sub], method="sparse")
    np.testing.assert_array_equal(oks, ok[sub])
    assert_blocks_close(covs[oks], cov[sub][oks])


def test_scale_invariance():
    """F -> c F gives cov -> cov / c and the same mask (the pivot test is relative)."""
    F, blocks, _ = random_geometric_fisher(300, 2, rng=11)
    cov, ok = inverse_diagonal_blocks(F, blocks, method="sparse")
    for c in (1e-8, 1e8):
        cov_c, ok_c = inverse_diagonal_blocks(c * F, blocks, method="sparse")
        np.testing.assert_array_equal(ok_c, ok)
        assert_blocks_close(c * cov_c[ok], cov[ok])


@settings(max_examples=60, deadline=None)
@given(
    N=st.integers(1, 9),
    d=st.integers(1, 3),
    p=st.floats(0.0, 1.0),
    seed=st.integers(0, 2**32 - 1),
    method=st.sampled_from(["sparse", "dense"]),
)
def test_property_random_spd_blocks(N, d, p, seed, method):
    """Random SPD block matrices (block Laplacian of random PSD edge blocks plus
    SPD diagonal blocks, dofs randomly numbered): blocks equal the dense inverse's."""
    rng = np.random.default_rng(seed)
    n = N * d
    A = np.zeros((n, n))
    blk = rng.permutation(n).reshape(N, d)
    for k in range(N):
        h = rng.normal(size=(d, d))
        A[np.ix_(blk[k], blk[k])] += h @ h.T + 0.5 * np.eye(d)
        for m in range(k + 1, N):
            if rng.random() < p:
                g = rng.normal(size=(d, rng.integers(1, d + 1)))
                C = g @ g.T
                A[np.ix_(blk[k], blk[k])] += C
                A[np.ix_(blk[m], blk[m])] += C
                A[np.ix_(blk[k], blk[m])] -= C
                A[np.ix_(blk[m], blk[k])] -= C
    A = 0.5 * (A + A.T)
    w = np.linalg.eigvalsh(A)
    assert w[-1] / w[0] <= KAPPA_MAX
    Z = np.linalg.inv(A)
    cov, ok = inverse_diagonal_blocks(sp.csr_array(A), blk, method=method)
    assert ok.all()
    assert_blocks_close(cov, Z[blk[:, :, None], blk[:, None, :]])


# --------------------------------------------------------------------------- #
# singular matrices against the eigendecomposition
# --------------------------------------------------------------------------- #
def _cluster(rng, n, d, offset, radius):
    P = rng.random((n, d)) + offset
    links = cKDTree(P).query_pairs(radius, output_type="ndarray")
    return P, links


@pytest.mark.parametrize("d", [2, 3])
def test_component_without_anchors(d):
    """An anchor-free cluster: all its agents unidentifiable, the anchored one exact."""
    rng = np.random.default_rng(20 + d)
    r = 0.45 if d == 2 else 0.6
    PA, LA = _cluster(rng, 60, d, 0.0, r)
    PB, LB = _cluster(rng, 40, d, 5.0, r)
    P = np.vstack([PA, PB])
    links = np.vstack([LA, LB + 60])
    anchors = [(int(k), rng.normal(size=d)) for k in range(0, 60, 5) for _ in range(2)]
    F = fisher_from_links(P, links, anchors)
    ident = check_against_dense(F, agent_blocks(100, d))
    assert not ident[60:].any()
    assert ident[:60].all()


def test_isolated_agent_and_single_links():
    """Zero rows (no links), a single anchor range, a single link to a localized agent."""
    rng = np.random.default_rng(5)
    P, links = _cluster(rng, 80, 2, 0.0, 0.3)
    anchors = [(int(k), rng.normal(size=2)) for k in range(0, 80, 4) for _ in range(2)]
    P = np.vstack([P, [[9.0, 9.0], [-3.0, 2.0], [0.5, 1.6]]])  # agents 80, 81, 82
    anchors.append((81, np.array([0.6, 0.8])))  # 81: one anchor range only
    links = np.vstack([links, [[82, 10]]])  # 82: one link to agent 10 only
    F = fisher_from_links(P, links, anchors)
    blocks = agent_blocks(83, 2)
    ident = check_against_dense(F, blocks)
    assert not ident[80:].any()
    assert ident[:80].all()
    # the single-link agent's null vector is on its own coordinates only: the
    # agent it hangs on keeps its exact bound, which does not change when the
    # link is removed (a direction that is not identifiable carries no information)
    keep = np.flatnonzero(~((links[:, 0] == 82) | (links[:, 1] == 82)))
    F2 = fisher_from_links(P, links[keep], anchors)
    c1, _ = inverse_diagonal_blocks(F, blocks, method="sparse")
    c2, _ = inverse_diagonal_blocks(F2, blocks, method="sparse")
    assert_blocks_close(c1[:80], c2[:80])


def test_collinear_tail():
    """A chain of agents on a tilted line hanging off a rigid network: every chain
    agent can move perpendicular to the line (one null vector each, generic
    nonzero pivots and a full 2x2 block), the network stays exact."""
    rng = np.random.default_rng(8)
    P, links = _cluster(rng, 70, 2, 0.0, 0.3)
    anchors = [(int(k), rng.normal(size=2)) for k in range(0, 70, 4) for _ in range(2)]
    u = np.array([np.cos(0.5), np.sin(0.5)])
    start = 0
    tail = P[start] + 0.2 * np.arange(1, 16)[:, None] * u
    P = np.vstack([P, tail])
    chain = np.array([[start, 70]] + [[70 + i, 71 + i] for i in range(14)])
    chain2 = np.array([[70 + i, 72 + i] for i in range(13)])  # second neighbours
    F = fisher_from_links(P, np.vstack([links, chain, chain2]), anchors)
    ident = check_against_dense(F, agent_blocks(85, 2))
    assert not ident[70:].any()
    assert ident[:70].all()


def test_collinear_network_on_a_line():
    """All agents and anchor directions on the x axis: y carries no information
    (zero rows), x is exact."""
    rng = np.random.default_rng(9)
    x = np.sort(rng.random(50)) * 10
    P = np.stack([x, np.zeros(50)], axis=1)
    links = np.array([[i, j] for i in range(50) for j in range(i + 1, min(i + 4, 50))])
    anchors = [(0, np.array([1.0, 0.0])), (25, np.array([-1.0, 0.0]))]
    F = fisher_from_links(P, links, anchors)
    blocks = agent_blocks(50, 2)
    ident = check_against_dense(F, blocks)
    assert not ident.any()
    cov, _ = inverse_diagonal_blocks(F, blocks, method="sparse")
    Zx = np.linalg.inv(F.toarray()[:50, :50])
    np.testing.assert_allclose(cov[:, 0, 0], np.diag(Zx), rtol=REL)


def test_random_networks_with_weak_agents():
    """Sparse random networks (mean degree 7, 5% anchors) have isolated agents,
    single-link agents and floppy pieces: mask and blocks against the reference.
    (Seeds chosen among 100..109 for kappa <= KAPPA_MAX; most such networks are
    nearly floppy, kappa up to 1e9.)"""
    found = 0
    for seed in (100, 105):
        F, blocks, _ = random_geometric_fisher(250, 2, degree=7.0, rng=seed)
        ident = check_against_dense(F, blocks)
        found += int((~ident).sum())
    assert found > 0  # the test must exercise singular matrices


def test_3d_network_with_large_singular_fronts():
    """3-D, N = 600, mean degree 11 (seed 11: kappa 4e4 on the range of F): fronts with
    more pivots than one panel of the blocked elimination, some of them holding zero
    pivots that the certificate decided (positive round-off), against the reference."""
    from crlb.linalg._kernels import _NB
    from crlb.linalg._selinv import _certified_factor, _check_matrix

    F, blocks, _ = random_geometric_fisher(600, 3, degree=11.0, rng=11)
    ident = check_against_dense(F, blocks)
    assert (~ident).sum() > 0
    _, _, sym = _inverse_diagonal_blocks(F, blocks, method="sparse")
    fac = _certified_factor(sym, *_check_matrix(F))
    assert (sym.sn_ns[fac.singular] > _NB).any()  # a singular front beyond one panel
    assert (fac.zeroed > 0).sum() > 0  # zero pivots certified as round-off


def test_nearly_floppy_network_roundoff_pivots():
    """Regression (N = 4000, mean degree 10, seed 12345): a leading block of the
    elimination has condition ~2e8 (F itself ~1.2e6 on its range), so an exact
    zero pivot comes out as -1.3e-9 F_jj, beyond rtol = 1e-10 but within the
    round-off eps * kappa. It must count as a zero pivot (not raise
    'indefinite'), and the mask must equal the null space from shift-invert
    eigsh (10 null vectors, next eigenvalue 1.6e-5)."""
    from scipy.sparse.linalg import eigsh

    F, blocks, _ = random_geometric_fisher(4000, 2, degree=10.0, rng=12345)
    _, ok = inverse_diagonal_blocks(F, blocks, method="sparse")
    w, U = eigsh(F.tocsc(), k=40, sigma=-1e-2, which="LM")
    null = w < 1e-10
    assert null.sum() < 40 and w[~null].min() > 1e-6  # all null vectors found, clear gap
    touch = np.linalg.norm(U[:, null][blocks], axis=(1, 2))
    assert np.all((touch <= 1e-10) | (touch >= 1e-3))
    np.testing.assert_array_equal(ok, touch <= 1e-6)
    assert (~ok).sum() == 20


@pytest.mark.parametrize(("N", "seed"), [(500, 44), (1000, 30)])
def test_negative_roundoff_pivots_are_not_indefinite(N, seed):
    """Regression: floppy networks (mean degree 5) where an exact zero pivot
    came out at -4e-9 F_jj although no eliminated pivot revealed the
    ill-conditioning (a hidden eigenvalue 4e-9 of the eliminated block). Such
    pivots are zeroed and only a certificate ``x^T F x < 0`` may raise. The
    mask equals the eigendecomposition's (null eigenvalues <= 1e-12 lambda_max,
    the next >= 3e-7 lambda_max; null-basis norms per block clear-cut)."""
    F, blocks, _ = random_geometric_fisher(N, 2, degree=5.0, rng=seed)
    _, ok = inverse_diagonal_blocks(F, blocks, method="sparse")
    w, U = np.linalg.eigh(F.toarray())
    null = w <= 1e-12 * w.max()
    assert w[~null].min() >= 3e-7 * w.max()
    touch = np.linalg.norm(U[:, null][blocks], axis=(1, 2))
    assert np.all((touch <= 1e-10) | (touch >= 1e-3))
    np.testing.assert_array_equal(ok, touch <= 1e-6)


def test_many_isolated_agents():
    """Thousands of agents without any information: all flagged, the rest exact."""
    F, blocks, _ = random_geometric_fisher(300, 2, rng=4, anchor_frac=0.3)
    Fbig = sp.block_diag([F, sp.csr_array((4000, 4000))], format="csr")
    N = 300 + 2000
    bl = np.concatenate([blocks, 600 + np.arange(4000).reshape(2000, 2)])
    cov, ok = inverse_diagonal_blocks(Fbig, bl, method="sparse")
    cov0, ok0 = inverse_diagonal_blocks(F, blocks, method="sparse")
    assert ok.shape == (N,)
    assert not ok[300:].any()
    np.testing.assert_array_equal(ok[:300], ok0)
    assert_blocks_close(cov[:300][ok0], cov0[ok0])


# --------------------------------------------------------------------------- #
# bad input
# --------------------------------------------------------------------------- #
def _spd4():
    return sp.csr_array(np.array([[2.0, 1, 0, 0], [1, 2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))


@pytest.mark.parametrize(
    ("F", "match"),
    [
        (sp.csr_array(np.ones((3, 4))), r"square.*\(3, 4\)"),
        (
            sp.csr_array(np.array([[1.0, 0.5], [0.4, 1.0]])),
            r"not symmetric: \|F\[0, 1\] - F\[1, 0\]\| = 1.000e-01",
        ),
        (sp.csr_array(np.array([[1.0, np.nan], [np.nan, 1.0]])), r"non-finite entry F\[0, 1\]"),
        (sp.csr_array(np.array([[1.0, 0], [0, -1.0]])), r"F\[1, 1\] = -1.000e\+00 < 0"),
        (sp.csr_array(np.array([[0.0, 1.0], [1.0, 1.0]])), r"F\[0, 0\] = 0 but F\[0, 1\]"),
        (
            sp.csr_array(np.array([[1.0, 2.0], [2.0, 1.0]])),
            r"not positive semidefinite: elimination pivot -3.000e\+00 at index [01] ",
        ),
    ],
)
def test_bad_matrix(F, match):
    n = F.shape[0]
    for method in ("sparse", "dense"):
        with pytest.raises(InvalidParameterError, match=match):
            inverse_diagonal_blocks(F, np.arange(n)[:, None], method=method)


def test_indefinite_names_original_index():
    """A negative pivot deep inside a large sparse matrix names the original row."""
    F, blocks, _ = random_geometric_fisher(500, 2, rng=1, anchor_frac=0.5)
    F = sp.lil_array(F)
    i, j = blocks[137]  # couple agent 137's x and y so that its block is indefinite
    F[i, j] = F[j, i] = 3.0 * np.sqrt(F[i, i] * F[j, j])
    with pytest.raises(InvalidParameterError, match=rf"at index ({i}|{j}) \(F\[({i}|{j})"):
        inverse_diagonal_blocks(sp.csr_array(F), blocks, method="sparse")


@pytest.mark.parametrize(
    ("blocks", "match"),
    [
        (np.array([[0, 1], [2, 4]]), r"blocks\[1\] = \[2, 4\] has an index outside \[0, 4\)"),
        (np.array([[0, -1]]), r"blocks\[0\] = \[0, -1\] has an index outside"),
        (np.array([[0, 1], [1, 2]]), r"index 1 appears more than once \(in blocks \[0, 1\]\)"),
        (np.array([0, 1, 2]), r"shape \(n_blocks, d\), got shape \(3,\)"),
        (np.array([[0.0, 1.0]]), r"integer indices, got dtype float64"),
    ],
)
def test_bad_blocks(blocks, match):
    with pytest.raises(InvalidParameterError, match=match):
        inverse_diagonal_blocks(_spd4(), blocks)


def test_bad_options():
    with pytest.raises(InvalidParameterError, match=r"method must be .*got 'lu'"):
        inverse_diagonal_blocks(_spd4(), np.array([[0, 1]]), method="lu")
    # one domain for rtol everywhere (crlb.linalg._singular): (0, 1)
    for bad in (-1, 0):
        with pytest.raises(InvalidParameterError, match=rf"rtol must be in \(0, 1\), got {bad}"):
            inverse_diagonal_blocks(_spd4(), np.array([[0, 1]]), rtol=bad)


def test_empty_and_tiny():
    cov, ok = inverse_diagonal_blocks(sp.csr_array((0, 0)), np.zeros((0, 2), dtype=int))
    assert cov.shape == (0, 2, 2) and ok.shape == (0,)
    cov, ok = inverse_diagonal_blocks(sp.csr_array(np.array([[4.0]])), np.array([[0]]))
    assert cov[0, 0, 0] == 0.25 and ok[0]


# --------------------------------------------------------------------------- #
# ordering and symbolic analysis
# --------------------------------------------------------------------------- #
def _graph(F, blocks):
    n = F.shape[0]
    bid = np.empty(n, dtype=np.int64)
    bid[blocks.ravel()] = np.repeat(np.arange(len(blocks)), blocks.shape[1])
    c = F.tocoo()
    G = sp.csr_array((np.ones(c.nnz), (bid[c.row], bid[c.col])), shape=(len(blocks),) * 2)
    G.sum_duplicates()
    return G


@pytest.mark.parametrize(
    "G",
    [
        sp.csr_array((0, 0)),
        sp.csr_array((7, 7)),  # no edges at all
        sp.csr_array(np.ones((30, 30))),  # a clique: no separator exists
        sp.csr_array(sp.block_diag([np.ones((5, 5)), sp.identity(3), np.ones((40, 40))])),
        _graph(*random_geometric_fisher(3000, 2, rng=2)[:2]),
    ],
    ids=["empty", "edgeless", "clique", "components", "geometric"],
)
def test_nested_dissection_is_permutation(G):
    order = nested_dissection(G.indptr, G.indices)
    np.testing.assert_array_equal(np.sort(order), np.arange(G.shape[0]))


def test_nested_dissection_fill_regression():
    """Fill on a random geometric graph (2000 agents, mean degree 10): observed
    nnz(L) = 34222 with nested dissection, 557112 (16.3x) with the (random)
    natural order, 90293 (2.6x) with reverse Cuthill-McKee, 17.1 per column.
    The bounds below leave a margin of about 40%."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    G = _graph(*random_geometric_fisher(2000, 2, rng=3)[:2])
    nd = cholesky_nnz(G.indptr, G.indices, nested_dissection(G.indptr, G.indices))
    nat = cholesky_nnz(G.indptr, G.indices, np.arange(2000))
    rcm = cholesky_nnz(G.indptr, G.indices, reverse_cuthill_mckee(G, symmetric_mode=True))
    assert nat / nd > 11.5, (nat, nd)
    assert rcm / nd > 1.9, (rcm, nd)
    assert nd < 24 * 2000, nd


def test_nested_dissection_fill_regression_3d():
    """Fill on a random geometric graph in 3-D (3000 agents, mean degree 11): observed
    nnz(L) = 147085 with nested dissection (the distance-difference cut on), 450003
    (3.1x) with reverse Cuthill-McKee, 1955678 (13.3x) with the natural order. The
    bounds leave a margin of about 25%."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    G = _graph(*random_geometric_fisher(3000, 3, degree=11.0, rng=3)[:2])
    nd = cholesky_nnz(G.indptr, G.indices, nested_dissection(G.indptr, G.indices))
    rcm = cholesky_nnz(G.indptr, G.indices, reverse_cuthill_mckee(G, symmetric_mode=True))
    assert rcm / nd > 2.4, (rcm, nd)
    assert nd < 62 * 3000, nd


@pytest.mark.parametrize("seed", range(5))
def test_separator_is_minimum_vertex_cover(seed):
    """The separator shrink: a vertex cover of the bipartite edges between two
    levels, as small as a maximum matching (Koenig), checked with scipy."""
    from scipy.sparse.csgraph import maximum_bipartite_matching

    from crlb.linalg._ordering import _min_cover

    rng = np.random.default_rng(seed)
    nu, nv = rng.integers(1, 40, size=2)
    B = sp.random(nu, nv, density=0.1, random_state=rng, format="csr")
    B.data[:] = 1.0
    n = nu + nv
    G = sp.csr_array(sp.bmat([[None, B], [B.T, None]], format="csr"))
    level = np.r_[np.zeros(nu, dtype=np.int64), np.ones(nv, dtype=np.int64)]
    U = np.flatnonzero(np.diff(B.indptr) > 0)  # level-0 vertices with an edge
    V = nu + np.arange(nv)
    insep = np.zeros(n, dtype=bool)
    size = _min_cover(
        U,
        V,
        G.indptr.astype(np.int64),
        G.indices.astype(np.int64),
        level,
        0,
        insep,
    )
    r, c = B.nonzero()
    assert np.all(insep[r] | insep[nu + c])  # every edge covered
    assert size == insep.sum() == (maximum_bipartite_matching(B, perm_type="column") >= 0).sum()


def test_symbolic_against_dense_cholesky():
    """Elimination tree and column counts equal those of a dense Cholesky factor."""
    rng = np.random.default_rng(0)
    G = _graph(*random_geometric_fisher(150, 2, degree=5.0, rng=rng)[:2])
    order = nested_dissection(G.indptr, G.indices)
    A = G.toarray()[np.ix_(order, order)] * rng.uniform(0.1, 1.0, G.shape)
    A = A + A.T + np.diag(np.abs(A).sum(axis=1) + 1.0)  # SPD, same pattern
    L = np.linalg.cholesky(A)
    pattern = np.abs(np.tril(L, -1)) > 0
    parent = elimination_tree(G.indptr, G.indices, order)
    counts = column_counts(G.indptr, G.indices, order, parent)
    np.testing.assert_array_equal(counts, pattern.sum(axis=0))
    first = np.where(pattern.any(axis=0), np.argmax(pattern, axis=0), -1)
    np.testing.assert_array_equal(parent, first)
    post = postorder(parent)
    np.testing.assert_array_equal(np.sort(post), np.arange(150))
    where = np.empty(150, dtype=np.int64)
    where[post] = np.arange(150)
    has = parent >= 0
    assert np.all(where[has] < where[parent[has]])  # children before parents
