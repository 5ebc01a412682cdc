r"""The laws that hold in bounded fields: ``Tr((F_G + m D)^-1)`` for every m from one factorization.

Both corrected laws have the same form. New nodes, each independent and
identically distributed, add on average a fixed PSD matrix ``D`` per node to
the existing agents' information, so after ``m`` of them

.. math:: \mathrm{Tr}(\tilde F^{-1}) \approx \frac1g \mathrm{Tr}\big[(F_G + m D)^{-1}\big],

with ``F = g F_G`` (Theorem 1): the law's trace scales as ``1/g`` exactly,
as in Theorem 2. For new anchors ``D = blockdiag(Phi(u_k))``
(:func:`anchor_coverage`; :func:`bounded_anchor_law`); for new agents that
range to the existing nodes, ``D`` is the expected Schur increment
(:func:`agent_increment`; :func:`bounded_agent_law`). The right side is
``Tr(E[F~_G]^-1)`` exactly, so it is below the exact mean by a Jensen gap of
relative order ``1/m`` (:func:`anchor_law_allowance`), whatever the field.

One factorization for every m (:class:`LawSpectrum`)
    With ``S = F_G + s D`` (``s = tr F_G / tr D``, for balance) and
    ``S = L L^T``, the pencil is diagonalized by ``C = L^{-1} F_G L^{-T} =
    W diag(t) W^T`` (``0 <= t <= 1``): ``F_G + m D = L W diag(t + (m/s)(1 - t))
    W^T L^T``, so with ``V = L^{-T} W``

    .. math:: (F_G + m D)^{-1} = \sum_i \frac{v_i v_i^T}{t_i + (m/s)(1 - t_i)} ,

    the trace is ``sum_i |v_i|^2 / (t_i + (m/s)(1 - t_i))`` and agent k's block
    the same sum over the rows ``(k, N + k)`` of ``V``. This needs neither
    ``F_G`` (singular in a network without anchors) nor ``D`` (an agent with
    no coverage) to be invertible, only their sum; where even that is singular
    (a direction no node informs), the coordinates it moves have an infinite
    bound at every m. With ``D = (rho/2) I`` it is Theorem 2's eigenvalue form.

Identifiability
    ``rtol`` has the meaning of :mod:`crlb.linalg`: coordinate c is
    identifiable iff ``A_cc [A^{-1}]_cc <= 1/rtol`` for ``A = F_G + m D``; at
    ``m = 0`` the law is the base network's own bound, computed by
    :func:`crlb.linalg.dense_inverse_blocks`. (Theorem 2's
    :func:`anchor_law` keeps its own test, ``lambda_min <= rtol lambda_max``
    on ``F_G``, because that law needs ``F_G`` of full rank.)

Examples
--------
An agent between two anchors along x (``F_G = diag(2, 0)`` before the
anchors): on the torus the law is Theorem 2's.

>>> import numpy as np
>>> from crlb.scaling import Field, anchor_coverage, anchor_law, rho_torus
>>> F = np.array([[2.0, 0.0], [0.0, 0.5]])
>>> D = anchor_coverage(np.zeros((1, 2)), 30.0, Field.torus(100.0))
>>> law = bounded_anchor_law(F, D, [10, 100])
>>> bool(np.allclose(law, anchor_law(F, [10, 100], rho=rho_torus(30.0, 100.0)), rtol=1e-12))
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike, NDArray

from crlb._lib.blocks import well_conditioned
from crlb._lib.frozen import freeze_arrays
from crlb._lib.validate import positive
from crlb.errors import InvalidParameterError
from crlb.linalg import CERT, DEFAULT_RTOL, EPS, NULL_TOL, check_rtol, dense_inverse_blocks

from ._laws import _counts, _symmetric_stack

__all__ = [
    "LawSpectrum",
    "block_diagonal_increment",
    "bounded_agent_law",
    "bounded_anchor_law",
    "law_spectrum",
]


def block_diagonal_increment(blocks: ArrayLike) -> NDArray[np.float64]:
    """Per-agent 2 x 2 blocks (..., N, 2, 2) as the (..., 2N, 2N) matrix, paper ordering.

    Examples
    --------
    >>> block_diagonal_increment(np.eye(2)[None] * 3.0)
    array([[3., 0.],
           [0., 3.]])
    """
    Bk = np.asarray(blocks, dtype=float)
    if Bk.ndim < 3 or Bk.shape[-2:] != (2, 2):
        raise InvalidParameterError(
            f"blocks must have shape (..., N, 2, 2), got {Bk.shape}", param="coverage"
        )
    N = Bk.shape[-3]
    out = np.zeros((*Bk.shape[:-3], 2 * N, 2 * N))
    k = np.arange(N)
    for a in range(2):
        for b in range(2):
            out[..., a * N + k, b * N + k] = Bk[..., a, b]
    return out


@dataclass(frozen=True, eq=False)
class LawSpectrum:
    r"""``F_G + m D`` diagonalized once, for the trace and the per-agent blocks at any m.

    Made by :func:`law_spectrum`. Compares and hashes by identity; the arrays
    are read-only. Paper ordering ``[x_1..x_N, y_1..y_N]``.

    Attributes
    ----------
    t : ndarray, shape (..., 2N)
        Eigenvalues of ``L^{-1} F_G L^{-T}`` in [0, 1] (see the module notes).
    weights : ndarray, shape (..., N, 2N)
        ``V_{k,i}^2 + V_{N+k,i}^2``: agent k's share of eigenvector i.
    scale : ndarray, shape (...)
        ``s`` of ``S = F_G + s D``.
    blind : ndarray of bool, shape (..., N)
        Agents moved by a direction that neither ``F_G`` nor ``D`` informs
        (infinite bound at every m).
    base : ndarray, shape (..., 2N, 2N)
        ``F_G`` (for m = 0 and for the identifiability rule).
    increment : ndarray, shape (..., 2N, 2N)
        ``D``.
    rtol : float
    """

    t: NDArray[np.float64]
    weights: NDArray[np.float64]
    scale: NDArray[np.float64]
    blind: NDArray[np.bool_]
    base: NDArray[np.float64]
    increment: NDArray[np.float64]
    rtol: float

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def n_agents(self) -> int:
        return int(self.weights.shape[-2])

    def agent_mse(self, m: ArrayLike, g: float = 1.0) -> NDArray[np.float64]:
        r"""Agent k's ``Tr`` of its 2 x 2 block of ``(g (F_G + m D))^{-1}`` [m^2].

        Parameters
        ----------
        m : int or array_like of int
            Numbers of new nodes (>= 0).
        g : float
            Fisher information of the noise [1/m^2].

        Returns
        -------
        ndarray, shape (..., len(m), N)
            ``inf`` where the agent is not identifiable (the rule of
            :mod:`crlb.linalg`).
        """
        mm = _counts("m", m).reshape(-1)
        gg = positive("g", g, unit="1/m^2")
        out = np.empty((*self.t.shape[:-1], mm.size, self.n_agents))
        pos = mm > 0
        if pos.any():
            out[..., pos, :] = self._mse_positive(mm[pos]) / gg
        if not pos.all():
            out[..., ~pos, :] = (_base_mse(self.base, self.rtol) / gg)[..., None, :]
        return out

    def trace(self, m: ArrayLike, g: float = 1.0) -> NDArray[np.float64]:
        """``Tr((g (F_G + m D))^{-1})`` [m^2], shape (..., len(m)); ``inf`` if not identifiable."""
        return self.agent_mse(m, g).sum(axis=-1)

    def _mse_positive(self, m: NDArray[np.float64]) -> NDArray[np.float64]:
        """(..., K, N) the per-agent sums for K values m > 0: one matrix product per batch."""
        c = m[:, None] / self.scale[..., None, None]  # (..., K, 1)
        inv = 1.0 / (self.t[..., None, :] + c * (1.0 - self.t[..., None, :]))  # > 0 for m > 0
        mse = np.matmul(inv, np.swapaxes(self.weights, -1, -2))  # (..., K, N)
        # the rule of crlb.linalg on A = F_G + m D: A_cc [A^-1]_cc <= 1 / rtol (per agent,
        # with the agent's trace bounding each coordinate's variance)
        N = self.n_agents
        dF = np.diagonal(self.base, axis1=-2, axis2=-1)[..., None, :]
        dD = np.diagonal(self.increment, axis1=-2, axis2=-1)[..., None, :]
        diag = dF + m[:, None] * dD  # (..., K, 2N)
        worst = np.maximum(diag[..., :N], diag[..., N:]) * mse
        bad = self.blind[..., None, :] | ~(worst * self.rtol <= 1.0)
        return np.where(bad, np.inf, mse)


def _base_mse(F: NDArray[np.float64], rtol: float) -> NDArray[np.float64]:
    """Per-agent trace of ``F^{-1}`` blocks (inf where not identifiable), any batch shape."""
    lead = F.shape[:-2]
    N = F.shape[-1] // 2
    blocks = np.stack([np.arange(N), np.arange(N) + N], axis=1)
    flat = F.reshape(-1, 2 * N, 2 * N)
    out = np.empty((flat.shape[0], N))
    for b, Fb in enumerate(flat):
        cov, ok = dense_inverse_blocks(Fb, blocks, rtol)
        out[b] = np.where(ok, np.trace(cov, axis1=1, axis2=2), np.inf)
    return out.reshape((*lead, N))


def _increment(D, shape) -> NDArray[np.float64]:
    Dm = np.asarray(D, dtype=float)
    if Dm.ndim >= 3 and Dm.shape[-2:] == (2, 2) and Dm.shape[-3] * 2 == shape[-1]:
        Dm = block_diagonal_increment(Dm)
    Dm = _symmetric_stack(Dm, "increment")
    if Dm.shape[-2:] != shape[-2:]:
        raise InvalidParameterError(
            f"the increment has shape {Dm.shape} but F_G has {shape}: give per-agent blocks "
            "(..., N, 2, 2) or a (..., 2N, 2N) matrix",
            param="increment",
        )
    return np.broadcast_to(Dm, shape[:-2] + Dm.shape[-2:]) if Dm.ndim < len(shape) else Dm


def law_spectrum(
    F_G: ArrayLike, increment: ArrayLike, *, rtol: float = DEFAULT_RTOL
) -> LawSpectrum:
    r"""Diagonalize the pencil ``F_G + m D`` once (see the module notes).

    Parameters
    ----------
    F_G : array_like, shape (..., 2N, 2N)
        Geometry matrix of the existing network (its anchors included), paper
        ordering; may be singular.
    increment : array_like, shape (..., N, 2, 2) or (..., 2N, 2N)
        ``D``, the mean information one new node adds (unit g): per-agent
        blocks (:func:`anchor_coverage`) or a full matrix
        (:func:`agent_increment`); symmetric PSD.
    rtol : float
        Identifiability tolerance of :mod:`crlb.linalg`, in (0, 1).

    Returns
    -------
    LawSpectrum

    Raises
    ------
    InvalidParameterError
        Shapes that do not match, a non-symmetric or indefinite input.

    Examples
    --------
    >>> import numpy as np
    >>> F = np.diag([1.0, 0.0])   # the second coordinate is not localizable yet
    >>> s = law_spectrum(F, np.eye(2)[None] * 0.5)
    >>> s.trace([0, 2]).tolist()  # inf before any new node; 1/2 + 1/1 after two
    [inf, 1.5]
    """
    F = _symmetric_stack(F_G)
    if F.shape[-1] % 2:
        raise InvalidParameterError(f"F_G must be (2N, 2N) (2-D positions), got {F.shape}")
    D = _increment(increment, F.shape)
    r = check_rtol(rtol)
    lead, n = F.shape[:-2], F.shape[-1]
    N = n // 2
    Ff, Df = F.reshape(-1, n, n), np.ascontiguousarray(D).reshape(-1, n, n)
    blocks = _agent_blocks(increment, F.shape)
    t = np.empty((Ff.shape[0], n))
    weights = np.empty((Ff.shape[0], N, n))
    scale = np.empty(Ff.shape[0])
    blind = np.zeros((Ff.shape[0], N), dtype=bool)
    for b in range(Ff.shape[0]):
        if blocks is not None and well_conditioned(blocks[b]):
            t[b], weights[b], scale[b] = _diagonalize_scaled(Ff[b], Df[b], blocks[b])
        else:
            t[b], weights[b], scale[b], blind[b] = _diagonalize(Ff[b], Df[b])
    return LawSpectrum(
        t=t.reshape((*lead, n)),
        weights=weights.reshape((*lead, N, n)),
        scale=scale.reshape(lead),
        blind=blind.reshape((*lead, N)),
        base=F,
        increment=np.array(D),
        rtol=r,
    )


def _diagonalize(F, D):
    """One deployment: ``(t, weights, s, blind)`` of the pencil ``F + m D``."""
    n = F.shape[0]
    N = n // 2
    trF, trD = float(np.trace(F)), float(np.trace(D))
    dmax = float(np.max(np.abs(np.diag(D)), initial=0.0))
    if np.min(np.diag(D), initial=0.0) < -1e-12 * dmax or (dmax == 0 and np.any(D != 0)):
        raise InvalidParameterError("the increment D is not positive semidefinite")
    s = trF / trD if trF > 0 and trD > 0 else 1.0
    S = F + s * D
    blind = np.zeros(N, dtype=bool)
    try:
        L = la.cholesky(S, lower=True, check_finite=False)
        if np.min(np.diag(L)) ** 2 <= CERT * EPS * n * float(np.max(np.diag(S), initial=0.0)):
            raise la.LinAlgError("numerically singular")
        C = la.solve_triangular(L, F, lower=True, check_finite=False)
        C = la.solve_triangular(L, C.T, lower=True, check_finite=False)
        t, W = np.linalg.eigh(0.5 * (C + C.T))
        V = la.solve_triangular(L.T, W, lower=False, check_finite=False)
    except la.LinAlgError:
        t, V, blind = _singular_pencil(S, F, N)
    t = np.clip(t, 0.0, 1.0)
    return t, V[:N] ** 2 + V[N:] ** 2, s, blind


def _agent_blocks(increment, shape) -> NDArray[np.float64] | None:
    """``D``'s per-agent 2 x 2 blocks as (B, N, 2, 2) when it was given as blocks, else None."""
    Dm = np.asarray(increment, dtype=float)
    N = shape[-1] // 2
    if not (Dm.ndim >= 3 and Dm.shape[-2:] == (2, 2) and Dm.shape[-3] == N):
        return None
    return np.broadcast_to(Dm, (*shape[:-2], N, 2, 2)).reshape(-1, N, 2, 2)


