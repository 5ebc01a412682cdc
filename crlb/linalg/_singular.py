r"""The one rule for a possibly singular Fisher matrix, and the dense blocks of its inverse.

Every bound in crlb (dense and sparse :func:`crlb.position_bounds`, the mobile
bounds, the Monte Carlo traces of :mod:`crlb.scaling`, the placement of
:mod:`crlb.design`) decides what is localizable by this rule.

Identifiability (``rtol``)
    Scale ``F`` to unit diagonal, ``A = D^{-1/2} F D^{-1/2}`` with
    ``D = diag(F)``. Coordinate ``k`` is *identifiable* iff

    .. math:: [A^{-1}]_{kk} = F_{kk}\,[F^{-1}]_{kk} \le 1 / \mathrm{rtol},

    i.e. iff its information once all the other coordinates are eliminated,
    ``1 / [F^{-1}]_kk``, is at least ``rtol`` times its own diagonal ``F_kk``
    (the information it would have with every other coordinate known). An
    agent is localizable iff all its coordinates are. ``rtol`` lies in
    ``(0, 1)``, default ``1e-10``: the bound of a coordinate that passes is at
    most ``1/rtol`` times the bound it would have alone. The rule is
    unchanged by the units (``F -> c F``) and by any rescaling of single
    coordinates, and it does not depend on the elimination order.

Singular F
    Where ``F`` is singular, ``[F^{-1}]_kk = inf`` for every coordinate that a
    null vector of ``F`` moves; for the other coordinates the value is that
    of the pseudo-inverse (``e_k`` lies in the range of ``F``), and the rule
    above applies to it. The null space is found during the elimination
    ``F = L D L^T``: a pivot ``d_j`` is zero when it is not above its own
    round-off, ``d_j <= CERT eps |v|^T |F| |v|`` for ``v = L^{-T} e_j`` (the
    computed pivot is the quadratic form ``v^T F v``; :data:`CERT` = 1e3),
    and ``v`` is then a null vector, which makes every coordinate ``k`` with
    ``|v_k| sqrt(F_kk) > NULL_TOL max_i |v_i| sqrt(F_ii)`` not identifiable.
    Only pivots that can be round-off are tested, those at most
    ``NOISE_C eps kappa_j F_jj`` (``kappa_j`` the largest ``F_kk / d_k``
    eliminated before ``j``: the pivot's round-off is about ``eps kappa_j
    F_jj``); a pivot ``<= 0`` is zero, and one far below zero is checked for
    indefiniteness by the same certificate with the opposite sign.

Where it is implemented
    :func:`dense_inverse_blocks` (a Cholesky fast path that takes no pivot the rule
    could call zero, else the elimination of :mod:`crlb.linalg` on one dense
    front), :func:`crlb.linalg.inverse_diagonal_blocks` (sparse, nested
    dissection), :func:`crlb.linalg.marginal_covariances` (batched Cholesky
    with the same fast-path test), :func:`crlb.scaling.trace_inverse`
    (compiled, the same test, falling back on :func:`dense_inverse_blocks`) and
    :func:`crlb.design.greedy_placement`.

Examples
--------
Two coordinates, the second barely coupled: ``F_22 [F^{-1}]_22 = 1/(1 - c^2)``.

>>> import numpy as np
>>> F = np.array([[1.0, 0.999999], [0.999999, 1.0]])
>>> cov, ok = dense_inverse_blocks(F, np.array([[0], [1]]), rtol=1e-10)
>>> ok.tolist()
[True, True]
>>> cov, ok = dense_inverse_blocks(F, np.array([[0], [1]]), rtol=1e-5)  # 1 / (1 - c^2) = 5e5 > 1e5
>>> ok.tolist()
[False, False]
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from crlb._lib.validate import fraction
from crlb.errors import InvalidParameterError

__all__ = [
    "CERT",
    "DEFAULT_RTOL",
    "NOISE_C",
    "NULL_TOL",
    "check_rtol",
    "dense_inverse",
    "dense_inverse_blocks",
    "identifiable",
    "nullity",
    "uncertain_pivots",
]

#: Default identifiability tolerance (see the module docstring).
DEFAULT_RTOL = 1.0e-10

#: Relative size (to ``max_i |v_i| sqrt(F_ii)``) above which an entry of a null
#: vector ``v``, in unit-diagonal coordinates, makes its coordinate not
#: identifiable. Entries that vanish in exact arithmetic come out at round-off
#: level (at most 2e-12 of the largest observed on the benchmark networks,
#: N = 4e3 to 1e5); the smallest genuine entry observed is 2e-4.
NULL_TOL = 1.0e-8

#: Machine epsilon of float64.
EPS = float(np.finfo(float).eps)

#: A pivot ``d_j <= NOISE_C eps kappa_j F_jj`` may be round-off and is certified
#: (eliminating a set ``S`` perturbs ``d_j`` by about ``eps kappa(A_SS) F_jj``,
#: and ``kappa(A_SS) >= max_k F_kk / d_k`` over the pivots of ``S``).
NOISE_C = 100.0

#: Certificate constant: a pivot ``d_j <= CERT eps |v|^T |F| |v|`` is round-off
#: (zero); ``x^T F x < -CERT eps |x|^T |F| |x|`` proves ``F`` indefinite.
CERT = 1.0e3

#: A pivot below ``-NEG_FACTOR NOISE_C eps kappa_j F_jj`` is checked for indefiniteness.
NEG_FACTOR = 10.0

#: Symmetry of a dense input, relative to ``max |F_ij|``.
_SYM_TOL_DENSE = 1.0e-10


def check_rtol(rtol: float) -> float:
    """``rtol`` as a float in ``(0, 1)``, else :class:`~crlb.errors.InvalidParameterError`.

    Examples
    --------
    >>> check_rtol(1e-10)
    1e-10
    """
    return fraction("rtol", rtol, interval="(0, 1)")


def identifiable(scaled_variance: NDArray[np.float64], rtol: float) -> NDArray[np.bool_]:
    """The rule itself: ``F_kk [F^{-1}]_kk <= 1 / rtol`` (``scaled_variance`` is the left side).

    Examples
    --------
    >>> identifiable(np.array([1.0, 5e9, 2e10, np.inf]), 1e-10).tolist()
    [True, True, False, False]
    """
    return np.asarray(scaled_variance) * rtol <= 1.0


def uncertain_pivots(pivots: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Unit-diagonal pivots (natural order, last axis) that the rule must certify.

    ``pivots[..., j]`` is ``d_j / F_jj``; a pivot is uncertain when it is
    ``<= 0`` or ``<= NOISE_C eps kappa_j`` with ``kappa_j`` the largest
    ``1 / pivots[..., k]``, ``k < j`` (0 for the first). A factorization
    without uncertain pivots is that of a positive definite matrix whose
    identifiability needs only :func:`identifiable`.

    Examples
    --------
    >>> uncertain_pivots(np.array([1e-9, 1e-12, 0.5])).tolist()
    [False, True, False]
    """
    p = np.asarray(pivots, dtype=float)
    with np.errstate(divide="ignore"):
        inv = np.where(p > 0, 1.0 / np.where(p > 0, p, 1.0), np.inf)
    kappa = np.maximum.accumulate(inv, axis=-1)
    prev = np.concatenate([np.zeros((*p.shape[:-1], 1)), kappa[..., :-1]], axis=-1)
    return (p <= 0) | (p <= NOISE_C * EPS * prev)


