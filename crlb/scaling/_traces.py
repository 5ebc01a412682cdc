r"""``Tr(F^-1)`` of stacks of Fisher matrices, compiled: the exact side of the scaling laws.

:func:`trace_inverse` takes a stack (B, n, n); :func:`positions_traces`
assembles each deployment's ``F_G`` inside the compiled kernel (no stack in
memory: the fast path). Both apply the identifiability rule of
:mod:`crlb.linalg` (``inf`` when some coordinate is not identifiable, never a
number from an ill-posed problem).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb.errors import InvalidParameterError
from crlb.linalg import CERT, DEFAULT_RTOL, EPS, NOISE_C, check_rtol

from ._deployments import _check_coincident, _positions, _radius, _torus

__all__ = ["positions_traces", "trace_inverse"]

# ------------------------------------------------------------ trace of inverse


_FASTMATH = {"reassoc", "contract", "arcp"}  # vectorize the dot products; keep inf/nan semantics


_ZERO_PIVOT_TOL = CERT * EPS  # a pivot <= this times |v|^T |A| |v| is round-off (crlb.linalg)
_UNCERTAIN = NOISE_C * EPS  # a pivot <= this times kappa may be round-off: certify it


@numba.njit(cache=True, fastmath=_FASTMATH)
def _roundoff_pivot(L, A, j, d, v):  # pragma: no cover - compiled
    """Whether the pivot ``d`` of column ``j`` is round-off (the certificate of crlb.linalg).

    ``v = L~^{-T} e_j`` (``L~`` the unit lower factor, columns ``< j`` of ``L``) has
    ``v^T A v = d`` in exact arithmetic; ``d`` is zero when it is not above the round-off
    of that quadratic form, ``CERT eps |v|^T |A| |v|``. ``A`` holds the lower triangle.
    """
    v[j] = 1.0
    for i in range(j - 1, -1, -1):
        acc = 0.0
        for k in range(i + 1, j + 1):
            acc += L[k, i] * v[k]
        v[i] = -acc / L[i, i]
    scale = 0.0
    for i in range(j + 1):
        vi = abs(v[i])
        scale += abs(A[i, i]) * vi * vi
        for k in range(i):
            scale += 2.0 * abs(A[i, k]) * vi * abs(v[k])
    return d <= _ZERO_PIVOT_TOL * scale


@numba.njit(cache=True, fastmath=_FASTMATH)
def _chol_trace(L, s, X, v, w, rtol):  # pragma: no cover - compiled
    """``Tr(A^-1)`` from the lower triangle of A held in ``L`` (overwritten); inf if singular.

    Cholesky of the unit-diagonal scaling ``D^-1/2 A D^-1/2 = L L^T`` (rows two at a time),
    then ``X = L^-1`` row by row with axpy updates (no horizontal reductions), and
    ``Tr(A^-1) = sum_ij X_ij^2 / A_jj``. ``X`` is an (n, n) work buffer (it also holds the
    scaled A during the factorization, for the certificates), ``s``, ``v``, ``w`` are (n,).
    The result is inf when some coordinate is not identifiable by the rule of
    :mod:`crlb.linalg`: a zero pivot (``<= 0``, or certified round-off), or
    ``w_c = [A^-1]_cc > 1 / rtol`` in the unit-diagonal scaling.
    """
    n = L.shape[0]
    for i in range(n):
        d = L[i, i]
        if not d > 0.0:
            return np.inf
        s[i] = 1.0 / np.sqrt(d)
    for i in range(n):
        for j in range(i + 1):
            L[i, j] *= s[i] * s[j]
            X[i, j] = L[i, j]
    kappa = 0.0
    for j in range(n):
        acc = L[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 0.0:
            return np.inf
        if acc <= _UNCERTAIN * kappa and _roundoff_pivot(L, X, j, acc, v):
            return np.inf
        kappa = max(kappa, 1.0 / acc)
        piv = np.sqrt(acc)
        L[j, j] = piv
        inv = 1.0 / piv
        i = j + 1
        while i + 1 < n:
            a0, a1 = L[i, j], L[i + 1, j]
            for k in range(j):
                ljk = L[j, k]
                a0 -= L[i, k] * ljk
                a1 -= L[i + 1, k] * ljk
            L[i, j] = a0 * inv
            L[i + 1, j] = a1 * inv
            i += 2
        if i < n:
            a0 = L[i, j]
            for k in range(j):
                a0 -= L[i, k] * L[j, k]
            L[i, j] = a0 * inv
    for c in range(n):
        w[c] = 0.0
    for r in range(n):  # row r of L^-1: X[r, :r] = -(L[r, :r] X[:r, :r]) / L[r, r]
        d = 1.0 / L[r, r]
        for c in range(r):
            X[r, c] = 0.0
        for k in range(r):
            lrk = L[r, k]
            for c in range(k + 1):
                X[r, c] -= lrk * X[k, c]
        for c in range(r):
            X[r, c] *= d
            w[c] += X[r, c] * X[r, c]
        X[r, r] = d
        w[r] += d * d
    tot = 0.0
    for c in range(n):
        if w[c] * rtol > 1.0:
            return np.inf
        tot += w[c] * s[c] * s[c]
    return tot


@numba.njit(cache=True, fastmath=_FASTMATH)
def _trace_inverse_kernel(F, rtol, out):  # pragma: no cover - compiled
    B, n, _ = F.shape
    L = np.empty((n, n))
    s = np.empty(n)
    X = np.empty((n, n))
    v = np.empty(n)
    w = np.empty(n)
    for b in range(B):
        for i in range(n):
            for j in range(i + 1):
                L[i, j] = F[b, i, j]
        out[b] = _chol_trace(L, s, X, v, w, rtol)


@numba.njit(cache=True, fastmath=_FASTMATH)
def _min_image(d, box):  # pragma: no cover - compiled
    """:func:`crlb._lib.torus.min_image` of one difference, compiled into the kernel."""
    return d - box * np.round(d / box)


@numba.njit(cache=True, fastmath=_FASTMATH)
def _link(L, i, j, dx, dy, r2, N):  # pragma: no cover - compiled
    """Add a unit range link between coordinates i and j (j < 0: a known node) to L (lower)."""
    xx, xy, yy = dx * dx / r2, dx * dy / r2, dy * dy / r2
    L[i, i] += xx
    L[N + i, i] += xy
    L[N + i, N + i] += yy
    if j >= 0:  # j < i: lower-triangle entries of both agents
        L[j, j] += xx
        L[N + j, j] += xy
        L[N + j, N + j] += yy
        L[i, j] -= xx
        L[N + i, N + j] -= yy
        L[N + i, j] -= xy
        L[N + j, i] -= xy


@numba.njit(cache=True, fastmath=_FASTMATH)
def _positions_trace_kernel(P, A, R2, box, rtol, out, bad):  # pragma: no cover - compiled
    """Build each deployment's F_G (agents P, known nodes A) in a cache-sized buffer, then trace."""
    B, N, _ = P.shape
    M = A.shape[1]
    n = 2 * N
    L = np.empty((n, n))
    s = np.empty(n)
    X = np.empty((n, n))
    v = np.empty(n)
    w = np.empty(n)
    for b in range(B):
        L[:, :] = 0.0
        for i in range(N):
            for j in range(i):
                dx = P[b, i, 0] - P[b, j, 0]
                dy = P[b, i, 1] - P[b, j, 1]
                if box > 0.0:
                    dx, dy = _min_image(dx, box), _min_image(dy, box)
                r2 = dx * dx + dy * dy
                if r2 <= R2:
                    if r2 == 0.0:
                        bad[b, 0], bad[b, 1], bad[b, 2] = 1, j, i
                        continue
                    _link(L, i, j, dx, dy, r2, N)
            for a in range(M):
                dx = P[b, i, 0] - A[b, a, 0]
                dy = P[b, i, 1] - A[b, a, 1]
                if box > 0.0:
                    dx, dy = _min_image(dx, box), _min_image(dy, box)
                r2 = dx * dx + dy * dy
                if r2 <= R2:
                    if r2 == 0.0:
                        bad[b, 0], bad[b, 1], bad[b, 2] = 2, i, a
                        continue
                    _link(L, i, -1, dx, dy, r2, N)
        out[b] = np.nan if bad[b, 0] else _chol_trace(L, s, X, v, w, rtol)