def _diagonalize_scaled(F, D, blocks):
    r"""The pencil for a block-diagonal PD ``D``: one ``eigh`` of ``X = D^{-1/2} F D^{-1/2}``.

    With ``X = Q diag(lambda) Q^T``, ``V = D^{-1/2} Q diag(lambda + s)^{-1/2}`` satisfies
    ``V^T (F + s D) V = I`` and ``V^T F V = diag(t)``, ``t = lambda / (lambda + s)``: the
    same generalized eigendecomposition as :func:`_diagonalize` (whose Cholesky factor and
    three triangular solves this saves), and agent k's weight of pair i is
    ``q_ki^T D_k^{-1} q_ki / (lambda_i + s)`` with ``q_ki`` the rows (k, N + k) of ``Q``.
    """
    n = F.shape[0]
    N = n // 2
    trF, trD = float(np.trace(F)), float(np.trace(D))
    s = trF / trD if trF > 0 and trD > 0 else 1.0
    sym = 0.5 * (blocks + np.swapaxes(blocks, -1, -2))
    w, U = np.linalg.eigh(sym)  # (N, 2), (N, 2, 2)
    T = np.einsum("kac,kc,kbc->kab", U, 1.0 / np.sqrt(w), U)  # D_k^{-1/2}
    Dinv = np.einsum("kac,kc,kbc->kab", U, 1.0 / w, U)
    F4 = F.reshape(2, N, 2, N)
    X = np.einsum("kac,ckdl,ldb->akbl", T, F4, T, optimize=True).reshape(n, n)
    lam, Q = np.linalg.eigh(0.5 * (X + X.T))
    lam = np.maximum(lam, 0.0)  # X is PSD: round-off below 0 on F's null space
    Q4 = Q.reshape(2, N, n)
    u = np.einsum("aki,kab,bki->ki", Q4, Dinv, Q4, optimize=True)
    return np.clip(lam / (lam + s), 0.0, 1.0), u / (lam + s), s