def _check_dense(F: NDArray[np.float64]) -> None:
    if not np.all(np.isfinite(F)):
        raise InvalidParameterError("F contains non-finite entries")
    scale = np.max(np.abs(F)) if F.size else 0.0
    with np.errstate(over="ignore"):  # |F_ij - F_ji| beyond the float range: inf, not symmetric
        asym = np.max(np.abs(F - F.T), initial=0.0)
    if asym > _SYM_TOL_DENSE * max(scale, np.finfo(float).tiny):
        raise InvalidParameterError("F is not symmetric")
    diag = np.diag(F)
    if np.any(diag < 0):
        raise InvalidParameterError(
            f"F is not positive semidefinite: F[{int(np.argmin(diag))}] < 0"
        )
    empty = np.flatnonzero(diag == 0)
    if empty.size and np.any(F[empty] != 0):
        i = int(empty[np.flatnonzero(np.any(F[empty] != 0, axis=1))[0]])
        j = int(np.flatnonzero(F[i])[0])
        raise InvalidParameterError(
            f"F is not positive semidefinite: F[{i}, {i}] = 0 but F[{i}, {j}] = {F[i, j]:.3e} != 0"
        )


def dense_inverse_blocks(
    F: NDArray[np.float64], blocks: NDArray[np.intp], rtol: float = DEFAULT_RTOL
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Diagonal blocks of ``F^{-1}`` of a dense symmetric PSD ``F``, and which are identifiable.

    Parameters
    ----------
    F : ndarray, shape (n, n)
        Symmetric positive semidefinite (a Fisher matrix) [1/m^2].
    blocks : int array, shape (n_blocks, d)
        The indices of each block (an agent's coordinates).
    rtol : float
        The identifiability tolerance of the module docstring, in ``(0, 1)``.

    Returns
    -------
    cov : ndarray, shape (n_blocks, d, d)
        ``F^{-1}[blocks[b]][:, blocks[b]]`` [m^2]; for a singular ``F`` the
        block of a generalized inverse (equal to the pseudo-inverse's for the
        identifiable blocks, meaningless for the others).
    identifiable : ndarray of bool, shape (n_blocks,)
        Every coordinate of the block is identifiable.

    Raises
    ------
    InvalidParameterError
        ``F`` is not finite, not symmetric (``1e-10`` of ``max|F|``) or not
        positive semidefinite.

    Examples
    --------
    >>> cov, ok = dense_inverse_blocks(np.diag([4.0, 0.0]), np.array([[0], [1]]))
    >>> float(cov[0, 0, 0]), ok.tolist()
    (0.25, [True, False])
    """
    _check_dense(F)
    check_rtol(rtol)
    if blocks.shape[0] == 0:
        return np.zeros((0,) + blocks.shape[1:] * 2), np.ones(0, dtype=bool)
    fac = _unit_cholesky(F)
    if fac is not None:
        L, s = fac
        Linv, info = la.lapack.dtrtri(L, lower=1)
        if info == 0:
            W = Linv[:, blocks]  # A^{-1} = Linv^T Linv: only the blocks' columns
            cov = np.einsum("ika,ikb->kab", W, W)
            ok = identifiable(np.diagonal(cov, axis1=1, axis2=2), rtol).all(axis=1)
            ss = s[blocks]
            return cov / ss[:, :, None] / ss[:, None, :], ok
    from ._selinv import _inverse_diagonal_blocks  # numba: only for the singular case

    cov, ok, _ = _inverse_diagonal_blocks(
        0.5 * (F + F.T), blocks, rtol=rtol, method="dense", checked=True
    )
    return cov, ok


def _unit_cholesky(F: NDArray[np.float64]):
    """``(L, s)`` with ``F / s s^T = L L^T`` when no pivot is uncertain, else None."""
    diag = np.diag(F)
    if not np.all(diag > 0):
        return None
    s = np.sqrt(diag)
    try:
        L = la.cholesky(F / s[:, None] / s[None, :], lower=True, check_finite=False)
    except la.LinAlgError:
        return None
    return None if uncertain_pivots(np.diag(L) ** 2).any() else (L, s)


def dense_inverse(F: NDArray[np.float64], rtol: float = DEFAULT_RTOL) -> NDArray[np.float64] | None:
    """``F^{-1}`` of a dense symmetric PSD ``F``, or None when some coordinate is not identifiable.

    For callers that need the whole inverse (the Woodbury scores of
    :func:`crlb.design.greedy_placement`); never a regularized inverse.

    Raises
    ------
    InvalidParameterError
        As :func:`dense_inverse_blocks`.

    Examples
    --------
    >>> dense_inverse(np.diag([4.0, 2.0]))
    array([[0.25, 0.  ],
           [0.  , 0.5 ]])
    >>> dense_inverse(np.array([[1.0, -1.0], [-1.0, 1.0]])) is None
    True
    """
    _check_dense(F)
    check_rtol(rtol)
    n = F.shape[0]
    fac = _unit_cholesky(F)
    if fac is None:
        _, ok = dense_inverse_blocks(F, np.arange(n)[:, None], rtol)
        if not ok.all():
            return None
        d = np.sqrt(np.diag(F))  # certified: every pivot is genuine, so Cholesky succeeds
        fac = la.cholesky(F / d[:, None] / d[None, :], lower=True, check_finite=False), d
    L, s = fac
    Linv, _ = la.lapack.dtrtri(L, lower=1)
    C = Linv.T @ Linv
    if not identifiable(np.diag(C), rtol).all():
        return None
    return C / s[:, None] / s[None, :]


def nullity(F) -> int:
    """Dimension of the null space of a symmetric PSD ``F`` (dense or sparse) under the rule.

    The number of zero pivots of the certified elimination (module docstring):
    0 when a Cholesky factorization has no pivot that may be round-off.

    Examples
    --------
    >>> nullity(np.array([[1.0, -1.0], [-1.0, 1.0]])), nullity(np.eye(2))
    (1, 0)
    """
    import scipy.sparse as sp

    if not sp.issparse(F):
        F = np.asarray(F, dtype=float)
        _check_dense(F)
        if F.shape[0] == 0 or _unit_cholesky(F) is not None:
            return 0
        F = 0.5 * (F + F.T)
    from ._selinv import certified_nullity

    return certified_nullity(F)
