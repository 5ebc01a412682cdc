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

from ._blas import lauum_upper, symm_upper, syr2k_upper, syrk_upper, trsm_upper, trtri_upper
from ._kernels import _NB, _mm
from ._singular import CERT, EPS, NEG_FACTOR, NOISE_C, NULL_TOL
from ._symbolic import Symbolic

# Constant arguments of calls between kernels, typed as values: a literal (``0``,
# ``True``) makes numba compile the callee once more for each distinct constant.
_ZERO = np.int64(0)
_YES = np.bool_(True)
_NO = np.bool_(False)

#: Null-vector sweep: a supernode whose incoming values are all below this
#: fraction of the running ``max |v|`` is skipped (its values stay 0).
_PRUNE_TOL = 1.0e-3 * NULL_TOL


# --------------------------------------------------------------------------- #
# numeric factorization, selected inversion, null vectors
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _copy(dst, src):
    """``dst[:] = src`` for 1-D arrays of one length, as a loop.

    A slice assignment between arrays would compile numba's shape-mismatch
    error path (its message formatting included), about a second on a fresh
    install.
    """
    for k in range(src.size):
        dst[k] = src[k]


@njit(cache=True)
def _push(stack, top, n):
    """``stack`` with room for ``n`` more entries above ``top`` (doubled when full)."""
    if top + n <= stack.size:
        return stack
    grown = np.empty(max(2 * stack.size, top + n))
    _copy(grown[:top], stack[:top])
    return grown


@njit(cache=True)
def _assemble_front(s, sn_fc, sn_ns, sn_rptr, sn_rows, ch_ptr, ch_idx, colptr, rowidx, vals,
                    stack, cb_at, relmap):  # fmt: skip
    """Upper triangle of the frontal matrix of supernode ``s`` (lower left zero).

    Adds the entries of ``F`` in the supernode's columns and the contribution
    blocks of its children (their upper triangles, row-major in ``stack`` from
    ``cb_at[c]``: front positions increase with the global index, so upper
    stays upper). Returns ``bad = True`` if an entry falls outside the symbolic
    pattern (a bug).
    """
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
    bad = False
    for jj in range(ns):
        j = fc + jj
        for p in range(colptr[j], colptr[j + 1]):
            li = relmap[rowidx[p]]
            if li < 0:
                bad = True
                break
            A[jj, li] += vals[p]
    for q in range(ch_ptr[s], ch_ptr[s + 1]):
        c = ch_idx[q]
        cb = cb_at[c]
        crows = sn_rows[sn_rptr[c] : sn_rptr[c + 1]]
        r = crows.size
        pos = np.empty(r, dtype=np.int64)
        for a in range(r):
            pos[a] = relmap[crows[a]]
            if pos[a] < 0:
                bad = True
        if bad:
            break
        for a in range(r):
            pa = pos[a]
            row = cb + a * r
            for b in range(a, r):
                A[pa, pos[b]] += stack[row + b]
    for k in range(ns):
        relmap[fc + k] = -1
    for k in range(nr):
        relmap[rows[k]] = -1
    return A, bad


@njit(cache=True)
def _panel_ldl(A, k0, k1, fdiag, D, neg, zeroed, kappa, cert):
    """Pivot-by-pivot ``L D L^T`` of the diagonal block ``A[k0:k1, k0:k1]`` (upper), by the rule.

    Row ``j`` becomes row ``j`` of ``U = L^T`` (unit diagonal) and ``D[j]`` its
    pivot. ``kappa`` is the largest ``F_kk / d_k`` over the nonzero pivots
    eliminated so far (descendants and earlier rows of this front), and
    ``tol_j = NOISE_C eps kappa F_jj`` the round-off of pivot ``j``. A pivot
    ``d_j <= 0`` is set to 0 with its row of ``U``, and recorded in ``neg[j]``
    when below ``-NEG_FACTOR tol_j`` (suspected indefinite input, verified
    later). A positive pivot ``<= tol_j`` may be round-off: it is certified
    on the spot (the rule of :mod:`crlb.linalg._singular`): zero, recorded in
    ``zeroed[j]``, when ``d_j <= CERT eps |v|^T |F| |v|`` for ``v = L^{-T}
    e_j`` (:func:`_pivot_scale`), else kept; it does not raise ``kappa``.
    Returns the updated ``kappa``.
    """
    for j in range(k0, k1):
        for p in range(k0, j):
            w = A[p, j] * D[p]
            if w != 0.0:
                for c in range(j, k1):
                    A[j, c] -= w * A[p, c]
        dj = A[j, j]
        tol = NOISE_C * EPS * kappa * fdiag[j]
        zero = dj <= 0.0
        if dj <= 0.0:
            if dj < -NEG_FACTOR * tol:
                neg[j] = dj
        elif dj <= tol and dj <= CERT * EPS * _pivot_scale(A, j, cert):
            zeroed[j] = dj
            zero = True
        if zero:
            D[j] = 0.0
            for c in range(j + 1, k1):
                A[j, c] = 0.0
        else:
            kappa = max(kappa, fdiag[j] / dj)
            D[j] = dj
            inv = 1.0 / dj
            for c in range(j + 1, k1):
                A[j, c] *= inv
        A[j, j] = 1.0
    return kappa