def _singular_pencil(S, F, N):
    """The pencil on the range of a singular ``S = F + s D``; agents its null space moves."""
    sig, U = np.linalg.eigh(S)
    top = max(float(sig[-1]), np.finfo(float).tiny)
    if sig[0] < -1e-8 * top:
        raise InvalidParameterError("F_G + s D is not positive semidefinite")
    null = sig <= CERT * EPS * S.shape[0] * top
    G = U[:, ~null] / np.sqrt(sig[~null])
    C = G.T @ F @ G
    t_r, W = np.linalg.eigh(0.5 * (C + C.T))
    # pad to n: the null directions carry no weight here (their agents are `blind`)
    t = np.concatenate([t_r, np.ones(int(null.sum()))])
    V = np.concatenate([G @ W, np.zeros((S.shape[0], int(null.sum())))], axis=1)
    diag = np.maximum(np.diag(S), 0.0)
    moved = np.abs(U[:, null]) * np.sqrt(diag)[:, None]  # the rule of crlb.linalg
    hit = np.any(moved > NULL_TOL * max(float(moved.max(initial=0.0)), 1e-300), axis=1)
    hit |= diag <= CERT * EPS * top  # a coordinate that nothing informs
    blind = hit[:N] | hit[N:]
    return t, V, blind