def trace_inverse(F: ArrayLike, *, rtol: float = DEFAULT_RTOL) -> NDArray[np.float64]:
    r"""``Tr(F^-1)`` of each matrix of a stack (B, n, n) of symmetric PSD matrices.

    Parameters
    ----------
    F : array_like, shape (B, n, n)
        Fisher (or geometry) matrices; only the lower triangle is read.
    rtol : float
        Identifiability tolerance in ``(0, 1)``, the rule of :mod:`crlb.linalg`
        (that of :func:`crlb.position_bounds`): the trace is ``inf`` when some
        coordinate ``k`` has ``F_kk [F^{-1}]_kk > 1/rtol``, a diagonal entry
        ``<= 0``, or a zero pivot (``<= 0``, or certified round-off).

    Returns
    -------
    ndarray, shape (B,)
        ``Tr(F^-1)``; ``inf`` for a singular matrix (some parameter has an
        infinite bound).

    Notes
    -----
    With ``D = diag(F)`` and ``D^-1/2 F D^-1/2 = L L^T``,
    ``Tr(F^-1) = sum_ij (L^-1)_ij^2 / F_jj``: one Cholesky and one
    triangular inversion per matrix (``n^3/3`` multiply-adds in all, a sixth
    of the ``2 n^3`` flops of ``numpy.linalg.inv``), compiled with numba and
    looping over the stack.

    Examples
    --------
    >>> import numpy as np
    >>> trace_inverse(np.stack([np.diag([2.0, 4.0]), np.diag([1.0, 0.0])]))
    array([0.75,  inf])
    """
    A = np.ascontiguousarray(F, dtype=float)
    if A.ndim != 3 or A.shape[1] != A.shape[2]:
        raise InvalidParameterError(f"F must have shape (B, n, n), got {A.shape}")
    if not np.all(np.isfinite(A)):
        raise InvalidParameterError("F contains non-finite entries")
    out = np.empty(A.shape[0])
    if A.shape[0]:
        _trace_inverse_kernel(A, check_rtol(rtol), out)
    return out


