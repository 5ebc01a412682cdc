"""Numeric phase of the selected inversion: multifrontal LDL^T, Takahashi sweep, null vectors.

The kernels take the supernodal structure of :mod:`._symbolic` as flat arrays
(offsets ``uoff`` into the diagonal blocks, ``loff`` into the below-diagonal
parts) so that numba compiles them once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit
from numba.typed import List

from ._kernels import _mm, _mm_nt, _partial_ldl, _schur, _unit_upper_inverse
from ._singular import NULL_TOL
from ._symbolic import Symbolic, _permuted_lower_csc

#: Null-vector sweep: a supernode whose incoming values are all below this
#: fraction of the running ``max |v|`` is skipped (its values stay 0).
_PRUNE_TOL = 1.0e-3 * NULL_TOL


# --------------------------------------------------------------------------- #
# numeric factorization, selected inversion, null vectors
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _factorize(
    sn_fc,
    sn_ns,
    sn_rptr,
    sn_rows,
    ch_ptr,
    ch_idx,
    colptr,
    rowidx,
    vals,
    fdiag,
    trusted,
    uoff,
    loff,
):
    nsn = sn_fc.size
    n = fdiag.size
    D = np.zeros(n)
    neg = np.zeros(n)  # negative pivots beyond the tolerance (set to zero)
    uncertain = np.zeros(n)  # small positive pivots (set to zero provisionally), to certify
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
                    return -2, s, D, neg, uncertain, X_all, Ainv_all, LhT_all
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
                    return -2, s, D, neg, uncertain, X_all, Ainv_all, LhT_all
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
        kappa[s] = _partial_ldl(
            A, ns, fdiag[fc : fc + ns], trusted[fc : fc + ns], Dl, neg[fc : fc + ns],
            uncertain[fc : fc + ns], kin,
        )  # fmt: skip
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
    return 0, 0, D, neg, uncertain, X_all, Ainv_all, LhT_all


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
def _touched_dofs(
    generic, first, scale, sn_fc, sn_ns, sn_rptr, sn_rows, X_all, LhT_all, uoff, loff
):
    """Dofs where a null vector ``L^{-T} e_j`` (``j`` in ``generic``, sorted) exceeds
    ``NULL_TOL`` of its largest entry, both in unit-diagonal coordinates (entry
    ``r`` times ``scale[r] = sqrt(F_rr)``). Zero pivots of one supernode are
    swept together, at most 32 at a time."""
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
        for r in range(V.shape[0]):
            for q in range(k):
                V[r, q] *= scale[base + r]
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


@dataclass
class Factor:
    """The numeric factor ``F = L D L^T`` (permuted), with what the certificates need."""

    D: np.ndarray
    X_all: np.ndarray
    Ainv_all: np.ndarray
    LhT_all: np.ndarray
    neg: np.ndarray  # negative pivots far below zero (set to zero), to check for indefiniteness
    uncertain: np.ndarray  # small positive pivots, set to zero provisionally, to certify
    lower: tuple  # lower triangle of the permuted F in CSC (colptr, rowidx, vals)


def permuted_lower(sym: Symbolic, F: sp.csr_array) -> tuple:
    """Lower triangle of ``P F P^T`` in CSC, the input of :func:`factorize`."""
    return _permuted_lower_csc(
        F.indptr.astype(np.int64), F.indices.astype(np.int64), F.data, sym.dof_newpos
    )


def factorize(sym: Symbolic, lower: tuple, fdiag_new: np.ndarray, trusted: np.ndarray) -> Factor:
    """Multifrontal ``L D L^T`` of the permuted ``F``; pivots ``trusted[j]`` are certified
    genuine (kept however small)."""
    colptr, rowidx, vals = lower
    status, where, D, neg, uncertain, X_all, Ainv_all, LhT_all = _factorize(
        sym.sn_fc,
        sym.sn_ns,
        sym.sn_rptr,
        sym.sn_rows,
        sym.ch_ptr,
        sym.ch_idx,
        colptr,
        rowidx,
        vals,
        fdiag_new,
        trusted,
        sym.uoff,
        sym.loff,
    )
    if status == -2:  # pragma: no cover - would be a bug in the symbolic analysis
        raise RuntimeError(
            f"internal error: entry outside the symbolic pattern (supernode {where})"
        )
    return Factor(D, X_all, Ainv_all, LhT_all, neg, uncertain, lower)


def sweep_args(sym: Symbolic, fac: Factor) -> tuple:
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