def bounded_anchor_law(
    F_G: ArrayLike,
    coverage: ArrayLike,
    n_new_anchors: ArrayLike,
    g: float = 1.0,
    *,
    rtol: float = DEFAULT_RTOL,
) -> NDArray[np.float64]:
    r"""The anchor law that holds in a bounded field: ``(1/g) Tr((F_G + M~ D)^{-1})``.

    Parameters
    ----------
    F_G : array_like, shape (..., 2N, 2N)
        Geometry matrix of the existing network (agents' links and existing
        anchors), paper ordering.
    coverage : array_like, shape (..., N, 2, 2)
        ``Phi(u_k)`` of every agent (:func:`anchor_coverage`); ``D`` is their
        block diagonal.
    n_new_anchors : int or array_like of int
        ``M~``, new anchors uniform in the field.
    g : float
        Fisher information of the noise [1/m^2].
    rtol : float
        Identifiability tolerance of :mod:`crlb.linalg`.

    Returns
    -------
    ndarray, shape (..., len(M~))
        Predicted ``Tr(F~^-1)`` [m^2]; ``inf`` where an agent is not
        identifiable (only possible at ``M~ = 0``, or for an agent no anchor
        of the field can reach and the network does not localize).

    Notes
    -----
    ``E[F~_G] = F_G + M~ D`` exactly, for any field and any existing
    network, so the law is ``Tr(E[F~_G]^{-1})``, a lower bound on the exact
    mean by convexity, with a relative gap ``~ J / M~``
    (:func:`anchor_law_allowance`). On the torus ``D = (rho/2) I`` and it is
    :func:`anchor_law` (Theorem 2).

    Examples
    --------
    >>> import numpy as np
    >>> from crlb.scaling import Field, anchor_coverage
    >>> U = np.array([[10.0, 10.0], [50.0, 50.0]])
    >>> D = anchor_coverage(U, 30.0, Field.square(100.0))
    >>> law = bounded_anchor_law(np.zeros((4, 4)), D, [100])   # no links yet
    >>> bool(np.isclose(law[0], sum(np.trace(np.linalg.inv(100 * d)) for d in D)))
    True
    """
    F = _symmetric_stack(F_G)
    return law_spectrum(F, coverage, rtol=rtol).trace(n_new_anchors, g)


