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
   each group is eliminated as one dense frontal matrix by a blocked
   ``L D L^T`` whose pivots are decided one at a time (the rule of step 4) in
   panels of 64 and whose other work is LAPACK / BLAS-3 on the front
   (``dtrsm``, ``dsyrk``, ``dtrtri``, ``dlauum``; :mod:`crlb.linalg._blas`).
3. **Selected inversion.** The Takahashi recurrence
   ``Z = D^{-1} L^{-1} + (I - L^T) Z`` gives every entry of ``Z = F^{-1}`` on
   the pattern of ``L`` from entries further down and right, which lie in that
   pattern because the filled graph is chordal. In supernodal form, for a
   supernode ``J`` with below-diagonal rows ``R``:
   ``Z_RJ = -Z_RR L_RJ L_JJ^{-1}`` and
   ``Z_JJ = L_JJ^{-T} D_J^{-1} L_JJ^{-1} - (L_RJ L_JJ^{-1})^T Z_RJ``. Only the
   dense blocks ``Z`` on ``J u R`` are kept, and only while the supernodes
   below need them (``dsymm`` and ``dgemm`` on the front).
4. **Singular F.** The rule of :mod:`crlb.linalg._singular`: a pivot that
   may be round-off (``0 < d_j <= 100 eps kappa_j F_jj``) is certified when
   the elimination reaches it, with ``v = L^{-T} e_j`` (which depends only on
   the pivots before ``j``, all decided by then): it is zero when
   ``d_j <= 1e3 eps |v|^T |F| |v|``, else genuine and kept. A zero pivot gets a zero
   column of ``L`` and ``1 / d_j`` is replaced by ``0``; a pivot far below
   zero is zeroed too and then checked: only a certificate ``x^T F x < 0``
   (beyond round-off, for ``x = L^{-T} e_j``) makes ``F`` indefinite. Then ``G = L^{-T} D^+ L^{-1}``
   is a generalized inverse (``F G F = F``), whose blocks equal those of the
   pseudo-inverse for every identifiable agent. The null space of ``F`` is
   spanned by ``v_j = L^{-T} e_j`` for the zero pivots ``j``; a coordinate
   that some ``v_j`` moves (above ``NULL_TOL`` of its largest entry, in
   unit-diagonal coordinates), or whose ``F_kk G_kk`` exceeds ``1/rtol``, is
   not identifiable, and an agent with such a coordinate has an infinite
   bound.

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

import numpy as np
import scipy.sparse as sp
from numba import njit

from crlb.errors import InvalidParameterError

from ._kernels import single_threaded_blas
from ._multifrontal import (
    Factor,
    _null_sweep,
    _quad_form,
    _selected_inverse,
    _touched_dofs,
    factorize,
    permuted_lower,
    sweep_args,
)
from ._singular import CERT, DEFAULT_RTOL, EPS, NULL_TOL, check_rtol, identifiable
from ._symbolic import Symbolic, analyze, kernels, stopwatch

__all__ = ["NULL_TOL", "certified_nullity", "inverse_diagonal_blocks"]

#: Symmetry check: relative asymmetry allowed, to the largest ``|F_ij|``.
_SYM_TOL = 1.0e-12


def _certificate(sym: Symbolic, fac: Factor, j: int, first: np.ndarray) -> tuple[float, float]:
    """``(x^T F x, |x|^T |F| |x|)`` for ``x = L^{-T} e_j`` (permuted index ``j``)."""
    s0 = int(np.searchsorted(sym.sn_fc, j, side="right") - 1)
    loc = np.array([j - sym.sn_fc[s0]], dtype=np.int64)
    V, base = _null_sweep(s0, loc, int(first[s0]), *sweep_args(sym, fac))
    return _quad_form(np.ascontiguousarray(V[:, 0]), base, *fac.lower)


def _certified_factor(sym: Symbolic, F: sp.csr_array, fdiag: np.ndarray) -> Factor:
    """Factor ``F`` by the rule (each uncertain pivot certified when it is met), and check
    that no negative pivot proves ``F`` indefinite."""
    fac = factorize(sym, permuted_lower(sym, F), fdiag[sym.dof_order])
    _verify_negative_pivots(sym, fac, fdiag)
    return fac


