r"""Information recursions on a block-tridiagonal Fisher matrix (the mobile CRLB's linear algebra).

The Fisher matrix of ``T`` time steps of ``n`` unknowns each, observed at every
step and linked from one step to the next by a random-walk measurement, is
block tridiagonal:

.. math::

    F = \operatorname{blockdiag}(G_1, \dots, G_T)
        + \sum_{t=1}^{T-1} \begin{bmatrix} Q_t & -Q_t \\ -Q_t & Q_t \end{bmatrix}_{(t, t+1)},

where ``G_t`` (``n x n``, positive semidefinite, possibly singular) is the
information of the measurements taken at step ``t`` and ``Q_t`` (positive
definite, e.g. ``I / sigma^2`` for the INS link of paper Section V) is the
information of the link between steps ``t`` and ``t + 1``. This module never
forms the ``(nT x nT)`` matrix; everything is ``O(T n^3)`` time and
``O(T n^2)`` memory.

Passing information through a link
    Information ``M`` on one end of a link with information ``Q`` becomes, on
    the other end (eliminate the first end, a Schur complement),

    .. math:: Q - Q (M + Q)^{-1} Q = Q (M + Q)^{-1} M,

    which needs only the Cholesky factor of ``M + Q``: positive definite even
    when ``M`` is singular, so no singular matrix is ever inverted. The right
    form has no cancellation: a null vector ``v`` of ``M`` gives exactly
    ``Q (M + Q)^{-1} M v = 0`` up to the rounding of ``M`` itself.

Filtering (:func:`filtered_information`)
    ``Y_1 = G_1`` and ``Y_t = G_t + Q_{t-1} (Y_{t-1} + Q_{t-1})^{-1} Y_{t-1}``:
    the information about the state at step ``t`` from the data up to ``t``.
    ``Y_t^{-1}`` is the diagonal block ``t`` of the inverse of ``F`` restricted
    to steps ``1..t`` and data up to ``t`` (the paper's "causal" CRLB).

Smoothing (:func:`smoothed_information`)
    With the backward messages ``Z_T = 0``,
    ``Z_t = Q_t (M_{t+1} + Q_t)^{-1} M_{t+1}``, ``M_{t+1} = G_{t+1} + Z_{t+1}``
    (the information about step ``t`` from the data after ``t``), the Schur
    complement of ``F`` onto block ``t`` is ``J_t = Y_t + Z_t`` and
    ``J_t^{-1} = [F^{-1}]_{tt}`` (the "full" CRLB). Eliminating the past and the
    future of ``t`` are two Schur complements with positive definite pivots, so
    ``J_t`` is exact even when ``F`` is singular: a coordinate is identifiable
    from ``F`` exactly when it is from ``J_t``.

Marginal covariances (:func:`marginal_covariances`)
    The ``d x d`` agent blocks of ``Y_t^{-1}`` (or ``J_t^{-1}``), batched over
    ``t``, with ``inf`` for agents that are not identifiable.

Examples
--------
One scalar state observed at step 1 only (information 1), then carried by two
random-walk links of information 1 each: the variance grows by 1 per step when
filtering, and the smoother sees the same data, so both agree at the last step.

>>> import numpy as np
>>> G = np.zeros((3, 1, 1)); G[0] = 1.0
>>> Y = filtered_information(G, 1.0)
>>> 1 / Y[:, 0, 0]
array([1., 2., 3.])
>>> J = smoothed_information(G, 1.0)
>>> 1 / J[:, 0, 0]
array([1., 2., 3.])
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import lapack

from crlb.errors import InvalidParameterError

from ._singular import (
    CERT,
    DEFAULT_RTOL,
    EPS,
    check_rtol,
    dense_inverse_blocks,
    identifiable,
    uncertain_pivots,
)

__all__ = [
    "as_coupling",
    "as_information_blocks",
    "block_tridiagonal_matrix",
    "check_psd_blocks",
    "filtered_information",
    "marginal_covariances",
    "smoothed_information",
]

# Bytes per chunk of steps of the batched Cholesky in marginal_covariances and
# check_psd_blocks: 256 blocks of 64 x 64 doubles, one block of 1024 x 1024;
# small next to the (T, n, n) stacks.
_CHUNK_BYTES = 8 << 20


def _chunk(n: int) -> int:
    """Steps per chunk for blocks of ``n x n``."""
    return max(1, _CHUNK_BYTES // (8 * n * n))


#: From this block size on the dense steps call LAPACK one block at a time
#: (dpotrs for the link, dpotrf for the Cholesky factors): at n = 2000 they are
#: 1.4-4x faster than the small-block route (products and numpy's batched
#: Cholesky), below it the call overhead loses.
_LARGE = 256


def _real_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """``value`` as a float array of real numbers: no strings, bools or complex numbers."""
    try:
        A = np.asarray(value)
        if A.dtype.kind == "O":
            A = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        A = np.asarray("")  # refused just below
    if A.dtype.kind not in "iuf":
        raise InvalidParameterError(
            f"{name} must be real numbers [1/m^2], got {value!r:.80}", param=name
        )
    return A.astype(float)


def as_information_blocks(blocks: ArrayLike, name: str = "blocks") -> NDArray[np.float64]:
    """``blocks`` as a float array of shape (T, n, n) with finite entries.

    Parameters
    ----------
    blocks : array_like, shape (T, n, n)
        A stack of per-step information matrices [1/m^2].
    name : str
        What an error message calls it.

    Returns
    -------
    ndarray, shape (T, n, n)

    Raises
    ------
    InvalidParameterError
        Not of shape (T, n, n) with T, n >= 1, or a non-finite entry (naming
        the step).

    Examples
    --------
    >>> as_information_blocks([[[1.0]]]).shape
    (1, 1, 1)
    """
    G = _real_array(name, blocks)
    if G.ndim != 3 or G.shape[1] != G.shape[2] or G.shape[0] < 1 or G.shape[1] < 1:
        raise InvalidParameterError(
            f"{name} must have shape (T, n, n) with T, n >= 1, got {np.shape(blocks)}"
        )
    if not np.all(np.isfinite(G)):
        t = int(np.flatnonzero(~np.all(np.isfinite(G), axis=(1, 2)))[0])
        raise InvalidParameterError(f"{name}[{t}] (step t = {t + 1}) has non-finite entries")
    return G


def as_coupling(coupling: ArrayLike, T: int, n: int) -> NDArray[np.float64]:
    """Link informations as per-link scalars (T-1,) or blocks (T-1, n, n).

    Parameters
    ----------
    coupling : float, array (T-1,) or array (T-1, n, n)
        Information of the link between consecutive steps [1/m^2]; a scalar
        is the same for every link.
    T, n : int
        Number of steps and unknowns per step.

    Returns
    -------
    ndarray, shape (T-1,) or (T-1, n, n)

    Raises
    ------
    InvalidParameterError
        Wrong shape, a negative or non-finite scalar, or a block that is not
        symmetric positive definite (naming the link).

    Examples
    --------
    >>> as_coupling(2.0, 3, 1)
    array([2., 2.])
    """
    Q = _real_array("coupling", coupling)
    if Q.ndim == 0:
        Q = np.full(T - 1, float(Q))
    if Q.shape == (T - 1,):
        bad = np.flatnonzero(~(np.isfinite(Q) & (Q >= 0)))
        if bad.size:
            i = int(bad[0])
            raise InvalidParameterError(
                f"coupling[{i}] (link between steps t = {i + 1} and {i + 2}) must be a finite "
                f"information >= 0 [1/m^2], got {Q[i]!r}"
            )
        return Q
    if Q.shape == (T - 1, n, n):
        if not np.all(np.isfinite(Q)):
            raise InvalidParameterError("coupling blocks have non-finite entries")
        for i in range(T - 1):
            asym = np.max(np.abs(Q[i] - Q[i].T))
            if asym > 1e-12 * np.max(np.abs(Q[i])):  # rounding level of a symmetric assembly
                raise InvalidParameterError(
                    f"coupling[{i}] is not symmetric (max |Q - Q^T| = {asym:.3g})"
                )
            _, info = lapack.dpotrf(Q[i], lower=1)
            if info != 0:
                raise InvalidParameterError(
                    f"coupling[{i}] (link between steps t = {i + 1} and {i + 2}) must be "
                    "positive definite"
                )
        return Q
    raise InvalidParameterError(
        f"coupling must be a scalar, an array of shape (T-1,) = ({T - 1},) or blocks of shape "
        f"(T-1, n, n) = ({T - 1}, {n}, {n}); got shape {Q.shape}"
    )


def _through_link(M: NDArray[np.float64], Q, step: int) -> NDArray[np.float64]:
    """``Q (M + Q)^{-1} M``: information ``M`` carried through a link of information ``Q``.

    ``Q`` is a scalar (``Q I``) or an ``n x n`` block. Only the Cholesky
    factor of ``M + Q`` (positive definite) is computed; how it is applied
    depends on the size (:func:`_solve_small`, :func:`_solve_large`). Its
    error is about ``eps max|M|``, which a scalar ``Q`` far below ``max|M|``
    (an INS a million times weaker than the ranging) does not dominate: the
    round-off of a singular ``M`` would pass through the link as information,
    or break the factorization. There (``Q < WEAK_LINK max M_ii``) the
    eigenvalues ``lambda`` of ``M`` give it, ``Q lambda / (lambda + Q)``, with
    an error relative to ``Q``, and those at round-off level (``<= CERT eps
    lambda_max``, as the rule of :mod:`crlb.linalg` reads pivots) taken as the
    zeros they stand for.
    """
    scalar = np.ndim(Q) == 0
    if scalar and Q == 0.0:
        return np.zeros_like(M)
    if scalar and Q < WEAK_LINK * float(np.max(np.diag(M), initial=0.0)):
        return _through_scalar_link(M, float(Q), step)
    if scalar:
        C = M.copy()
        C.flat[:: M.shape[0] + 1] += Q
    else:
        C = M + Q
    c, info = lapack.dpotrf(C, lower=1, clean=1, overwrite_a=1)
    if info == 0:
        solve = _solve_large if M.shape[0] >= _LARGE else _solve_small
        X, info = solve(c, M)  # (M + Q)^{-1} M
    if info != 0 and scalar:
        return _through_scalar_link(M, float(Q), step)
    if info != 0:
        raise InvalidParameterError(
            f"the information at step t = {step} is not positive semidefinite "
            "(Cholesky of information + link information failed)"
        )
    P = Q * X if scalar else Q @ X
    return 0.5 * (P + P.T)


def _solve_small(c: NDArray[np.float64], M: NDArray[np.float64]):
    """``(c c^T)^{-1} M`` by the inverse of ``c`` and two products, and LAPACK's ``info``.

    For the block sizes of the road scenarios (n ~ 64) this is several times
    faster than LAPACK's triangular solves (call overhead dominates there).
    """
    Linv, info = lapack.dtrtri(c, lower=1, overwrite_c=1)
    return Linv.T @ (Linv @ M), info


def _solve_large(c: NDArray[np.float64], M: NDArray[np.float64]):
    """``(c c^T)^{-1} M`` by LAPACK's ``dpotrs`` (two triangular solves), and ``info``.

    ``2 n^3`` flops against the ``13 n^3 / 3`` of :func:`_solve_small`, all
    in scipy's LAPACK (whose thread count the caller controls).
    """
    return lapack.dpotrs(c, M, lower=1)


#: Below ``WEAK_LINK max M_ii`` a scalar link goes through the eigenvalues of ``M``.
WEAK_LINK = 1e-6


def information_eigh(M: NDArray[np.float64], step: int):
    """The eigenpairs of an information matrix's observed part, round-off zeros made exact.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        A symmetric positive semidefinite information matrix.
    step : int
        The time step, named in the error.

    Returns
    -------
    seen : ndarray of int
        The rows with a positive diagonal (the others carry no information and
        stay exactly zero).
    lam, V : ndarray
        Eigenvalues and eigenvectors of ``M[seen, seen]``, eigenvalues at
        round-off level (``<= CERT eps lambda_max``) set to 0.

    Raises
    ------
    InvalidParameterError
        ``M`` has a negative diagonal entry or an eigenvalue below
        ``-1e-10 max diag`` (the test of :func:`check_psd_blocks`).

    Examples
    --------
    >>> seen, lam, V = information_eigh(np.diag([2.0, 0.0, 1e-30]), step=1)
    >>> seen.tolist(), lam.tolist()
    ([0, 2], [0.0, 2.0])
    """
    diag = np.diag(M)
    if np.any(diag < 0):
        k = int(np.argmin(diag))
        raise InvalidParameterError(
            f"the information at step t = {step} is not positive semidefinite "
            f"(diagonal entry {k} is {diag[k]:.3g})"
        )
    seen = np.flatnonzero(diag > 0)  # a zero row stays exactly zero (no information)
    if seen.size == 0:
        return seen, np.zeros(0), np.zeros((0, 0))
    S = M[np.ix_(seen, seen)]
    lam, V = np.linalg.eigh(0.5 * (S + S.T))
    if lam[0] < -1e-10 * float(np.max(np.diag(S))):  # the test of check_psd_blocks
        raise InvalidParameterError(
            f"the information at step t = {step} is not positive semidefinite "
            f"(eigenvalue {lam[0]:.3g})"
        )
    lam = np.where(lam > CERT * EPS * lam[-1], lam, 0.0)  # round-off of a zero: no information
    return seen, lam, V


def _through_scalar_link(M: NDArray[np.float64], q: float, step: int) -> NDArray[np.float64]:
    """``q (M + q I)^{-1} M`` by the eigenvalues of ``M`` (see :func:`_through_link`)."""
    P = np.zeros_like(M)
    seen, lam, V = information_eigh(M, step)
    if seen.size == 0:
        return P
    with np.errstate(under="ignore"):
        Ps = (V * (q * lam / (lam + q))) @ V.T
    Ps = 0.5 * (Ps + Ps.T)
    empty = np.diag(Ps) <= 0  # underflowed to 0: its row must be 0 too (PSD)
    Ps[empty, :] = 0.0
    Ps[:, empty] = 0.0
    P[np.ix_(seen, seen)] = Ps
    return P


def _link(Q: NDArray[np.float64], i: int):
    return float(Q[i]) if Q.ndim == 1 else Q[i]


def filtered_information(blocks: ArrayLike, coupling: ArrayLike) -> NDArray[np.float64]:
    r"""Information about each step's state from the data up to that step (forward recursion).

    Parameters
    ----------
    blocks : array_like, shape (T, n, n)
        ``G_t``: information of the measurements at step ``t`` (symmetric
        positive semidefinite, may be singular) [1/m^2].
    coupling : float, array of shape (T-1,), or array of shape (T-1, n, n)
        ``Q_t``: information of the random-walk link between steps ``t`` and
        ``t + 1`` [1/m^2]; a scalar ``q`` means ``q I`` (``q = 0`` cuts the
        link). Blocks must be positive definite.

    Returns
    -------
    ndarray, shape (T, n, n)
        ``Y_t = G_t + Q_{t-1} (Y_{t-1} + Q_{t-1})^{-1} Y_{t-1}``, ``Y_1 = G_1``.

    Raises
    ------
    InvalidParameterError
        Wrong shapes, non-finite entries, a negative link information, or
        information that is not positive semidefinite.

    Notes
    -----
    ``Y_t^{-1}`` equals the last diagonal block of the inverse of the Fisher
    matrix of steps ``1..t`` built from the measurements up to ``t`` (the
    paper's causal CRLB, Section VI). Cost: one ``n x n`` Cholesky factor,
    one triangular inverse and three products per step.
    """
    G = as_information_blocks(blocks)
    return _forward(G, as_coupling(coupling, G.shape[0], G.shape[1]))


def _forward(G: NDArray[np.float64], Q: NDArray[np.float64]) -> NDArray[np.float64]:
    Y = np.empty_like(G)
    Y[0] = G[0]
    for t in range(1, G.shape[0]):
        Y[t] = G[t] + _through_link(Y[t - 1], _link(Q, t - 1), t)
    return Y


def smoothed_information(
    blocks: ArrayLike,
    coupling: ArrayLike,
    filtered: NDArray[np.float64] | None = None,
    *,
    overwrite_filtered: bool = False,
) -> NDArray[np.float64]:
    r"""Information about each step's state from all the data (forward-backward recursion).

    Parameters
    ----------
    blocks, coupling
        As in :func:`filtered_information`.
    filtered : ndarray, shape (T, n, n), optional
        The output of :func:`filtered_information` for the same input, if
        already computed.
    overwrite_filtered : bool
        Write the result into ``filtered`` (saves one ``(T, n, n)`` array).

    Returns
    -------
    ndarray, shape (T, n, n)
        ``J_t = Y_t + Z_t``, the Schur complement of ``F`` onto block ``t``:
        ``J_t^{-1} = [F^{-1}]_{tt}``.

    Notes
    -----
    The backward message ``Z_t`` (information about step ``t`` from the data
    after ``t``) obeys ``Z_T = 0`` and
    ``Z_t = Q_t (G_{t+1} + Z_{t+1} + Q_t)^{-1} (G_{t+1} + Z_{t+1})``, the mirror
    image of the forward recursion; ``Y_t`` already holds ``G_t`` and the past.
    """
    G = as_information_blocks(blocks)
    Q = as_coupling(coupling, G.shape[0], G.shape[1])
    if filtered is None:
        return _backward(G, Q, _forward(G, Q), overwrite=True)
    Y = np.asarray(filtered)
    if Y.shape != G.shape:
        raise InvalidParameterError(f"filtered must have shape {G.shape}, got {Y.shape}")
    return _backward(G, Q, Y, overwrite=overwrite_filtered)


def _backward(
    G: NDArray[np.float64], Q: NDArray[np.float64], Y: NDArray[np.float64], *, overwrite: bool
) -> NDArray[np.float64]:
    T, n, _ = G.shape
    J = Y if overwrite else np.empty_like(G)
    J[T - 1] = Y[T - 1]
    Z = np.zeros((n, n))
    for t in range(T - 2, -1, -1):
        Z = _through_link(G[t + 1] + Z, _link(Q, t), t + 2)
        J[t] = Y[t] + Z
    return J


def marginal_covariances(
    information: ArrayLike, dim: int, *, rtol: float = DEFAULT_RTOL
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    r"""Per-agent ``d x d`` blocks of the inverse of each step's information, batched over steps.

    Parameters
    ----------
    information : array_like, shape (T, n, n)
        Symmetric positive semidefinite information matrices in the paper's
        per-step ordering ``[x_1..x_N, y_1..y_N(, z_1..z_N)]`` (``n = d N``).
    dim : int
        Coordinates per agent ``d``.
    rtol : float
        The identifiability tolerance of :mod:`crlb.linalg` (coordinate ``k``
        is identifiable iff ``Y_kk [Y^{-1}]_kk <= 1/rtol``), in ``(0, 1)``.

    Returns
    -------
    covariance : ndarray, shape (T, N, d, d)
        ``[Y_t^{-1}]_{kk}`` [m^2]; ``inf`` where agent ``k`` is not identifiable.
    localizable : ndarray of bool, shape (T, N)

    Raises
    ------
    InvalidParameterError
        Wrong shapes, non-finite entries, ``n`` not a multiple of ``dim``, or
        a bad ``rtol``.

    Notes
    -----
    The stack is factored by one batched ``np.linalg.cholesky`` per chunk of
    steps (by LAPACK's ``dpotrf`` block by block from ``n = 256`` on). A step
    whose factor has no pivot that the rule could call zero
    (:func:`crlb.linalg.uncertain_pivots`, on the pivots of the unit-diagonal
    matrix ``L_ii^2 / A_ii``) takes its covariance from ``L^{-T} L^{-1}``;
    the others go through :func:`crlb.linalg.dense_inverse_blocks`, which
    applies the same rule with the certified elimination, so both give the
    same answer as the static core.

    Examples
    --------
    >>> Y = np.stack([np.diag([4.0, 1.0]), np.diag([4.0, 0.0])])
    >>> cov, ok = marginal_covariances(Y, 2)
    >>> ok.tolist(), cov[0, 0].tolist()
    ([[True], [False]], [[0.25, 0.0], [0.0, 1.0]])
    """
    Y = as_information_blocks(information, "information")
    n = Y.shape[1]
    if dim not in (1, 2, 3) or n % dim:
        raise InvalidParameterError(
            f"information blocks have {n} rows, not a multiple of dim={dim}"
        )
    check_rtol(rtol)
    cov, ok = _marginals(Y, dim, rtol)
    cov[~ok] = np.inf
    return cov, ok


def _marginals(Y: NDArray[np.float64], dim: int, rtol: float):
    T, n, _ = Y.shape
    N = n // dim
    blocks = np.arange(N)[:, None] + N * np.arange(dim)[None, :]
    cov = np.empty((T, N, dim, dim))
    ok = np.zeros((T, N), dtype=bool)
    chunk = _chunk(n)
    for s0 in range(0, T, chunk):
        A = Y[s0 : s0 + chunk]
        diag = np.diagonal(A, axis1=1, axis2=2)
        good = np.all(diag > 0, axis=1)
        L = _batched_cholesky(A, good)
        # Pivots of the unit-diagonal matrix D^-1/2 A D^-1/2 (D = diag A) are the
        # pivots of A divided by diag(A) (Cholesky commutes with diagonal scaling).
        piv = np.diagonal(L, axis1=1, axis2=2) ** 2 / np.where(diag > 0, diag, 1.0)
        good &= ~np.any(uncertain_pivots(piv), axis=1)
        for i in np.flatnonzero(good):
            L[i], info = lapack.dtrtri(L[i], lower=1, overwrite_c=1)
            good[i] = info == 0
        g = np.flatnonzero(good)
        # A^{-1} = L^{-T} L^{-1}; column a N + k of L^{-1} is coordinate a of agent k
        W = L[g].reshape(g.size, n, dim, N)
        cov[s0 + g] = np.einsum("sjak,sjbk->skab", W, W)
        scaled = np.diagonal(cov[s0 + g], axis1=2, axis2=3) * diag[g][:, blocks]
        ok[s0 + g] = identifiable(scaled, rtol).all(axis=2)
        for i in np.flatnonzero(~good):
            cov[s0 + i], ok[s0 + i] = dense_inverse_blocks(A[i], blocks, rtol)
    return cov, ok


def _batched_cholesky(A: NDArray[np.float64], good: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Lower Cholesky factors of ``A[good]`` (zeros elsewhere); clears ``good`` where one fails."""
    L = np.zeros_like(A)
    idx = np.flatnonzero(good)
    if A.shape[1] >= _LARGE:
        for i in idx:
            c, info = lapack.dpotrf(A[i], lower=1, clean=1)
            if info == 0:
                L[i] = c
            else:
                good[i] = False
        return L
    try:
        L[idx] = np.linalg.cholesky(A[idx])
    except np.linalg.LinAlgError:  # some matrix is not positive definite: find which
        for i in idx:
            try:
                L[i] = np.linalg.cholesky(A[i])
            except np.linalg.LinAlgError:
                good[i] = False
    return L


def check_psd_blocks(blocks: NDArray[np.float64], name: str = "blocks") -> None:
    """Raise unless every block is symmetric positive semidefinite, up to assembly round-off.

    Parameters
    ----------
    blocks : ndarray, shape (T, n, n)
        Per-step information matrices [1/m^2] (see :func:`as_information_blocks`).
    name : str
        What an error message calls them.

    Raises
    ------
    InvalidParameterError
        A block is not symmetric (``1e-12`` of its largest diagonal entry) or
        has an eigenvalue below ``-1e-10`` times it (naming the step).

    Notes
    -----
    The test is a batched Cholesky factorization of each block plus
    ``1e-10 max(diag)`` times the identity, about a tenth of the cost of the
    recursions.

    Examples
    --------
    >>> check_psd_blocks(np.stack([np.eye(2), np.zeros((2, 2))]))
    >>> check_psd_blocks(np.array([[[1.0, 2.0], [2.0, 1.0]]]))
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: blocks[0] (step t = 1) is not positive semidefinite \
(eigenvalue -1 [1/m^2])
    """
    chunk = _chunk(blocks.shape[1])
    for s0 in range(0, blocks.shape[0], chunk):
        A = blocks[s0 : s0 + chunk]
        # max |A_ij| <= max_i A_ii for a PSD matrix; an input violating this is
        # indefinite and fails the Cholesky test below.
        scale = np.max(np.diagonal(A, axis1=1, axis2=2), axis=1).clip(min=0.0)
        asym = np.max(np.abs(A - A.transpose(0, 2, 1)), axis=(1, 2))
        # 1e-12 relative: a sum of rank-one terms is symmetric to a few ulps, while
        # a genuinely asymmetric input differs at O(1).
        bad = np.flatnonzero(asym > 1e-12 * scale)
        if bad.size:
            t = s0 + int(bad[0])
            raise InvalidParameterError(
                f"{name}[{t}] (step t = {t + 1}) is not symmetric "
                f"(max |F - F^T| = {asym[bad[0]]:.3g})"
            )
        # Cholesky of A + 1e-10 max(diag A) I succeeds iff lambda_min(A) > -1e-10
        # max(diag A), up to rounding (~ n eps max|A|): the rounding of a PSD
        # assembly passes with a margin of 1e4 at n = 64, real indefiniteness fails.
        shift = 1e-10 * scale + np.finfo(float).tiny
        good = np.ones(A.shape[0], dtype=bool)
        B = A.copy()
        B.reshape(B.shape[0], -1)[:, :: A.shape[1] + 1] += shift[:, None]
        _batched_cholesky(B, good)
        if not good.all():
            i = int(np.flatnonzero(~good)[0])
            t = s0 + i
            raise InvalidParameterError(
                f"{name}[{t}] (step t = {t + 1}) is not positive semidefinite "
                f"(eigenvalue {np.linalg.eigvalsh(A[i])[0]:.3g} [1/m^2])"
            )


def block_tridiagonal_matrix(blocks: ArrayLike, coupling: ArrayLike) -> sp.csr_array:
    r"""The whole Fisher matrix ``F`` (sparse) of :func:`filtered_information`'s model.

    Parameters
    ----------
    blocks, coupling
        As in :func:`filtered_information`.

    Returns
    -------
    scipy.sparse.csr_array, shape (T n, T n)
        ``blockdiag(G_t)`` plus ``Q_t`` on the diagonal blocks ``t`` and
        ``t + 1`` and ``-Q_t`` on the off-diagonal blocks of each link.

    Examples
    --------
    >>> block_tridiagonal_matrix(np.zeros((3, 1, 1)), 2.0).toarray()
    array([[ 2., -2.,  0.],
           [-2.,  4., -2.],
           [ 0., -2.,  2.]])
    """
    G = as_information_blocks(blocks)
    T, n, _ = G.shape
    Q = as_coupling(coupling, T, n)
    F = sp.block_diag(list(G), format="csr")
    if T > 1:
        if Q.ndim == 1:
            Qb = [q * sp.eye_array(n) for q in Q]
        else:
            Qb = [sp.csr_array(q) for q in Q]
        F = F + _link_matrix(Qb, T, n)
    return sp.csr_array(F)


def _link_matrix(Qb: list, T: int, n: int) -> sp.csr_array:
    """Sum over links of ``[[Q, -Q], [-Q, Q]]`` placed at steps (t, t + 1)."""
    rows, cols, vals = [], [], []
    for t, q in enumerate(Qb):
        c = sp.coo_array(q)
        for a, b, sign in ((t, t, 1.0), (t + 1, t + 1, 1.0), (t, t + 1, -1.0), (t + 1, t, -1.0)):
            rows.append(c.row + a * n)
            cols.append(c.col + b * n)
            vals.append(sign * c.data)
    return sp.coo_array(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(T * n, T * n)
    ).tocsr()