@njit(cache=True)
def _eliminated_rows(A, flat, k0, k1, c1, D):
    """Rows ``k0..k1`` of ``U`` in columns ``k1..c1``, and their update of ``A[k1:c1, k1:c1]``.

    With ``U_PP`` the unit upper block just factored and ``B = A[k0:k1,
    k1:c1]``: ``V = U_PP^{-T} B`` (``dtrsm``), the trailing upper triangle
    loses ``V^T D^+ V`` (``dsyrk`` on ``D^{+1/2} V``, scaled in place) and
    ``B`` becomes ``D^+ V`` (zero rows for zero pivots).
    """
    m = A.shape[0]
    nb = c1 - k1
    trsm_upper(flat, k0 * m + k0, k1 - k0, k0 * m + k1, nb, m, _YES, _YES)
    for sweep in range(2):  # scale by D^{+1/2} before dsyrk, and again after
        if sweep == 1:
            syrk_upper(flat, k0 * m + k1, k1 - k0, nb, k1 * m + k1, m)
        for j in range(k0, k1):
            h = 1.0 / np.sqrt(D[j]) if D[j] > 0.0 else 0.0
            for c in range(k1, c1):
                A[j, c] *= h


@njit(cache=True)
def _eliminate_front(A, ns, fdiag, D, neg, zeroed, kin, cert):
    """Eliminate the first ``ns`` unknowns of the front (upper triangle) by the rule.

    A blocked right-looking ``L D L^T``: panels of ``_NB`` pivots are
    factored by :func:`_panel_ldl` (the rule needs one pivot at a time) and
    everything else is LAPACK / BLAS-3 on the front (``dtrsm``, ``dsyrk``,
    ``dtrtri``, ``dlauum``). On return, in the upper triangles: ``A11 = X D^+
    X^T`` with ``X = U11^{-1}`` (``L_JJ^{-T} D^+ L_JJ^{-1}``), ``A12 = X U12``
    (``(L_RJ L_JJ^{-1})^T``) and ``A22`` the contribution block ``A22 - U12^T
    D U12``. Returns ``(kappa, X)``, ``X`` a copy of ``U11^{-1}`` when some
    pivot is zero (the null vectors need it), else an empty array.
    """
    m = A.shape[0]
    nr = m - ns
    flat = A.reshape(m * m)
    kappa = kin
    for k0 in range(0, ns, _NB):
        k1 = min(k0 + _NB, ns)
        kappa = _panel_ldl(A, k0, k1, fdiag, D, neg, zeroed, kappa, cert)
        if k1 < ns:
            _eliminated_rows(A, flat, k0, k1, ns, D)
    if nr > 0:
        _eliminated_rows(A, flat, _ZERO, ns, m, D)
        trsm_upper(flat, _ZERO, ns, ns, nr, m, _NO, _YES)  # X U12
    trtri_upper(flat, 0, ns, m)  # X = U11^{-1}, unit diagonal kept
    X = np.empty((0, 0))
    for j in range(ns):
        if D[j] == 0.0:
            X = A[:ns, :ns].copy()  # zeros below the diagonal
            break
    for j in range(ns):  # Y = X D^{+1/2}, then Y Y^T
        h = 1.0 / np.sqrt(D[j]) if D[j] > 0.0 else 0.0
        for i in range(j + 1):
            A[i, j] *= h
    lauum_upper(flat, 0, ns, m)
    return kappa, X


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
    first,
    uoff,
    loff,
    X_all,
    Ainv_all,
    LhT_all,
):
    """Multifrontal ``L D L^T`` in postorder; fills ``Ainv_all``, ``LhT_all`` and, for the
    supernodes with a zero pivot, ``X_all`` (left as given elsewhere: only the null
    vectors of zero pivots read ``X``).

    The contribution blocks waiting for their parent live on one stack (in
    postorder the children of ``s`` are the top of it when ``s`` is assembled).
    """
    nsn = sn_fc.size
    n = fdiag.size
    D = np.zeros(n)
    neg = np.zeros(n)  # negative pivots beyond the tolerance (set to zero)
    zeroed = np.zeros(n)  # small positive pivots certified as round-off (set to zero)
    relmap = np.empty(n, dtype=np.int64)
    for i in range(n):
        relmap[i] = -1
    kappa = np.zeros(nsn)  # largest F_kk / d_k in each subtree (round-off scale)
    singular = np.zeros(nsn, dtype=np.bool_)  # fronts with a zero pivot
    cb_at = np.empty(nsn, dtype=np.int64)  # where each contribution block starts in stack
    stack = np.empty(1024)
    top = 0
    for s in range(nsn):
        fc = sn_fc[s]
        ns = sn_ns[s]
        nr = sn_rptr[s + 1] - sn_rptr[s]
        A, bad = _assemble_front(
            s, sn_fc, sn_ns, sn_rptr, sn_rows, ch_ptr, ch_idx, colptr, rowidx, vals, stack,
            cb_at, relmap,
        )  # fmt: skip
        if bad:
            return -2, s, D, neg, zeroed, singular
        if ch_ptr[s + 1] > ch_ptr[s]:  # pop the children's blocks (the first child is lowest)
            top = cb_at[ch_idx[ch_ptr[s]]]
        kin = 0.0
        for q in range(ch_ptr[s], ch_ptr[s + 1]):
            kin = max(kin, kappa[ch_idx[q]])
        cert = (s, first[s], sn_fc, sn_ns, sn_rptr, sn_rows, LhT_all, loff, colptr, rowidx, vals)
        kappa[s], X = _eliminate_front(
            A, ns, fdiag[fc : fc + ns], D[fc : fc + ns], neg[fc : fc + ns],
            zeroed[fc : fc + ns], kin, cert,
        )  # fmt: skip
        if X.size:
            singular[s] = True
            _copy(X_all[uoff[s] : uoff[s] + ns * ns], X.ravel())
        o = uoff[s]
        for i in range(ns):  # the upper triangle, row by row
            _copy(Ainv_all[o + i * ns + i : o + (i + 1) * ns], A[i, i:ns])
        if nr > 0:
            o = loff[s]
            for i in range(ns):
                _copy(LhT_all[o + i * nr : o + (i + 1) * nr], A[i, ns:])
            stack = _push(stack, top, nr * nr)
            cb_at[s] = top
            for a in range(nr):  # the upper triangle of the contribution block
                _copy(stack[top + a * nr + a : top + (a + 1) * nr], A[ns + a, ns + a :])
            top += nr * nr
    return 0, 0, D, neg, zeroed, singular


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
    """Upper triangle of the diagonal block ``G_JJ`` of every supernode ``J``, flattened
    (offsets ``uoff``, row-major; the entries below the diagonal are not written).

    Supernodes are visited from the root down. The front ``G`` on ``J u R``
    (upper triangle) is built in one ``m x m`` array: ``G_RR`` gathered from
    the parent's front, ``G_JR = -LhT G_RR`` (``dsymm``) and ``G_JJ = A_JJ^{-1}
    - LhT G_JR^T`` (``dsyr2k``: the product is symmetric). Fronts are built on
    a stack and kept there until the last child has gathered its own ``G_RR``
    (the children of ``s`` and their subtrees are visited right after ``s``):
    the front of a last child that has children of its own moves down into
    the place of its parent's.
    """
    nsn = sn_fc.size
    out = np.empty(uoff[nsn])
    front_at = np.empty(nsn, dtype=np.int64)  # where each kept front starts in stack
    stack = np.empty(1024)
    top = 0
    remaining = nchild.copy()
    for s in range(nsn - 1, -1, -1):
        ns = sn_ns[s]
        rows = sn_rows[sn_rptr[s] : sn_rptr[s + 1]]
        nr = rows.size
        m = ns + nr
        o = uoff[s]
        p = sn_parent[s]
        stack = _push(stack, top, m * m)
        G = stack[top : top + m * m].reshape((m, m))  # above the parent's front
        for i in range(ns):
            _copy(G[i, i:ns], Ainv_all[o + i * ns + i : o + (i + 1) * ns])
        if nr > 0:
            prows = sn_rows[sn_rptr[p] : sn_rptr[p + 1]]
            pos = _front_positions(rows, sn_fc[p], sn_ns[p], prows)
            mp = sn_ns[p] + prows.size
            Gp = stack[front_at[p] : front_at[p] + mp * mp].reshape((mp, mp))
            for a in range(nr):
                pa = pos[a]
                for b in range(a, nr):
                    G[ns + a, ns + b] = Gp[pa, pos[b]]
            LhT = LhT_all[loff[s] : loff[s] + ns * nr].reshape((ns, nr))
            flat = G.reshape(m * m)
            symm_upper(flat, ns * m + ns, nr, m, LhT, ns, flat, ns, m)  # G_JR = -LhT G_RR
            syr2k_upper(LhT, ns, nr, flat, ns, m, flat, 0, m)  # G_JJ -= LhT G_JR^T
        for i in range(ns):
            _copy(out[o + i * ns + i : o + (i + 1) * ns], G[i, i:ns])
        at = top
        if p >= 0:
            remaining[p] -= 1
            if remaining[p] == 0:  # the parent's front is the top of the stack: pop it
                top = front_at[p]
        if nchild[s] > 0:
            if top < at:  # ascending copy: safe for the overlap
                _copy(stack[top : top + m * m], stack[at : at + m * m])
            front_at[s] = top
            top += m * m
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
def _sweep_subtree(V, base, top, s0, first, runmax, sn_fc, sn_ns, sn_rptr, sn_rows, LhT_all, loff):
    """Carry vectors ``L^{-T} e_j`` down from supernode ``s0`` to its descendants.

    ``V`` (rows: dofs ``base..top-1``, those of supernodes ``first..s0``) holds
    their entries on ``s0``; each descendant ``s`` gets ``v_J = -LhT_s v_R``.
    A supernode whose incoming values are all below ``_PRUNE_TOL`` of the
    running ``max |v|`` is skipped (its values stay 0).
    """
    k = V.shape[1]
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
    _sweep_subtree(V, base, top, s0, first, runmax, sn_fc, sn_ns, sn_rptr, sn_rows, LhT_all, loff)
    return V, base