def _verify_negative_pivots(sym: Symbolic, fac: Factor, fdiag: np.ndarray, most: int = 16):
    """Raise if a negative pivot proves that ``F`` is indefinite.

    A pivot ``d_j`` far below zero was set to zero during the factorization.
    In exact arithmetic ``x = L^{-T} e_j`` has ``x^T F x = d_j``; its computed
    value is a certificate: for PSD ``F`` the computed ``x^T F x`` cannot fall
    below ``-CERT eps |x|^T |F| |x|`` (round-off of a quadratic form with at
    most a few hundred terms per row), whatever round-off made ``d_j``
    negative. Checks the ``most`` most negative pivots (relative to ``F_jj``).
    """
    neg = fac.neg
    cand = np.flatnonzero(neg < 0)
    if cand.size == 0:
        return
    fd = fdiag[sym.dof_order]
    cand = cand[np.argsort(neg[cand] / fd[cand])][:most]
    first = sym.kernels._subtree_first(sym.sn_parent)
    for j in cand:
        q, scale = _certificate(sym, fac, int(j), first)
        if q < -CERT * EPS * scale:
            i = int(sym.dof_order[j])
            raise InvalidParameterError(
                f"F is not positive semidefinite: elimination pivot {neg[j]:.3e} at index {i} "
                f"(F[{i}, {i}] = {fdiag[i]:.3e}); x^T F x = {q:.3e} < 0 for x = L^-T e_{i}"
            )


def _null_space_free(sym: Symbolic, fac: Factor, fdiag_new: np.ndarray) -> np.ndarray:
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
    first = sym.kernels._subtree_first(sym.sn_parent)
    touched = _touched_dofs(generic, first, np.sqrt(fdiag_new), *sweep_args(sym, fac))
    ok[blk_of_dof[touched]] = False
    return ok


# --------------------------------------------------------------------------- #
# input checks and front end
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _asymmetry(indptr, indices, data):
    """Largest ``|F_ij - F_ji|`` of a CSR matrix with sorted, unique indices, and where.

    One pass: rows are visited in order, so the entries below the diagonal of
    row ``j`` are met, in column order, as the mirrors of the entries above
    the diagonal of the rows before; ``cursor[j]`` walks them. An entry
    without a mirror counts against an implicit zero.
    """
    n = indptr.size - 1
    cursor = indptr[:-1].copy()
    worst = 0.0
    wi = 0
    wj = 0
    for i in range(n):
        p0 = indptr[i]
        while p0 < indptr[i + 1] and indices[p0] < i:
            p0 += 1
        # entries of row i below the diagonal that no earlier row mirrored
        for q in range(cursor[i], p0):
            if abs(data[q]) > worst:
                worst, wi, wj = abs(data[q]), i, indices[q]
        for p in range(p0, indptr[i + 1]):
            j = indices[p]
            if j == i:
                continue
            # the mirror of (i, j) is the next entry below the diagonal of row j
            q = cursor[j]
            while q < indptr[j + 1] and indices[q] < i:
                if abs(data[q]) > worst:  # (j, indices[q]) has no mirror
                    worst, wi, wj = abs(data[q]), j, indices[q]
                q += 1
            if q < indptr[j + 1] and indices[q] == i:
                d = abs(data[p] - data[q])
                q += 1
            else:
                d = abs(data[p])
            if d > worst:
                worst, wi, wj = d, i, j
            cursor[j] = q
    return worst, wi, wj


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
    worst, i, j = kernels(F.shape[0])._asymmetry(F.indptr, F.indices, F.data)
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
    if b.size and (b.min() < -1 or b.max() >= n):
        k = int(np.flatnonzero((b.ravel() < -1) | (b.ravel() >= n))[0])
        raise InvalidParameterError(
            f"blocks[{k // b.shape[1]}] = {b[k // b.shape[1]].tolist()} has an index outside "
            f"[0, {n}) (F has {n} rows; -1 is padding)"
        )
    empty = np.flatnonzero((b < 0).all(axis=1))
    if empty.size:
        raise InvalidParameterError(
            f"blocks[{int(empty[0])}] holds only padding (-1): a block needs an index"
        )
    counts = np.bincount(b[b >= 0], minlength=n)
    if np.any(counts > 1):
        i = int(np.flatnonzero(counts > 1)[0])
        where = np.flatnonzero((b == i).any(axis=1)).tolist()
        raise InvalidParameterError(f"blocks: index {i} appears more than once (in blocks {where})")
    return b


