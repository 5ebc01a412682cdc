"""Exact diagonal blocks of the inverse of a large sparse Fisher matrix.

The Cramer-Rao bound of agent ``k`` is the ``d x d`` diagonal block of ``F^{-1}``
that belongs to its coordinates (the Cramer-Rao theorem of the paper's
Section on scaling laws, ``E[(u - u_hat)(u - u_hat)^*] >= F^{-1}`` with the
parameter ordering ``eta = [u_R; u_I]``). ``F`` has one nonzero ``d x d``
block per agent and per pair of agents that measure each other, so for
``N = 10^5`` agents it has a few million entries while ``F^{-1}`` is dense
with ``4 N^2 = 4 x 10^10``. :func:`inverse_diagonal_blocks` computes only the
wanted blocks, exactly (up to round-off), in four steps:

1. **Ordering.** The agents are ordered by nested dissection
   (:mod:`crlb.linalg`) on the graph of the blocks of ``F``; the ``d``
   coordinates of an agent stay together.
2. **Factorization.** A multifrontal supernodal ``F = L D L^T``: columns with
   the same pattern in ``L`` are grouped (supernodes, relaxed a little) and
   each group is eliminated as one dense frontal matrix, so most of the work
   runs in BLAS matrix products.
3. **Selected inversion.** The Takahashi recurrence
   ``Z = D^{-1} L^{-1} + (I - L^T) Z`` gives every entry of ``Z = F^{-1}`` on
   the pattern of ``L`` from entries further down and right, which lie in that
   pattern because the filled graph is chordal. In supernodal form, for a
   supernode ``J`` with below-diagonal rows ``R``:
   ``Z_RJ = -Z_RR L_RJ L_JJ^{-1}`` and
   ``Z_JJ = L_JJ^{-T} D_J^{-1} L_JJ^{-1} - (L_RJ L_JJ^{-1})^T Z_RJ``. Only the
   dense blocks ``Z`` on ``J u R`` are kept, and only while the supernodes
   below need them.
4. **Singular F.** A pivot ``d_j <= rtol F_jj`` counts as zero (the
   elimination left less than ``rtol`` of that coordinate's information;
   ``rtol`` is raised to the round-off level ``100 eps kappa`` when the
   unknowns eliminated before ``j`` are ill-conditioned, see ``_NOISE_C``); its
   column of ``L`` is set to zero and ``1 / d_j`` is replaced by ``0``. A
   pivot far below zero is zeroed too and then checked: only a certificate
   ``x^T F x < 0`` (beyond round-off, for ``x = L^{-T} e_j``) makes ``F``
   indefinite. Then
   ``G = L^{-T} D^+ L^{-1}`` is a generalized inverse (``F G F = F``), whose
   blocks equal those of the pseudo-inverse for every identifiable agent. The
   null space of ``F`` is spanned by ``v_j = L^{-T} e_j`` for the zero pivots
   ``j`` (``F v_j = L D e_j = 0``); an agent is *not identifiable* (infinite
   bound) when some ``v_j`` has an entry above ``NULL_TOL max|v_j|`` in its
   coordinates.

Examples
--------
Two agents on the x axis, one range link between them and an anchor range on
each (all unit directions along x): the y coordinates carry no information.

>>> import numpy as np
>>> import scipy.sparse as sp
>>> Fx = np.array([[2.0, -1.0], [-1.0, 2.0]])
>>> F = sp.block_diag([Fx, np.zeros((2, 2))], format="csr")
>>> blocks = np.array([[0, 2], [1, 3]])  # agent k: rows k (x) and 2 + k (y)
>>> cov, ok = inverse_diagonal_blocks(F, blocks)
>>> ok.tolist()
[False, False]

With one unit of y information per agent (say a prior) both are localized:

>>> F = sp.block_diag([Fx, np.eye(2)], format="csr")
>>> cov, ok = inverse_diagonal_blocks(F, blocks)
>>> ok.tolist(), np.round(cov[0], 6).tolist()
([True, True], [[0.666667, 0.0], [0.0, 1.0]])
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numba import njit
from numba.typed import List

from crlb._lib.validate import fraction
from crlb.errors import InvalidParameterError

from ._ordering import column_counts, elimination_tree, nested_dissection, postorder

__all__ = ["NULL_TOL", "inverse_diagonal_blocks"]

#: Relative size (to ``max |v|``) above which an entry of a null vector ``v``
#: makes its agent non-identifiable. Entries that vanish in exact arithmetic
#: come out at round-off level (at most 2e-12 of ``max |v|`` observed on the
#: benchmark networks, N = 4e3 to 1e5); a genuine entry below ``1e-8 max|v|``
#: would need an agent within 1e-8 network diameters of the centre of a
#: rotation null vector (the smallest genuine entry observed: 2e-4).
NULL_TOL = 1.0e-8

#: Null-vector sweep: a supernode whose incoming values are all below this
#: fraction of the running ``max |v|`` is skipped (its values stay 0).
_PRUNE_TOL = 1.0e-3 * NULL_TOL

#: Round-off of a pivot. Eliminating a set ``S`` of unknowns perturbs the pivot
#: ``d_j = F_jj - b^T A_SS^{-1} b`` by about ``eps kappa(A_SS) F_jj``
#: (``|delta d_j| <= ||A^{-1} b||^2 ||delta A|| <= kappa(A) F_jj ||delta A|| / ||A||``),
#: and ``kappa(A_SS) >= max_k F_kk / d_k`` over the pivots of ``S``. A pivot is
#: zero when ``d_j <= max(rtol, _NOISE_C eps kappa) F_jj``: in a nearly floppy
#: network a leading block can have ``kappa ~ 1e8`` while ``F`` itself has
#: ``1e6``, and exact zero pivots come out as ``~ -1e-9 F_jj``.
_EPS = float(np.finfo(float).eps)
_NOISE_C = 100.0

#: A pivot below ``-_NEG_FACTOR`` times that tolerance is suspect: ``F`` may be
#: indefinite. It is set to zero and checked afterwards with the certificate
#: ``x^T F x < -_CERT eps |x|^T |F| |x|`` for ``x = L^{-T} e_j`` (see
#: :func:`_verify_negative_pivots`): the tolerance is only an estimate of the
#: round-off, the certificate is not.
_NEG_FACTOR = 10.0
_CERT = 1.0e3

#: Symmetry check: relative asymmetry allowed, to the largest ``|F_ij|``.
_SYM_TOL = 1.0e-12

#: Loops instead of BLAS below this many multiply-adds per dense product.
_SMALL = 4096

#: Panel width of the blocked dense LDL^T and triangular inverse.
_NB = 64


# --------------------------------------------------------------------------- #
# BLAS threads
# --------------------------------------------------------------------------- #
def _openblas_thread_api():
    """(get, set) of the OpenBLAS that scipy (hence numba's ``np.dot``) uses, or None."""
    import ctypes
    import glob
    import os

    import scipy

    libdir = os.path.join(os.path.dirname(os.path.dirname(scipy.__file__)), "scipy.libs")
    for path in sorted(glob.glob(os.path.join(libdir, "libscipy_openblas*.so*"))):
        try:
            lib = ctypes.CDLL(path)
            get = lib.scipy_openblas_get_num_threads
            put = lib.scipy_openblas_set_num_threads
        except (OSError, AttributeError):
            continue
        get.restype = ctypes.c_int
        put.argtypes = [ctypes.c_int]
        return get, put
    return None


_BLAS_API = _openblas_thread_api()


class _single_threaded_blas:
    """Run BLAS on one thread inside the block (restores the previous count).

    Most fronts are small: multithreaded OpenBLAS on them costs far more in
    synchronisation than it gains (5-20x slower on a loaded 2-core machine).
    """

    def __enter__(self):
        self.prev = None
        if _BLAS_API is not None:
            self.prev = _BLAS_API[0]()
            _BLAS_API[1](1)
        return self

    def __exit__(self, *exc):
        if self.prev is not None:
            _BLAS_API[1](self.prev)
        return False


# --------------------------------------------------------------------------- #
# small dense kernels (loops when small, BLAS through np.dot otherwise)
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _mm(A, B):
    """A @ B for C-contiguous A (a x k) and B (k x b)."""
    a, k = A.shape
    b = B.shape[1]
    if a * k * b > _SMALL:
        return np.dot(A, B)
    C = np.zeros((a, b))
    for i in range(a):
        for t in range(k):
            f = A[i, t]
            if f != 0.0:
                for j in range(b):
                    C[i, j] += f * B[t, j]
    return C


@njit(cache=True)
def _mm_nt(A, B):
    """A @ B.T for C-contiguous A (a x k) and B (b x k)."""
    if A.shape[0] * A.shape[1] * B.shape[0] > _SMALL:
        return np.dot(A, B.T)
    return _mm(A, np.ascontiguousarray(B.T))


@njit(cache=True)
def _mm_tn(A, B):
    """A.T @ B for C-contiguous A (k x a) and B (k x b)."""
    if A.shape[0] * A.shape[1] * B.shape[1] > _SMALL:
        return np.dot(A.T, B)
    return _mm(np.ascontiguousarray(A.T), B)


@njit(cache=True)
def _partial_ldl(A, ns, fdiag, rtol, D, neg, kappa):
    """Eliminate the first ``ns`` rows/columns of the symmetric front ``A`` in place.

    On return ``A[:ns, :]`` holds ``U = L^T`` (unit upper: strictly upper
    part of ``A[:ns, :ns]`` and all of ``A[:ns, ns:]``) and ``D[:ns]`` the
    pivots. ``kappa`` is the largest ``F_kk / d_k`` over the nonzero pivots
    eliminated so far below this front (its descendants); a pivot
    ``d_j <= tol_j = max(rtol, _NOISE_C eps kappa) F_jj`` is set to 0 with its
    row of ``U``, and recorded in ``neg[j]`` when below ``-_NEG_FACTOR tol_j``
    (suspected indefinite input, verified later). Returns the updated
    ``kappa``. ``A[ns:, ns:]`` is not touched (see :func:`_schur`).
    """
    m = A.shape[0]
    for k0 in range(0, ns, _NB):
        k1 = min(k0 + _NB, ns)
        for j in range(k0, k1):
            for p in range(k0, j):
                w = A[p, j] * D[p]
                if w != 0.0:
                    for c in range(j, m):
                        A[j, c] -= w * A[p, c]
            dj = A[j, j]
            tol = max(rtol, _NOISE_C * _EPS * kappa) * fdiag[j]
            if dj <= tol:
                if dj < -_NEG_FACTOR * tol:
                    neg[j] = dj
                D[j] = 0.0
                for c in range(j + 1, m):
                    A[j, c] = 0.0
            else:
                D[j] = dj
                kappa = max(kappa, fdiag[j] / dj)
                inv = 1.0 / dj
                for c in range(j + 1, m):
                    A[j, c] *= inv
            A[j, j] = 1.0
        if k1 < ns:
            # trailing update of the fully summed rows k1..ns-1 (columns k1..m-1)
            P = A[k0:k1, k1:m].copy()
            W = P.copy()
            for t in range(k1 - k0):
                W[t, :] *= D[k0 + t]
            T = _mm_tn(np.ascontiguousarray(P[:, : ns - k1]), W)
            for i in range(ns - k1):
                for c in range(i, m - k1):
                    A[k1 + i, k1 + c] -= T[i, c]
    return kappa


@njit(cache=True)
def _schur(A, ns, D):
    """Contribution block ``A22 - U12^T D U12`` after :func:`_partial_ldl`."""
    m = A.shape[0]
    U12 = A[:ns, ns:].copy()
    W = U12.copy()
    for t in range(ns):
        W[t, :] *= D[t]
    CB = A[ns:, ns:].copy()
    T = _mm_tn(U12, W)
    for i in range(m - ns):
        for c in range(m - ns):
            CB[i, c] -= T[i, c]
    return U12, CB


@njit(cache=True)
def _unit_upper_inverse(A, ns):
    """Inverse of the unit upper triangle stored in ``A[:ns, :ns]``."""
    X = np.zeros((ns, ns))
    i1 = ns
    while i1 > 0:
        i0 = max(0, i1 - _NB)
        # diagonal block by back substitution on rows
        for i in range(i1 - 1, i0 - 1, -1):
            X[i, i] = 1.0
            for k in range(i + 1, i1):
                u = A[i, k]
                if u != 0.0:
                    for j in range(k, i1):
                        X[i, j] -= u * X[k, j]
        if i1 < ns:
            # X[i0:i1, i1:] = -X_ii @ (U[i0:i1, i1:] @ X[i1:, i1:])
            T = _mm(A[i0:i1, i1:ns].copy(), X[i1:, i1:].copy())
            S = _mm(X[i0:i1, i0:i1].copy(), T)
            for i in range(i1 - i0):
                for j in range(ns - i1):
                    X[i0 + i, i1 + j] = -S[i, j]
        i1 = i0
    return X


# --------------------------------------------------------------------------- #
# numeric factorization, selected inversion, null vectors
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _factorize(
    sn_fc, sn_ns, sn_rptr, sn_rows, ch_ptr, ch_idx, colptr, rowidx, vals, fdiag, rtol, uoff, loff
):
    nsn = sn_fc.size
    n = fdiag.size
    D = np.zeros(n)
    neg = np.zeros(n)  # negative pivots beyond the tolerance (set to zero)
    X_all = np.empty(uoff[nsn])
    Ainv_all = np.empty(uoff[nsn])
    LhT_all = np.empty(loff[nsn])
    relmap = np.full(n, -1, dtype=np.int64)
    kappa = np.zeros(nsn)  # largest F_kk / d_k in each subtree (round-off scale)
    cbs = List()
    for _s in range(nsn):
        cbs.append(np.empty((0, 0)))
    for s in range(nsn):
        fc = sn_fc[s]
        ns = sn_ns[s]
        rows = sn_rows[sn_rptr[s] : sn_rptr[s + 1]]
        nr = rows.size
        m = ns + nr
        for k in range(ns):
            relmap[fc + k] = k
        for k in range(nr):
            relmap[rows[k]] = ns + k
        A = np.zeros((m, m))
        for jj in range(ns):
            j = fc + jj
            for p in range(colptr[j], colptr[j + 1]):
                li = relmap[rowidx[p]]
                if li < 0:
                    return -2, s, D, neg, X_all, Ainv_all, LhT_all
                A[li, jj] += vals[p]
                if li != jj:
                    A[jj, li] += vals[p]
        for q in range(ch_ptr[s], ch_ptr[s + 1]):
            c = ch_idx[q]
            cb = cbs[c]
            crows = sn_rows[sn_rptr[c] : sn_rptr[c + 1]]
            r = crows.size
            pos = np.empty(r, dtype=np.int64)
            for a in range(r):
                pos[a] = relmap[crows[a]]
                if pos[a] < 0:
                    return -2, s, D, neg, X_all, Ainv_all, LhT_all
            for a in range(r):
                pa = pos[a]
                for b in range(r):
                    A[pa, pos[b]] += cb[a, b]
            cbs[c] = np.empty((0, 0))
        for k in range(m):
            if k < ns:
                relmap[fc + k] = -1
            else:
                relmap[rows[k - ns]] = -1
        Dl = D[fc : fc + ns]
        kin = 0.0
        for q in range(ch_ptr[s], ch_ptr[s + 1]):
            kin = max(kin, kappa[ch_idx[q]])
        kappa[s] = _partial_ldl(A, ns, fdiag[fc : fc + ns], rtol, Dl, neg[fc : fc + ns], kin)
        X = _unit_upper_inverse(A, ns)
        Y = X.copy()
        for j in range(ns):
            dp = 1.0 / Dl[j] if Dl[j] > 0.0 else 0.0
            Y[:, j] *= dp
        Ainv = _mm_nt(Y, X)
        o = uoff[s]
        X_all[o : o + ns * ns] = X.ravel()
        Ainv_all[o : o + ns * ns] = Ainv.ravel()
        if nr > 0:
            U12, CB = _schur(A, ns, Dl)
            LhT = _mm(X, U12)
            LhT_all[loff[s] : loff[s] + ns * nr] = LhT.ravel()
            cbs[s] = CB
    return 0, 0, D, neg, X_all, Ainv_all, LhT_all


@njit(cache=True)
def _bsearch(a, x):
    lo = 0
    hi = a.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if a[mid] < x:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _front_positions(rows, pfc, pns, prows):
    """Positions of the global indices ``rows`` in the front ``[pfc .. pfc+pns) u prows``."""
    pos = np.empty(rows.size, dtype=np.int64)
    for a in range(rows.size):
        g = rows[a]
        if g < pfc + pns:
            pos[a] = g - pfc
        else:
            pos[a] = pns + _bsearch(prows, g)
    return pos


@njit(cache=True)
def _selected_inverse(
    sn_fc, sn_ns, sn_rptr, sn_rows, sn_parent, nchild, Ainv_all, LhT_all, uoff, loff
):
    """Diagonal block ``G_JJ`` of every supernode ``J``, flattened (offsets ``uoff``).

    Supernodes are visited from the root down; the dense ``G`` on ``J u R`` of
    a supernode is kept until its last child has gathered its ``G_RR`` from it.
    """
    nsn = sn_fc.size
    out = np.empty(uoff[nsn])
    fronts = List()
    for _s in range(nsn):
        fronts.append(np.empty((0, 0)))
    remaining = nchild.copy()
    for s in range(nsn - 1, -1, -1):
        ns = sn_ns[s]
        rows = sn_rows[sn_rptr[s] : sn_rptr[s + 1]]
        nr = rows.size
        o = uoff[s]
        Ainv = Ainv_all[o : o + ns * ns].reshape((ns, ns))
        p = sn_parent[s]
        if nr == 0:
            GJJ = Ainv.copy()
            GJR = np.empty((ns, 0))
            GRR = np.empty((0, 0))
        else:
            pfc = sn_fc[p]
            pns = sn_ns[p]
            prows = sn_rows[sn_rptr[p] : sn_rptr[p + 1]]
            pos = _front_positions(rows, pfc, pns, prows)
            Gp = fronts[p]
            GRR = np.empty((nr, nr))
            for a in range(nr):
                pa = pos[a]
                for b in range(nr):
                    GRR[a, b] = Gp[pa, pos[b]]
            LhT = LhT_all[loff[s] : loff[s] + ns * nr].reshape((ns, nr))
            GJR = _mm(LhT, GRR)
            GJR *= -1.0
            GJJ = Ainv - _mm_nt(LhT, GJR)
        # symmetrize the diagonal block (round-off) and store it
        for i in range(ns):
            for j in range(i, ns):
                v = 0.5 * (GJJ[i, j] + GJJ[j, i])
                out[o + i * ns + j] = v
                out[o + j * ns + i] = v
        if nchild[s] > 0:
            m = ns + nr
            G = np.empty((m, m))
            for i in range(ns):
                for j in range(ns):
                    G[i, j] = GJJ[i, j]
                for j in range(nr):
                    G[i, ns + j] = GJR[i, j]
                    G[ns + j, i] = GJR[i, j]
            for i in range(nr):
                for j in range(nr):
                    G[ns + i, ns + j] = GRR[i, j]
            fronts[s] = G
        if p >= 0:
            remaining[p] -= 1
            if remaining[p] == 0:
                fronts[p] = np.empty((0, 0))
    return out


@njit(cache=True)
def _quad_form(x, base, colptr, rowidx, vals):
    """``x^T F x`` and ``|x|^T |F| |x|`` for ``x`` living on dofs ``base..base+len(x)``."""
    q = 0.0
    s = 0.0
    top = base + x.size
    for j in range(base, top):
        xj = x[j - base]
        if xj == 0.0:
            continue
        for p in range(colptr[j], colptr[j + 1]):
            i = rowidx[p]
            if i < top:
                w = vals[p] * x[i - base] * xj
                if i != j:
                    w *= 2.0
                q += w
                s += abs(w)
    return q, s


@njit(cache=True)
def _subtree_first(parent):
    """First node of each subtree of a postordered forest (subtrees are contiguous)."""
    first = np.arange(parent.size)
    for s in range(parent.size):
        p = parent[s]
        if p >= 0:
            first[p] = min(first[p], first[s])
    return first


@njit(cache=True)
def _null_sweep(s0, locs, first, sn_fc, sn_ns, sn_rptr, sn_rows, X_all, LhT_all, uoff, loff):
    """Null vectors ``L^{-T} e_j`` for the zero pivots ``fc[s0] + locs`` of supernode ``s0``.

    Their support lies in the subtree of ``s0``, i.e. supernodes
    ``first..s0`` whose dofs are ``base..top-1``; returns ``(V, base)`` with
    ``V`` of shape ``(top - base, len(locs))``.
    """
    k = locs.size
    base = sn_fc[first]
    top = sn_fc[s0] + sn_ns[s0]
    V = np.zeros((top - base, k))
    runmax = np.zeros(k)
    ns0 = sn_ns[s0]
    o = uoff[s0]
    X = X_all[o : o + ns0 * ns0].reshape((ns0, ns0))
    for q in range(k):
        for i in range(ns0):
            v = X[i, locs[q]]
            V[sn_fc[s0] - base + i, q] = v
            runmax[q] = max(runmax[q], abs(v))
    for s in range(s0 - 1, first - 1, -1):
        ns = sn_ns[s]
        rows = sn_rows[sn_rptr[s] : sn_rptr[s + 1]]
        nr = rows.size
        vR = np.zeros((nr, k))
        live = False
        for a in range(nr):
            g = rows[a]
            if g < top:
                for q in range(k):
                    v = V[g - base, q]
                    vR[a, q] = v
                    if abs(v) > _PRUNE_TOL * runmax[q]:
                        live = True
        if not live:
            continue
        LhT = LhT_all[loff[s] : loff[s] + ns * nr].reshape((ns, nr))
        vJ = _mm(LhT, vR)
        fc = sn_fc[s]
        for i in range(ns):
            for q in range(k):
                v = -vJ[i, q]
                V[fc - base + i, q] = v
                runmax[q] = max(runmax[q], abs(v))
    return V, base


@njit(cache=True)
def _touched_dofs(generic, first, sn_fc, sn_ns, sn_rptr, sn_rows, X_all, LhT_all, uoff, loff):
    """Dofs where a null vector ``L^{-T} e_j`` (``j`` in ``generic``, sorted) exceeds
    ``NULL_TOL`` of its largest entry. Zero pivots of one supernode are swept
    together, at most 32 at a time."""
    n = sn_fc[-1] + sn_ns[-1]
    touched = np.zeros(n, dtype=np.bool_)
    i = 0
    while i < generic.size:
        # supernode of generic[i]: sn_fc is increasing
        s0 = np.searchsorted(sn_fc, generic[i], side="right") - 1
        end = sn_fc[s0] + sn_ns[s0]
        j = i
        while j < generic.size and generic[j] < end and j - i < 32:
            j += 1
        locs = generic[i:j] - sn_fc[s0]
        V, base = _null_sweep(
            s0, locs, first[s0], sn_fc, sn_ns, sn_rptr, sn_rows, X_all, LhT_all, uoff, loff
        )
        k = j - i
        vmax = np.zeros(k)
        for r in range(V.shape[0]):
            for q in range(k):
                vmax[q] = max(vmax[q], abs(V[r, q]))
        for r in range(V.shape[0]):
            for q in range(k):
                if abs(V[r, q]) > NULL_TOL * vmax[q]:
                    touched[base + r] = True
                    break
        i = j
    return touched


# --------------------------------------------------------------------------- #
# symbolic analysis
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _supernodes(parent, count, relax_cols, relax_frac):
    """Partition postordered columns into (relaxed) supernodes.

    Columns ``j-1, j`` share a supernode when ``parent[j-1] == j`` and
    ``count[j-1] == count[j] + 1`` (identical structure below ``j``). Then a
    supernode is merged into its parent supernode when the parent follows it
    directly and the explicit zeros stay below ``relax_frac`` of the merged
    entries, or the merged supernode has at most ``relax_cols`` columns.
    """
    n = parent.size
    start = np.empty(n + 1, dtype=np.int64)
    ns = 0
    for j in range(n):
        if j == 0 or not (parent[j - 1] == j and count[j - 1] == count[j] + 1):
            start[ns] = j
            ns += 1
    start[ns] = n
    out = np.empty(ns + 1, dtype=np.int64)
    nout = 0
    a = start[0]
    b = start[1] - 1
    z = 0.0
    for t in range(1, ns):
        c0 = start[t]
        c = start[t + 1] - 1
        merge = False
        if parent[b] == c0:
            nc = c - a + 1
            dz = (b - a + 1) * ((c - b) + count[c] - count[b])
            newz = z + dz
            total = nc * (count[c] + 1.0) + nc * (nc - 1.0) / 2.0
            if nc <= relax_cols or newz <= relax_frac * total:
                merge = True
                z = newz
                b = c
        if not merge:
            out[nout] = a
            nout += 1
            a = c0
            b = c
            z = 0.0
    out[nout] = a
    nout += 1
    out[nout] = n
    return out[: nout + 1]


@njit(cache=True)
def _supernode_structure(sn_start, parent, count, indptr, indices, order, inv):
    """Row structure (below the supernode) of each supernode, in block units."""
    nsn = sn_start.size - 1
    n = parent.size
    sn_of = np.empty(n, dtype=np.int64)
    for s in range(nsn):
        for j in range(sn_start[s], sn_start[s + 1]):
            sn_of[j] = s
    sn_parent = np.full(nsn, -1, dtype=np.int64)
    for s in range(nsn):
        p = parent[sn_start[s + 1] - 1]
        if p >= 0:
            sn_parent[s] = sn_of[p]
    nchild = np.zeros(nsn, dtype=np.int64)
    for s in range(nsn):
        if sn_parent[s] >= 0:
            nchild[sn_parent[s]] += 1
    ch_ptr = np.zeros(nsn + 1, dtype=np.int64)
    for s in range(nsn):
        ch_ptr[s + 1] = ch_ptr[s] + nchild[s]
    ch_idx = np.empty(ch_ptr[nsn], dtype=np.int64)
    fill = ch_ptr[:-1].copy()
    for s in range(nsn):
        p = sn_parent[s]
        if p >= 0:
            ch_idx[fill[p]] = s
            fill[p] += 1
    rptr = np.zeros(nsn + 1, dtype=np.int64)
    for s in range(nsn):
        rptr[s + 1] = rptr[s] + count[sn_start[s + 1] - 1]
    rows = np.empty(rptr[nsn], dtype=np.int64)
    mark = np.full(n, -1, dtype=np.int64)
    for s in range(nsn):
        last = sn_start[s + 1] - 1
        k = rptr[s]
        for j in range(sn_start[s], last + 1):
            v = order[j]
            for p in range(indptr[v], indptr[v + 1]):
                i = inv[indices[p]]
                if i > last and mark[i] != s:
                    mark[i] = s
                    rows[k] = i
                    k += 1
        for q in range(ch_ptr[s], ch_ptr[s + 1]):
            c = ch_idx[q]
            for t in range(rptr[c], rptr[c + 1]):
                i = rows[t]
                if i > last and mark[i] != s:
                    mark[i] = s
                    rows[k] = i
                    k += 1
        if k != rptr[s + 1]:
            return sn_parent, nchild, ch_ptr, ch_idx, rptr, rows, False
        rows[rptr[s] : k].sort()
    return sn_parent, nchild, ch_ptr, ch_idx, rptr, rows, True


@njit(cache=True)
def _expand_to_dofs(sn_start, rptr, rows, bstart):
    """Dof-level first column, column count and row lists of each supernode."""
    nsn = sn_start.size - 1
    sn_fc = np.empty(nsn, dtype=np.int64)
    sn_ns = np.empty(nsn, dtype=np.int64)
    drptr = np.zeros(nsn + 1, dtype=np.int64)
    for s in range(nsn):
        sn_fc[s] = bstart[sn_start[s]]
        sn_ns[s] = bstart[sn_start[s + 1]] - sn_fc[s]
        c = 0
        for t in range(rptr[s], rptr[s + 1]):
            c += bstart[rows[t] + 1] - bstart[rows[t]]
        drptr[s + 1] = drptr[s] + c
    drows = np.empty(drptr[nsn], dtype=np.int64)
    for s in range(nsn):
        k = drptr[s]
        for t in range(rptr[s], rptr[s + 1]):
            for g in range(bstart[rows[t]], bstart[rows[t] + 1]):
                drows[k] = g
                k += 1
    return sn_fc, sn_ns, drptr, drows


@njit(cache=True)
def _block_graph(indptr, indices, bid, nblk):
    """CSR pattern (no diagonal, no duplicates) of the graph of the blocks of F."""
    n = indptr.size - 1
    # dofs of each block, grouped
    cnt = np.zeros(nblk + 1, dtype=np.int64)
    for r in range(n):
        cnt[bid[r] + 1] += 1
    for b in range(nblk):
        cnt[b + 1] += cnt[b]
    dofs = np.empty(n, dtype=np.int64)
    fill = cnt[:-1].copy()
    for r in range(n):
        dofs[fill[bid[r]]] = r
        fill[bid[r]] += 1
    mark = np.full(nblk, -1, dtype=np.int64)
    gptr = np.zeros(nblk + 1, dtype=np.int64)
    for sweep in range(2):
        if sweep == 1:
            for b in range(nblk):
                gptr[b + 1] += gptr[b]
            gind = np.empty(gptr[nblk], dtype=np.int64)
            mark[:] = -1
        else:
            gind = np.empty(0, dtype=np.int64)
        for b in range(nblk):
            k = gptr[b]
            for t in range(cnt[b], cnt[b + 1]):
                r = dofs[t]
                for p in range(indptr[r], indptr[r + 1]):
                    c = bid[indices[p]]
                    if c != b and mark[c] != b:
                        mark[c] = b
                        if sweep == 0:
                            gptr[b + 1] += 1
                        else:
                            gind[k] = c
                            k += 1
    return gptr, gind


@njit(cache=True)
def _permuted_lower_csc(indptr, indices, data, newpos):
    """Lower triangle (rows >= column) of ``P F P^T`` in CSC, zeros dropped."""
    n = indptr.size - 1
    cnt = np.zeros(n + 1, dtype=np.int64)
    for r in range(n):
        i = newpos[r]
        for p in range(indptr[r], indptr[r + 1]):
            j = newpos[indices[p]]
            if i >= j and data[p] != 0.0:
                cnt[j + 1] += 1
    for j in range(n):
        cnt[j + 1] += cnt[j]
    rowidx = np.empty(cnt[n], dtype=np.int64)
    vals = np.empty(cnt[n])
    fill = cnt[:-1].copy()
    for r in range(n):
        i = newpos[r]
        for p in range(indptr[r], indptr[r + 1]):
            j = newpos[indices[p]]
            if i >= j and data[p] != 0.0:
                rowidx[fill[j]] = i
                vals[fill[j]] = data[p]
                fill[j] += 1
    return cnt, rowidx, vals


@dataclass
class _Symbolic:
    """Ordering and supernodal structure (dof level, permuted numbering)."""

    n: int
    dof_order: np.ndarray  # dof_order[new] = original dof
    dof_newpos: np.ndarray  # inverse permutation
    block_of_new: np.ndarray  # original block id of each new block position
    bstart: np.ndarray  # dof start of each new block position
    sn_fc: np.ndarray
    sn_ns: np.ndarray
    sn_rptr: np.ndarray
    sn_rows: np.ndarray
    sn_parent: np.ndarray
    nchild: np.ndarray
    ch_ptr: np.ndarray
    ch_idx: np.ndarray
    sn_bstart: np.ndarray  # first new block of each supernode (size nsn + 1)
    uoff: np.ndarray
    loff: np.ndarray
    times: dict = field(default_factory=dict)

    @property
    def nnz_l(self) -> int:
        """Entries of ``L`` held by the supernodes (diagonal blocks as triangles)."""
        ns = self.sn_ns
        nr = np.diff(self.sn_rptr)
        return int(np.sum(ns * (ns + 1) // 2 + ns * nr))


@dataclass
class _Factor:
    D: np.ndarray
    X_all: np.ndarray
    Ainv_all: np.ndarray
    LhT_all: np.ndarray


def _block_members(blocks: np.ndarray, n: int):
    """Dof -> block id; dofs outside ``blocks`` become singleton blocks."""
    nb, d = blocks.shape
    bid = np.full(n, -1, dtype=np.int64)
    bid[blocks.ravel()] = np.repeat(np.arange(nb), d)
    extra = np.flatnonzero(bid < 0)
    bid[extra] = nb + np.arange(extra.size)
    nblk = nb + extra.size
    size = np.full(nblk, d, dtype=np.int64)
    size[nb:] = 1
    members = np.empty(n, dtype=np.int64)  # dofs of block b in members[mptr[b]:mptr[b+1]]
    mptr = np.zeros(nblk + 1, dtype=np.int64)
    mptr[1:] = np.cumsum(size)
    members[: nb * d] = blocks.ravel()
    members[nb * d :] = extra
    return bid, nblk, size, members, mptr


def _analyze(F: sp.csr_array, blocks: np.ndarray, method: str, relax=(8, 0.05)) -> _Symbolic:
    times = {}
    t0 = time.perf_counter()
    n = F.shape[0]
    bid, nblk, size, members, mptr = _block_members(blocks, n)
    gptr, gind = _block_graph(F.indptr.astype(np.int64), F.indices.astype(np.int64), bid, nblk)
    if method == "dense":
        order = np.arange(nblk)
    else:
        order = nested_dissection(gptr, gind)
    times["ordering"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    parent = elimination_tree(gptr, gind, order)
    post = postorder(parent)
    order = order[post]
    inv = np.empty(nblk, dtype=np.int64)
    inv[order] = np.arange(nblk)
    parent = elimination_tree(gptr, gind, order)
    count = column_counts(gptr, gind, order, parent)
    if method == "dense":
        # one supernode holding everything: a dense LDL^T of the whole matrix
        sn_start = np.array([0, nblk], dtype=np.int64)
        parent = np.full(nblk, -1, dtype=np.int64)
        parent[:-1] = np.arange(1, nblk)
        count = np.arange(nblk - 1, -1, -1, dtype=np.int64)
    else:
        sn_start = _supernodes(parent, count, relax[0], relax[1])
    sn_parent, nchild, ch_ptr, ch_idx, rptr, rows, ok = _supernode_structure(
        sn_start, parent, count, gptr, gind, order, inv
    )
    if not ok:  # pragma: no cover - would be a bug in the symbolic analysis
        raise RuntimeError("internal error: supernode structure does not match column counts")
    bsz = size[order]
    bstart = np.zeros(nblk + 1, dtype=np.int64)
    bstart[1:] = np.cumsum(bsz)
    sn_fc, sn_ns, drptr, drows = _expand_to_dofs(sn_start, rptr, rows, bstart)
    # dofs of new block q are members[mptr[order[q]] + (0 .. bsz[q])]
    dof_order = members[np.repeat(mptr[order] - bstart[:-1], bsz) + np.arange(n)]
    dof_newpos = np.empty(n, dtype=np.int64)
    dof_newpos[dof_order] = np.arange(n)
    uoff = np.zeros(sn_fc.size + 1, dtype=np.int64)
    uoff[1:] = np.cumsum(sn_ns * sn_ns)
    loff = np.zeros(sn_fc.size + 1, dtype=np.int64)
    loff[1:] = np.cumsum(sn_ns * np.diff(drptr))
    times["symbolic"] = time.perf_counter() - t0
    return _Symbolic(
        n=n,
        dof_order=dof_order,
        dof_newpos=dof_newpos,
        block_of_new=order,
        bstart=bstart,
        sn_fc=sn_fc,
        sn_ns=sn_ns,
        sn_rptr=drptr,
        sn_rows=drows,
        sn_parent=sn_parent,
        nchild=nchild,
        ch_ptr=ch_ptr,
        ch_idx=ch_idx,
        sn_bstart=sn_start,
        uoff=uoff,
        loff=loff,
        times=times,
    )


def _factorize_numeric(sym: _Symbolic, F: sp.csr_array, fdiag: np.ndarray, rtol: float):
    colptr, rowidx, vals = _permuted_lower_csc(
        F.indptr.astype(np.int64), F.indices.astype(np.int64), F.data, sym.dof_newpos
    )
    status, where, D, neg, X_all, Ainv_all, LhT_all = _factorize(
        sym.sn_fc,
        sym.sn_ns,
        sym.sn_rptr,
        sym.sn_rows,
        sym.ch_ptr,
        sym.ch_idx,
        colptr,
        rowidx,
        vals,
        fdiag[sym.dof_order],
        float(rtol),
        sym.uoff,
        sym.loff,
    )
    if status == -2:  # pragma: no cover - would be a bug in the symbolic analysis
        raise RuntimeError(
            f"internal error: entry outside the symbolic pattern (supernode {where})"
        )
    fac = _Factor(D=D, X_all=X_all, Ainv_all=Ainv_all, LhT_all=LhT_all)
    _verify_negative_pivots(sym, fac, neg, fdiag, (colptr, rowidx, vals))
    return fac


def _sweep_args(sym, fac):
    """Supernodal structure and factor arrays, in the order the sweep kernels take them."""
    return (
        sym.sn_fc,
        sym.sn_ns,
        sym.sn_rptr,
        sym.sn_rows,
        fac.X_all,
        fac.LhT_all,
        sym.uoff,
        sym.loff,
    )


def _verify_negative_pivots(sym, fac, neg, fdiag, lower, most=16):
    """Raise if a negative pivot proves that ``F`` is indefinite.

    A pivot ``d_j`` far below zero was set to zero during the factorization.
    In exact arithmetic ``x = L^{-T} e_j`` has ``x^T F x = d_j``; its computed
    value is a certificate: for PSD ``F`` the computed ``x^T F x`` cannot fall
    below ``-_CERT eps |x|^T |F| |x|`` (round-off of a quadratic form with at
    most a few hundred terms per row), whatever round-off made ``d_j``
    negative. Checks the ``most`` most negative pivots (relative to ``F_jj``).
    """
    cand = np.flatnonzero(neg < 0)
    if cand.size == 0:
        return
    fd = fdiag[sym.dof_order]
    cand = cand[np.argsort(neg[cand] / fd[cand])][:most]
    sn_of = np.repeat(np.arange(sym.sn_fc.size), sym.sn_ns)
    first = _subtree_first(sym.sn_parent)
    for j in cand:
        s0 = int(sn_of[j])
        loc = np.array([j - sym.sn_fc[s0]], dtype=np.int64)
        V, base = _null_sweep(s0, loc, int(first[s0]), *_sweep_args(sym, fac))
        q, scale = _quad_form(np.ascontiguousarray(V[:, 0]), base, *lower)
        if q < -_CERT * _EPS * scale:
            i = int(sym.dof_order[j])
            raise InvalidParameterError(
                f"F is not positive semidefinite: elimination pivot {neg[j]:.3e} at index {i} "
                f"(F[{i}, {i}] = {fdiag[i]:.3e}); x^T F x = {q:.3e} < 0 for x = L^-T e_{i}"
            )


def _identifiable(sym: _Symbolic, fac: _Factor, fdiag_new: np.ndarray) -> np.ndarray:
    """Identifiable flag of each new block position (False: a null vector touches it)."""
    nblk = sym.block_of_new.size
    ok = np.ones(nblk, dtype=bool)
    zero = fac.D == 0.0
    if not zero.any():
        return ok
    blk_of_dof = np.repeat(np.arange(nblk), np.diff(sym.bstart))
    # a zero pivot of a dof without information (zero row of F) is e_j itself
    trivial = zero & (fdiag_new == 0.0)
    ok[blk_of_dof[trivial]] = False
    generic = np.flatnonzero(zero & ~trivial)
    if generic.size == 0:
        return ok
    touched = _touched_dofs(generic, _subtree_first(sym.sn_parent), *_sweep_args(sym, fac))
    ok[blk_of_dof[touched]] = False
    return ok


# --------------------------------------------------------------------------- #
# input checks and front end
# --------------------------------------------------------------------------- #
def _check_matrix(F) -> tuple[sp.csr_array, np.ndarray]:
    if not sp.issparse(F):
        arr = np.asarray(F, dtype=float)
        if arr.ndim != 2:
            raise InvalidParameterError(f"F must be a 2-D matrix, got shape {arr.shape}")
        F = sp.csr_array(arr)
    if F.ndim != 2 or F.shape[0] != F.shape[1]:
        raise InvalidParameterError(f"F must be square, got shape {F.shape}")
    F = sp.csr_array(F, dtype=float, copy=True)
    F.sum_duplicates()
    if not np.all(np.isfinite(F.data)):
        bad = np.flatnonzero(~np.isfinite(F.data))[0]
        r = int(np.searchsorted(F.indptr, bad, side="right") - 1)
        raise InvalidParameterError(
            f"F has a non-finite entry F[{r}, {int(F.indices[bad])}] = {F.data[bad]}"
        )
    F.eliminate_zeros()
    scale = float(np.abs(F.data).max()) if F.nnz else 0.0
    F.sort_indices()
    Ft = sp.csr_array(F.T)
    Ft.sort_indices()
    if np.array_equal(F.indptr, Ft.indptr) and np.array_equal(F.indices, Ft.indices):
        diff = F.data - Ft.data  # same pattern: compare the values directly
        k = int(np.argmax(np.abs(diff))) if F.nnz else 0
        worst = abs(float(diff[k])) if F.nnz else 0.0
        i = int(np.searchsorted(F.indptr, k, side="right") - 1) if F.nnz else 0
        j = int(F.indices[k]) if F.nnz else 0
    else:
        c = (F - Ft).tocoo()
        k = int(np.argmax(np.abs(c.data))) if c.nnz else 0
        worst = abs(float(c.data[k])) if c.nnz else 0.0
        i, j = (int(c.row[k]), int(c.col[k])) if c.nnz else (0, 0)
    if worst > _SYM_TOL * scale:
        raise InvalidParameterError(
            f"F is not symmetric: |F[{i}, {j}] - F[{j}, {i}]| = {worst:.3e} exceeds "
            f"{_SYM_TOL:g} times max|F| = {scale:.3e}"
        )
    fdiag = F.diagonal()
    if np.any(fdiag < 0):
        i = int(np.flatnonzero(fdiag < 0)[0])
        raise InvalidParameterError(
            f"F is not positive semidefinite: diagonal entry F[{i}, {i}] = {fdiag[i]:.3e} < 0"
        )
    zero_rows = np.flatnonzero(fdiag == 0)
    if zero_rows.size:
        nnz_row = np.diff(F.indptr)[zero_rows]
        if np.any(nnz_row > 0):
            i = int(zero_rows[np.flatnonzero(nnz_row > 0)[0]])
            j = int(F.indices[F.indptr[i]])
            raise InvalidParameterError(
                f"F is not positive semidefinite: F[{i}, {i}] = 0 but F[{i}, {j}] = "
                f"{F[i, j]:.3e} != 0"
            )
    return F, fdiag


def _check_blocks(blocks, n: int) -> np.ndarray:
    b = np.asarray(blocks)
    if b.ndim != 2 or b.shape[1] < 1:
        raise InvalidParameterError(
            f"blocks must be an int array of shape (n_blocks, d), got shape {b.shape}"
        )
    if b.size and not np.issubdtype(b.dtype, np.integer):
        raise InvalidParameterError(f"blocks must hold integer indices, got dtype {b.dtype}")
    b = b.astype(np.int64)
    if b.size and (b.min() < 0 or b.max() >= n):
        k = int(np.flatnonzero((b.ravel() < 0) | (b.ravel() >= n))[0])
        raise InvalidParameterError(
            f"blocks[{k // b.shape[1]}] = {b[k // b.shape[1]].tolist()} has an index outside "
            f"[0, {n}) (F has {n} rows)"
        )
    counts = np.bincount(b.ravel(), minlength=n)
    if np.any(counts > 1):
        i = int(np.flatnonzero(counts > 1)[0])
        where = np.flatnonzero((b == i).any(axis=1)).tolist()
        raise InvalidParameterError(f"blocks: index {i} appears more than once (in blocks {where})")
    return b


def inverse_diagonal_blocks(
    F, blocks, *, rtol: float = 1e-10, method: str = "auto"
) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal blocks of the inverse of a sparse symmetric PSD matrix.

    Parameters
    ----------
    F : scipy.sparse matrix or array, shape (n, n)
        Symmetric positive semidefinite (a Fisher information matrix, units of
        inverse squared position, e.g. 1/m^2). Any sparse format; dense arrays
        are accepted too.
    blocks : int array, shape (n_blocks, d)
        Indices of each block, e.g. ``[[k, N + k] for k in range(N)]`` for the
        ordering ``[x_1..x_N, y_1..y_N]``. Indices not in any block are still
        used (their rows of ``F`` matter) but no block is returned for them.
    rtol : float, optional
        A pivot ``d_j <= tol_j = max(rtol, 100 eps kappa_j) F_jj`` of the
        ``L D L^T`` elimination is taken as zero (singular ``F``), where
        ``kappa_j`` is the largest ``F_kk / d_k`` among the unknowns eliminated
        before ``j`` that couple to it (the round-off of ``d_j`` is about
        ``eps kappa_j F_jj``). A pivot below ``-10 tol_j`` means ``F`` is
        indefinite.
    method : {"auto", "sparse", "dense"}, optional
        "sparse": nested dissection + supernodal multifrontal factorization
        and selected inversion. "dense": the same elimination on the whole
        matrix as one dense front (natural order). "auto" takes "dense" for
        ``n <= 64`` (no faster beyond: both take about 1 ms there).

    Returns
    -------
    cov : ndarray, shape (n_blocks, d, d)
        ``cov[b]`` is ``F^{-1}[blocks[b]][:, blocks[b]]`` (units of squared
        position, e.g. m^2). When ``F`` is singular it is the block of the
        generalized inverse ``G = L^{-T} D^+ L^{-1}``: equal to the
        pseudo-inverse's block for identifiable blocks, meaningless for the
        others.
    identifiable : ndarray of bool, shape (n_blocks,)
        False when a null vector of ``F`` has an entry in the block's indices
        (above ``NULL_TOL`` of its largest entry): that block's bound is
        infinite.

    Raises
    ------
    InvalidParameterError
        ``F`` not square, not symmetric (relative asymmetry above 1e-12 of
        ``max|F|``), not finite, or indefinite (naming the index); ``blocks``
        of the wrong shape, out of range or with a repeated index; bad
        ``rtol`` or ``method``.

    Notes
    -----
    With ``F = L D L^T`` (``L`` unit lower triangular) the Takahashi
    recurrence ``Z = D^+ L^{-1} + (I - L^T) Z`` holds for ``Z = L^{-T} D^+
    L^{-1}``; its upper triangle ``Z_ij = delta_ij D^+_jj - sum_{k > i} L_ki
    Z_kj`` needs ``Z`` only on the pattern of ``L``. A zero pivot (``d_j <=
    rtol F_jj``) gets ``D^+_jj = 0`` and a zero column of ``L``; then ``F Z F =
    F`` and ``x^T Z y = x^T F^+ y`` for all ``x, y`` orthogonal to the null
    space, i.e. for the coordinates of every identifiable block. Cost on a
    planar geometric graph: ``O(n^{3/2})`` time and ``O(n log n)`` memory.

    Examples
    --------
    A chain of three agents in 1-D (d = 1), the first anchored:

    >>> import numpy as np, scipy.sparse as sp
    >>> F = sp.csr_array(np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 1]]))
    >>> cov, ok = inverse_diagonal_blocks(F, np.arange(3)[:, None], method="sparse")
    >>> cov[:, 0, 0].round(6).tolist(), ok.all()
    ([1.0, 2.0, 3.0], np.True_)
    """
    cov, ok, _ = _inverse_diagonal_blocks(F, blocks, rtol=rtol, method=method)
    return cov, ok


def _inverse_diagonal_blocks(F, blocks, *, rtol=1e-10, method="auto"):
    """:func:`inverse_diagonal_blocks` also returning the symbolic analysis (timings)."""
    if method not in ("auto", "sparse", "dense"):
        raise InvalidParameterError(f"method must be 'auto', 'sparse' or 'dense', got {method!r}")
    fraction("rtol", rtol, interval="[0, 1)")
    t0 = time.perf_counter()
    F, fdiag = _check_matrix(F)
    n = F.shape[0]
    b = _check_blocks(blocks, n)
    t_check = time.perf_counter() - t0
    if method == "auto":
        method = "dense" if n <= 64 else "sparse"
    nb, d = b.shape
    if n == 0:
        return np.zeros((nb, d, d)), np.ones(nb, dtype=bool), None
    sym = _analyze(F, b, method)
    sym.times["check"] = t_check
    with _single_threaded_blas():
        t0 = time.perf_counter()
        fac = _factorize_numeric(sym, F, fdiag, rtol)
        sym.times["factor"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        diag = _selected_inverse(
            sym.sn_fc,
            sym.sn_ns,
            sym.sn_rptr,
            sym.sn_rows,
            sym.sn_parent,
            sym.nchild,
            fac.Ainv_all,
            fac.LhT_all,
            sym.uoff,
            sym.loff,
        )
        sym.times["selinv"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        ok_new = _identifiable(sym, fac, fdiag[sym.dof_order])
        sym.times["null"] = time.perf_counter() - t0
    # read the user blocks off the supernode diagonal blocks
    newblk = np.empty(sym.block_of_new.size, dtype=np.int64)
    newblk[sym.block_of_new] = np.arange(sym.block_of_new.size)
    pos = newblk[:nb]  # new position of each user block
    nsn = sym.sn_fc.size
    sn_of_blk = np.repeat(np.arange(nsn), np.diff(sym.sn_bstart))
    s = sn_of_blk[pos]
    first = sym.bstart[pos] - sym.sn_fc[s]  # local offset of the block in its supernode
    ns = sym.sn_ns[s]
    a = np.arange(d)
    idx = (
        sym.uoff[s][:, None, None]
        + (first[:, None, None] + a[None, :, None]) * ns[:, None, None]
        + first[:, None, None]
        + a[None, None, :]
    )
    cov = diag[idx]
    return cov, ok_new[pos], sym