def bounded_agent_law(
    F_G: ArrayLike,
    increment: ArrayLike,
    n_new_agents: ArrayLike,
    g: float = 1.0,
    *,
    rtol: float = DEFAULT_RTOL,
) -> NDArray[np.float64]:
    r"""Theorem 3 at finite radius: ``(1/g) Tr((F_G + N~ Gamma)^{-1})``, first order in ``N~``.

    Parameters
    ----------
    F_G : array_like, shape (..., 2N, 2N)
        Geometry matrix of the existing network, paper ordering.
    increment : array_like, shape (..., 2N, 2N)
        ``Gamma = E_w[S(w)]``, the expected Schur increment of one new agent
        (:func:`agent_increment`).
    n_new_agents : int or array_like of int
        ``N~``.
    g : float
        Fisher information of the noise [1/m^2].
    rtol : float
        Identifiability tolerance of :mod:`crlb.linalg`.

    Returns
    -------
    ndarray, shape (..., len(N~))
        Predicted ``Tr`` of the inverse of the existing agents' Schur
        complement [m^2].

    Notes
    -----
    New agents that range only to the existing nodes add independent
    increments ``S(w_j)``, so the Schur complement onto the existing agents
    is ``F_G + sum_j S(w_j)`` exactly and its mean ``F_G + N~ Gamma``: the
    law is again ``Tr(E[.]^{-1})`` (a Jensen gap ``~ 1/N~``). New agents that
    also range to each other add more; the law is then first order in ``N~``.

    Examples
    --------
    >>> import numpy as np
    >>> np.round(bounded_agent_law(np.eye(2), 0.5 * np.eye(2), [0, 2]), 12).tolist()
    [2.0, 1.0]
    """
    F = _symmetric_stack(F_G)
    return law_spectrum(F, increment, rtol=rtol).trace(n_new_agents, g)