def inverse_diagonal_blocks(
    F, blocks, *, rtol: float = DEFAULT_RTOL, method: str = "auto"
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
        ``-1`` is padding, for blocks narrower than ``d`` (an agent with a
        clock bias next to one without); each block needs one index.
    rtol : float, optional
        Identifiability tolerance in ``(0, 1)``: coordinate ``k`` is
        identifiable iff ``F_kk [F^{-1}]_kk <= 1/rtol`` (and no null vector of
        ``F`` moves it); the rule of :mod:`crlb.linalg._singular`, shared by
        every bound of crlb.
    method : {"auto", "sparse", "dense"}, optional
        "sparse": nested dissection + supernodal multifrontal factorization
        and selected inversion. "dense": the same elimination on the whole
        matrix as one dense front (natural order). "auto" takes "dense" for
        ``n <= 64`` (no faster beyond: both take about 1 ms there).

    Returns
    -------
    cov : ndarray, shape (n_blocks, d, d)
        ``cov[b]`` is ``F^{-1}[blocks[b]][:, blocks[b]]`` (units of squared
        position, e.g. m^2); rows and columns of padding are 0. When ``F``
        is singular it is the block of the generalized inverse
        ``G = L^{-T} D^+ L^{-1}``: equal to the pseudo-inverse's block for
        identifiable blocks, meaningless for the others.
    identifiable : ndarray of bool, shape (n_blocks,)
        False when a coordinate of the block is not identifiable (a null
        vector of ``F`` moves it, or ``F_kk G_kk > 1/rtol``): that block's
        bound is infinite.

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
    Z_kj`` needs ``Z`` only on the pattern of ``L``. A zero pivot (certified
    round-off, see step 4 of the module docstring) gets ``D^+_jj = 0`` and a
    zero column of ``L``; then ``F Z F = F`` and ``x^T Z y = x^T F^+ y`` for
    all ``x, y`` orthogonal to the null space, i.e. for the coordinates of
    every identifiable block. Cost on a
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


def _inverse_diagonal_blocks(F, blocks, *, rtol=DEFAULT_RTOL, method="auto", checked=False):
    """:func:`inverse_diagonal_blocks` also returning the symbolic analysis (timings).

    ``checked=True``: ``F`` is a dense array already validated (symmetric, finite,
    nonnegative diagonal with zero rows where it is zero) by the caller.
    """
    if method not in ("auto", "sparse", "dense"):
        raise InvalidParameterError(f"method must be 'auto', 'sparse' or 'dense', got {method!r}")
    check_rtol(rtol)
    times: dict = {}
    cpu: dict = {}
    with stopwatch(times, cpu, "check"):
        if checked:
            F = sp.csr_array(F)
            fdiag = F.diagonal()
        else:
            F, fdiag = _check_matrix(F)
        n = F.shape[0]
        b = _check_blocks(blocks, n)
    if method == "auto":
        method = "dense" if n <= 64 else "sparse"
    nb, d = b.shape
    if n == 0:
        return np.zeros((nb, d, d)), np.ones(nb, dtype=bool), None
    sym = analyze(F, b, method)
    sym.times.update(times)
    sym.cpu.update(cpu)
    with single_threaded_blas():
        with sym.phase("factor"):
            fac = _certified_factor(sym, F, fdiag)
        with sym.phase("selinv"):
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
        with sym.phase("null"):
            ok_new = _null_space_free(sym, fac, fdiag[sym.dof_order])
    # read the user blocks off the supernode diagonal blocks
    newblk = np.empty(sym.block_of_new.size, dtype=np.int64)
    newblk[sym.block_of_new] = np.arange(sym.block_of_new.size)
    pos = newblk[:nb]  # new position of each user block
    nsn = sym.sn_fc.size
    sn_of_blk = np.repeat(np.arange(nsn), np.diff(sym.sn_bstart))
    s = sn_of_blk[pos]
    first = sym.bstart[pos] - sym.sn_fc[s]  # local offset of the block in its supernode
    ns = sym.sn_ns[s]
    valid = b >= 0
    # the block's dofs are consecutive in its supernode; padding reads its first dof, then 0
    a = np.where(valid, np.cumsum(valid, axis=1) - 1, 0)
    lo = np.minimum(a[:, :, None], a[:, None, :])  # diag holds the upper triangles only
    hi = np.maximum(a[:, :, None], a[:, None, :])
    idx = (
        sym.uoff[s][:, None, None]
        + (first[:, None, None] + lo) * ns[:, None, None]
        + first[:, None, None]
        + hi
    )
    cov = diag[idx]
    ok = ok_new[pos]
    if not valid.all():
        cov[~(valid[:, :, None] & valid[:, None, :])] = 0.0
    scaled = np.diagonal(cov, axis1=1, axis2=2) * fdiag[np.where(valid, b, 0)]
    ok &= (identifiable(scaled, rtol) | ~valid).all(axis=1)
    return cov, ok, sym


def certified_nullity(F) -> int:
    """Number of zero pivots of the certified elimination of ``F``: its nullity under the rule.

    Examples
    --------
    >>> certified_nullity(np.array([[1.0, -1.0], [-1.0, 1.0]]))
    1
    """
    F, fdiag = _check_matrix(F)
    n = F.shape[0]
    if n == 0:
        return 0
    sym = analyze(F, np.arange(n)[:, None], "dense" if n <= 64 else "sparse")
    with single_threaded_blas():
        fac = _certified_factor(sym, F, fdiag)
    return int(np.count_nonzero(fac.D == 0.0))