@njit(cache=True)
def _pivot_scale(A, j, cert):
    """``|v|^T |F| |v|`` for ``v = L^{-T} e_j``, ``j`` local to the front being eliminated.

    Called for an uncertain pivot, when the rows ``< j`` of ``U`` in the front
    (upper triangle of ``A``) and every descendant are final: ``v`` does not
    depend on pivot ``j`` or later ones. On the front, ``v_J = U_JJ^{-1} e_j``
    (back substitution, zero below ``j``); below, :func:`_sweep_subtree`.
    """
    s0, first, sn_fc, sn_ns, sn_rptr, sn_rows, LhT_all, loff, colptr, rowidx, vals = cert
    base = sn_fc[first]
    fc = sn_fc[s0]
    top = fc + sn_ns[s0]
    V = np.zeros((top - base, 1))
    x = np.zeros(j + 1)
    x[j] = 1.0
    for i in range(j - 1, -1, -1):
        t = 0.0
        for k in range(i + 1, j + 1):
            t -= A[i, k] * x[k]
        x[i] = t
    runmax = np.zeros(1)
    for i in range(j + 1):
        V[fc - base + i, 0] = x[i]
        runmax[0] = max(runmax[0], abs(x[i]))
    _sweep_subtree(V, base, top, s0, first, runmax, sn_fc, sn_ns, sn_rptr, sn_rows, LhT_all, loff)
    return _quad_form(V.reshape(V.shape[0]), base, colptr, rowidx, vals)[1]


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
        s0 = _bsearch(sn_fc, generic[i] + 1) - 1  # last s with sn_fc[s] <= generic[i]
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
    zeroed: np.ndarray  # small positive pivots certified as round-off (set to zero)
    lower: tuple  # lower triangle of the permuted F in CSC (colptr, rowidx, vals)
    singular: np.ndarray  # supernodes with a zero pivot (their X = U11^{-1} is kept)