def positions_traces(
    agents: ArrayLike,
    anchors: ArrayLike | None = None,
    radius: float = math.inf,
    *,
    torus: float | None = None,
    rtol: float = DEFAULT_RTOL,
) -> NDArray[np.float64]:
    r"""``Tr(F_G^-1)`` of each deployment straight from the positions, shape (B,).

    The same number as ``trace_inverse(geometry_matrices(agents, anchors, radius,
    torus=torus))``, but each ``F_G`` is assembled inside the compiled kernel in
    a buffer that stays in cache, so no (B, 2N, 2N) stack is formed: the fast
    path of :func:`anchor_trials` and of ``benchmarks/bench_scaling.py``.

    Parameters
    ----------
    agents : array_like, shape (B, N, 2)
        Agent positions [m].
    anchors : array_like, shape (B, M, 2), optional
        Known nodes (existing and new anchors) [m].
    radius : float
        Communication radius [m] (``inf``: every pair).
    torus : float, optional
        Side of a square torus [m].
    rtol : float
        Identifiability tolerance, as in :func:`trace_inverse`.

    Returns
    -------
    ndarray, shape (B,)
        ``inf`` where ``F_G`` is singular.

    Raises
    ------
    InvalidParameterError
        As :func:`geometry_matrices` (including two linked nodes at the same position).

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[[0.0, 0.0]]])
    >>> positions_traces(P, np.array([[[1.0, 0.0], [0.0, 2.0]]]))   # two orthogonal anchors
    array([2.])
    """
    P = _positions("agents", agents)
    B, N, _ = P.shape
    Q = np.zeros((B, 0, 2)) if anchors is None else _positions("anchors", anchors, B)
    R, L = _radius(radius), _torus(torus)
    out = np.empty(B)
    bad = np.zeros((B, 3), dtype=np.int64)
    if B:
        _positions_trace_kernel(
            np.ascontiguousarray(P),
            np.ascontiguousarray(Q),
            R * R,
            L or 0.0,
            check_rtol(rtol),
            out,
            bad,
        )
    for kind, what in ((1, "agents"), (2, "agent and anchor")):
        zero = np.zeros((B, max(N, 1), max(N, Q.shape[1], 1)), dtype=bool)
        hit = np.flatnonzero(bad[:, 0] == kind)
        zero[hit, bad[hit, 1], bad[hit, 2]] = True
        _check_coincident(zero, what)
    return out