def permuted_lower(sym: Symbolic, F: sp.csr_array) -> tuple:
    """Lower triangle of ``P F P^T`` in CSC, the input of :func:`factorize`."""
    return sym.kernels._permuted_lower_csc(
        F.indptr.astype(np.int64), F.indices.astype(np.int64), F.data, sym.dof_newpos
    )


def factorize(sym: Symbolic, lower: tuple, fdiag_new: np.ndarray) -> Factor:
    """Multifrontal ``L D L^T`` of the permuted ``F``, its pivots decided by the rule."""
    colptr, rowidx, vals = lower
    nsn = sym.sn_fc.size
    X_all = np.zeros(sym.uoff[nsn])  # calloc: pages stay unmapped where never written
    Ainv_all = np.empty(sym.uoff[nsn])
    LhT_all = np.empty(sym.loff[nsn])
    status, where, D, neg, zeroed, singular = _factorize(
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
        sym.kernels._subtree_first(sym.sn_parent),
        sym.uoff,
        sym.loff,
        X_all,
        Ainv_all,
        LhT_all,
    )
    if status == -2:  # pragma: no cover - would be a bug in the symbolic analysis
        raise RuntimeError(
            f"internal error: entry outside the symbolic pattern (supernode {where})"
        )
    return Factor(D, X_all, Ainv_all, LhT_all, neg, zeroed, lower, singular)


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
