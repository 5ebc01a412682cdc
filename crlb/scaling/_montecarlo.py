r"""Exact Monte Carlo counterparts of the scaling laws, batched over deployments.

The laws of :mod:`crlb.scaling` replace random sums by their means. This
module computes the exact quantities they approximate on many random
deployments at once, with numpy broadcasting over deployments and links (no
Python loop over either):

* :func:`geometry_matrices` -- ``F_G`` of a stack of 2-D range-only
  deployments, shape (B, 2N, 2N); :func:`link_blocks` -- the per-agent 2 x 2
  blocks that anchors add;
* :func:`trace_inverse` -- ``Tr(F^-1)`` of a stack of matrices by Cholesky
  (``inf`` for a singular one, never a number from an ill-posed problem);
  :func:`positions_traces` -- the same straight from positions, each ``F_G``
  assembled inside the compiled kernel (no stack in memory: the fast path);
* :func:`new_agent_gain` -- the exact information that new agents, measuring
  only to the existing nodes, bring to the existing agents: the Schur
  complement of the enlarged Fisher matrix onto the existing agents, minus
  ``F_G``;
* :func:`anchor_trials` and :func:`agent_trials` -- batched drivers that draw
  deployments, add ``M~`` anchors or ``N~`` agents, and return the exact
  traces next to what the laws predict on the same deployments;
* :func:`law_study` -- the same studies, at several parameter points, through
  :func:`crlb.sweep.run_sweep` with the tasks :func:`anchor_law_task` and
  :func:`agent_law_task`: parallel, resumable, and identical for any number of
  workers. The paper checks, the figures and ``crlb scaling`` use it.

Seeding and the sweep engine
    Each driver is a pure function ``(parameters, rng) -> arrays``: the
    generator made from ``rng`` is spawned into one child per deployment
    (:meth:`numpy.random.Generator.spawn`), and deployment ``b`` draws its
    agents, then its anchors, then its new nodes from child ``b`` only. The
    results therefore do not depend on ``chunk`` (the batch size), and the same
    ``rng`` gives the same base deployments to :func:`anchor_trials` and
    :func:`agent_trials`. A driver call on a batch of deployments is one unit
    of a :func:`law_study` sweep: the unit's generator comes from
    :func:`crlb.sweep.unit_seed` with common random numbers, so every case and
    every level of a study sees the same deployments. (The paper checks and
    figures moved from direct driver calls with ``rng=SEED`` to
    :func:`law_study` with ``seed=SEED``: their Monte Carlo numbers changed
    once, to other draws of the same distributions.)
    ``base=(agents, anchors)`` fixes the existing network (only the new nodes
    are random), for laws claimed "for any initial placement".

Singular base deployments
    The laws assume the existing ``F_G`` has full rank. A deployment whose
    ``F_G`` is singular (an agent with too few links or anchors) is skipped:
    its exact traces are NaN, ``localizable`` is False, and every summary
    reports how many were skipped, so the statistics are conditional on the
    existing network being localizable.

Examples
--------
>>> import numpy as np
>>> t = anchor_trials(10, 3, radius=0.5, size=1.0, n_new_anchors=[0, 50], torus=True,
...                   n_deployments=20, rng=1)
>>> t.exact.shape, int(t.localizable.sum()) <= 20
((20, 2), True)
>>> s = t.summary(rho=np.pi * 0.25)
>>> bool(s.exact_mean[1] < s.exact_mean[0])     # anchors help
True

The same study through the sweep engine (``workers=1``: in-process, for a
small study; the default uses every core):

>>> (u,) = law_study("anchors", [{"n_agents": 10, "n_anchors": 3, "radius": 0.5, "size": 1.0,
...                               "torus": True}], [0, 50], n_deployments=20, seed=1, workers=1)
>>> u.exact.shape, u.params["deployments_per_unit"]
((20, 2), 20)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import integer, positive, real
from crlb.errors import InvalidParameterError
from crlb.sweep import task as sweep_task

from ._laws import (
    LawNotApplicableError,
    agent_law_corollary,
    agent_law_trace,
    rho_square,
    rho_torus,
)

__all__ = [
    "AgentTrials",
    "AnchorTrials",
    "TrialSummary",
    "add_blocks",
    "agent_law_task",
    "agent_trials",
    "anchor_law_task",
    "anchor_trials",
    "geometry_matrices",
    "law_study",
    "link_blocks",
    "new_agent_gain",
    "positions_traces",
    "trace_inverse",
    "uniform_deployments",
]

# Bound on the number of (deployment, node, node) link slots processed at once:
# each slot holds a few float64 numbers, so a chunk stays below ~100 MB.
_SLOTS = 2_000_000


# ----------------------------------------------------------------- validation


def _positions(name: str, x, B: int | None = None) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 3 or arr.shape[-1] != 2:
        raise InvalidParameterError(
            f"{name} must have shape (B, n, 2) (a stack of 2-D deployments), got {arr.shape}"
        )
    if B is not None and arr.shape[0] != B:
        raise InvalidParameterError(f"{name} has {arr.shape[0]} deployments but agents has {B}")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(f"{name} contains non-finite positions")
    return arr


def _radius(radius) -> float:
    return real("radius", radius, unit="m", minimum=0.0, allow_inf=True)  # inf: every pair


def _torus(torus) -> float | None:
    if torus is None:
        return None
    return positive("torus", torus, unit="m")


def _check_coincident(zero: NDArray[np.bool_], what: str) -> None:
    """Raise if two linked nodes coincide (``zero[b, i, j]``): the gradient is undefined."""
    if np.any(zero):
        b, *rest = np.unravel_index(int(np.argmax(zero)), zero.shape)
        raise InvalidParameterError(
            f"deployment {b}: {what} {tuple(int(i) for i in rest)} are linked but at the same "
            "position, so the range gradient is undefined"
        )


def _unit_links(d: NDArray[np.float64], R: float, what: str):
    """Unit vectors of the differences ``d`` (..., 2) within R (zero elsewhere), and the mask."""
    r2 = d[..., 0] ** 2 + d[..., 1] ** 2
    link = r2 <= R * R
    _check_coincident(link & (r2 == 0), what)
    inv = np.zeros_like(r2)
    np.divide(1.0, np.sqrt(r2), out=inv, where=link)
    return d * inv[..., None], link


def _link_products(
    A: NDArray[np.float64],
    C: NDArray[np.float64],
    R: float,
    L: float | None,
    self_: bool,
    what: str,
):
    """``e_x^2, e_x e_y, e_y^2`` of the unit vectors from C[:, j] to A[:, i] for pairs within R
    (zero elsewhere), each (B, n, m); ``self_`` excludes the diagonal (A is C)."""
    dx = A[:, :, None, 0] - C[:, None, :, 0]
    dy = A[:, :, None, 1] - C[:, None, :, 1]
    if L is not None:
        dx -= L * np.round(dx / L)
        dy -= L * np.round(dy / L)
    r2 = dx * dx + dy * dy
    link = r2 <= R * R
    if self_:
        ii = np.arange(A.shape[1])
        link[:, ii, ii] = False
    _check_coincident(link & (r2 == 0), what)
    w = link / np.maximum(r2, np.finfo(float).tiny)  # 0 off the links (a masked divide is slow)
    xy = dx * dy
    xy *= w
    dx *= dx
    dx *= w
    dy *= dy
    dy *= w
    return dx, xy, dy


def _wrap(d: NDArray[np.float64], L: float | None) -> NDArray[np.float64]:
    if L is not None:
        d -= L * np.round(d / L)
    return d


# ---------------------------------------------------------- geometry matrices


def geometry_matrices(
    agents: ArrayLike,
    anchors: ArrayLike | None = None,
    radius: float = math.inf,
    *,
    torus: float | None = None,
) -> NDArray[np.float64]:
    r"""``F_G`` of a stack of 2-D range-only deployments, shape (B, 2N, 2N).

    Parameters
    ----------
    agents : array_like, shape (B, N, 2)
        Agent positions of B deployments [m].
    anchors : array_like, shape (B, M, 2), optional
        Anchor positions [m].
    radius : float
        Communication radius R [m]: pairs at distance ``<= R`` are linked
        (``inf``: every pair).
    torus : float, optional
        Side L [m] of a square torus: differences use the minimum image.

    Returns
    -------
    ndarray, shape (B, 2N, 2N)
        The paper's ordering ``[x_1..x_N, y_1..y_N]``: equal, deployment by
        deployment, to :func:`crlb.geometry_matrix` of the same network built
        as a graph (:func:`crlb.random_network` links pairs within R the
        same way).

    Raises
    ------
    InvalidParameterError
        Bad shapes, non-finite positions, a non-positive radius, or two
        linked nodes at the same position.

    Notes
    -----
    With ``e_km`` the unit vector from m to k, the off-diagonal 2 x 2 block is
    ``-e_km e_km^T`` for linked agents and the diagonal block the sum of
    ``e e^T`` over the links of k (proof of Theorem 1). Memory: O(B N^2).

    Examples
    --------
    >>> import numpy as np
    >>> F = geometry_matrices(np.array([[[1.0, 0.0]]]), np.array([[[0.0, 0.0], [1.0, 2.0]]]))
    >>> F[0]   # anchors along x and along y
    array([[1., 0.],
           [0., 1.]])
    """
    P = _positions("agents", agents)
    B, N, _ = P.shape
    R, L = _radius(radius), _torus(torus)
    xx, xy, yy = _link_products(P, P, R, L, True, "agents")  # (B, N, N)
    F = np.empty((B, 2, N, 2, N))
    np.negative(xx, out=F[:, 0, :, 0, :])
    np.negative(xy, out=F[:, 0, :, 1, :])
    np.negative(xy, out=F[:, 1, :, 0, :])
    np.negative(yy, out=F[:, 1, :, 1, :])
    sums = [xx.sum(-1), xy.sum(-1), yy.sum(-1)]
    if anchors is not None:
        Q = _positions("anchors", anchors, B)
        for i, part in enumerate(_anchor_sums(P, Q, R, L)):
            sums[i] += part
    ii = np.arange(N)
    for (p, q), v in zip(((0, 0), (0, 1), (1, 1)), sums):
        F[:, p, ii, q, ii] = v
        if p != q:
            F[:, q, ii, p, ii] = v
    return F.reshape(B, 2 * N, 2 * N)


def _anchor_sums(P, Q, R, L) -> list[NDArray[np.float64]]:
    """Per-agent sums of ``e_x^2, e_x e_y, e_y^2`` over the known nodes Q within R, (B, N) each."""
    out = [np.zeros(P.shape[:2]) for _ in range(3)]
    step = max(1, _SLOTS // max(1, P.shape[0] * P.shape[1]))
    for s in range(0, Q.shape[1], step):
        for acc, v in zip(
            out, _link_products(P, Q[:, s : s + step], R, L, False, "agent and anchor")
        ):
            acc += v.sum(-1)
    return out


def link_blocks(
    agents: ArrayLike, others: ArrayLike, radius: float = math.inf, *, torus: float | None = None
) -> NDArray[np.float64]:
    """Per-agent 2 x 2 blocks ``sum_o e_ko e_ko^T`` over known nodes ``o`` within R, (B, N, 2, 2).

    This is what anchors add to the diagonal blocks of ``F_G`` (the matrix in
    the proof of Theorem 2); :func:`add_blocks` adds it to a stack of ``F_G``.

    Examples
    --------
    >>> import numpy as np
    >>> link_blocks(np.zeros((1, 1, 2)), np.array([[[3.0, 4.0]]]))[0, 0]
    array([[0.36, 0.48],
           [0.48, 0.64]])
    """
    P = _positions("agents", agents)
    Q = _positions("others", others, P.shape[0])
    R, L = _radius(radius), _torus(torus)
    xx, xy, yy = _anchor_sums(P, Q, R, L)
    return np.stack([np.stack([xx, xy], -1), np.stack([xy, yy], -1)], -2)


def add_blocks(
    F: NDArray[np.float64], blocks: NDArray[np.float64], *, out: NDArray[np.float64] | None = None
) -> NDArray[np.float64]:
    """``F`` (B, 2N, 2N) plus per-agent 2 x 2 diagonal blocks (B, N, 2, 2), paper ordering.

    ``out=F`` adds in place (no copy of the stack).
    """
    B, n, _ = F.shape
    N = n // 2
    if out is None:
        out = F.copy()
    elif out is not F:
        out[...] = F
    view = out.reshape(B, 2, N, 2, N)
    ii = np.arange(N)
    for p in range(2):
        for q in range(2):
            view[:, p, ii, q, ii] += blocks[:, :, p, q]
    return out


# ------------------------------------------------------------ trace of inverse


_FASTMATH = {"reassoc", "contract", "arcp"}  # vectorize the dot products; keep inf/nan semantics


@numba.njit(cache=True, fastmath=_FASTMATH)
def _chol_trace(L, s, X, rtol):  # pragma: no cover - compiled
    """``Tr(A^-1)`` from the lower triangle of A held in ``L`` (overwritten); inf if singular.

    Cholesky of the unit-diagonal scaling ``D^-1/2 A D^-1/2 = L L^T`` (rows two at a time),
    then ``X = L^-1`` row by row with axpy updates (no horizontal reductions), and
    ``Tr(A^-1) = sum_ij X_ij^2 / A_jj``. ``X`` is an (n, n) work buffer.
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
    for j in range(n):
        acc = L[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > rtol:
            return np.inf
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
    tot = 0.0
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
            tot += X[r, c] * X[r, c] * s[c] * s[c]
        X[r, r] = d
        tot += d * d * s[r] * s[r]
    return tot


@numba.njit(cache=True, fastmath=_FASTMATH)
def _trace_inverse_kernel(F, rtol, out):  # pragma: no cover - compiled
    B, n, _ = F.shape
    L = np.empty((n, n))
    s = np.empty(n)
    X = np.empty((n, n))
    for b in range(B):
        for i in range(n):
            for j in range(i + 1):
                L[i, j] = F[b, i, j]
        out[b] = _chol_trace(L, s, X, rtol)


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
    for b in range(B):
        L[:, :] = 0.0
        for i in range(N):
            for j in range(i):
                dx = P[b, i, 0] - P[b, j, 0]
                dy = P[b, i, 1] - P[b, j, 1]
                if box > 0.0:
                    dx -= box * np.round(dx / box)
                    dy -= box * np.round(dy / box)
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
                    dx -= box * np.round(dx / box)
                    dy -= box * np.round(dy / box)
                r2 = dx * dx + dy * dy
                if r2 <= R2:
                    if r2 == 0.0:
                        bad[b, 0], bad[b, 1], bad[b, 2] = 2, i, a
                        continue
                    _link(L, i, -1, dx, dy, r2, N)
        out[b] = np.nan if bad[b, 0] else _chol_trace(L, s, X, rtol)


def trace_inverse(F: ArrayLike, *, rtol: float = 1e-10) -> NDArray[np.float64]:
    r"""``Tr(F^-1)`` of each matrix of a stack (B, n, n) of symmetric PSD matrices.

    Parameters
    ----------
    F : array_like, shape (B, n, n)
        Fisher (or geometry) matrices; only the lower triangle is read.
    rtol : float
        A matrix counts as singular when a Cholesky pivot of its unit-diagonal
        scaling is ``<= rtol`` (the test :func:`crlb.position_bounds` applies
        first) or a diagonal entry is ``<= 0``.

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
        _trace_inverse_kernel(A, float(rtol), out)
    return out


def positions_traces(
    agents: ArrayLike,
    anchors: ArrayLike | None = None,
    radius: float = math.inf,
    *,
    torus: float | None = None,
    rtol: float = 1e-10,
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
        Singularity threshold, as in :func:`trace_inverse`.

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
            np.ascontiguousarray(P), np.ascontiguousarray(Q), R * R, L or 0.0, float(rtol), out, bad
        )
    for kind, what in ((1, "agents"), (2, "agent and anchor")):
        zero = np.zeros((B, max(N, 1), max(N, Q.shape[1], 1)), dtype=bool)
        hit = np.flatnonzero(bad[:, 0] == kind)
        zero[hit, bad[hit, 1], bad[hit, 2]] = True
        _check_coincident(zero, what)
    return out


# -------------------------------------------------------------- new agents


def new_agent_gain(
    agents: ArrayLike,
    anchors: ArrayLike | None,
    new_agents: ArrayLike,
    radius: float = math.inf,
    *,
    torus: float | None = None,
    levels: ArrayLike | None = None,
    rtol: float = 1e-10,
) -> NDArray[np.float64]:
    r"""Exact information the new agents bring to the existing agents (unit g).

    Each new agent j measures ranges to the existing agents and anchors within
    R (not to other new agents, as in Theorem 3). Eliminating its unknown
    position ``z_j`` leaves the existing agents the gain

    .. math::

        C_j = D_j - B_j S_j^{-1} B_j^T, \qquad
        S_j = \sum_{o \sim j} e_{jo} e_{jo}^T,

    where ``D_j`` puts ``e_jk e_jk^T`` on agent k's diagonal block, ``B_j``
    stacks ``-e_jk e_jk^T`` over the linked agents, and the sum in ``S_j`` runs
    over linked agents and anchors. The new agents do not interact, so the
    enlarged matrix's new-agent block is block diagonal and the Schur
    complement onto the existing agents is ``F_G + sum_j C_j`` exactly.

    Parameters
    ----------
    agents : array_like, shape (B, N, 2)
        Existing agents [m].
    anchors : array_like, shape (B, M, 2), or None
        Existing anchors [m].
    new_agents : array_like, shape (B, J, 2)
        New agents [m].
    radius : float
        Communication radius [m] (``inf``: every pair).
    torus : float, optional
        Side of a square torus [m].
    levels : array_like of int, optional
        Return the cumulative gain of the first ``levels[i]`` new agents for
        each i (shape (B, len(levels), 2N, 2N)) instead of all J.
    rtol : float
        ``S_j`` is rank-deficient when the second Cholesky pivot of its
        unit-diagonal scaling, ``1 - S_xy^2 / (S_xx S_yy)``, is ``<= rtol``.

    Returns
    -------
    ndarray, shape (B, 2N, 2N) or (B, len(levels), 2N, 2N)
        ``sum_j C_j``, symmetric PSD.

    Notes
    -----
    ``S_j`` is factored in closed form (a 2 x 2 Cholesky ``S_j = L_j L_j^T``)
    and ``B_j S_j^{-1} B_j^T = X_j^T X_j`` with ``X_j = L_j^{-1} B_j^T``, so
    the sum over new agents is one matrix product per deployment. A new agent
    with fewer than two non-collinear links has a singular ``S_j``; the rule
    is that of :func:`crlb.scaling.schur_complement` with
    ``singular="generalized"``: its unidentifiable coordinate is a free
    nuisance parameter and ``S_j^+`` is used. A single link then contributes
    exactly nothing, and no link nothing either.

    Examples
    --------
    An agent at the origin; a new agent at (0, 1) ranging to it and to
    anchors at (1, 1) and (0, 2), which fix the new agent's x and y:

    >>> import numpy as np
    >>> gain = new_agent_gain(np.array([[[0.0, 0.0]]]), np.array([[[1.0, 1.0], [0.0, 2.0]]]),
    ...                       np.array([[[0.0, 1.0]]]))
    >>> np.round(gain[0], 12)   # the agent's y gains 1/2 (the parallel sum of 1 and 1)
    array([[0. , 0. ],
           [0. , 0.5]])
    """
    P = _positions("agents", agents)
    B, N, _ = P.shape
    Q = None if anchors is None else _positions("anchors", anchors, B)
    Z = _positions("new_agents", new_agents, B)
    R, L = _radius(radius), _torus(torus)
    J = Z.shape[1]
    lv = np.array([J] if levels is None else levels, dtype=np.intp).reshape(-1)
    if lv.size and (np.any(lv < 0) or np.any(lv > J) or np.any(np.diff(lv) < 0)):
        raise InvalidParameterError(
            f"levels must be non-decreasing integers in [0, {J}], got {levels!r}"
        )
    out = np.zeros((B, lv.size, 2 * N, 2 * N))
    step = max(1, _SLOTS // max(1, B * (N + (0 if Q is None else Q.shape[1]))))
    acc = np.zeros((B, 2 * N, 2 * N))
    start = 0
    for i, stop in enumerate(lv):
        for s in range(start, stop, step):
            acc += _gain_segment(P, Q, Z[:, s : min(s + step, stop)], R, L, rtol)
        out[:, i] = acc
        start = stop
    out = 0.5 * (out + np.swapaxes(out, -1, -2))
    return out[:, 0] if levels is None else out


def _gain_segment(P, Q, Z, R, L, rtol) -> NDArray[np.float64]:
    B, N, _ = P.shape
    e, _ = _unit_links(_wrap(Z[:, :, None, :] - P[:, None, :, :], L), R, "new agent and agent")
    ex, ey = e[..., 0], e[..., 1]  # (B, J, N)
    xx, xy, yy = ex * ex, ex * ey, ey * ey
    a, b, c = xx.sum(-1), xy.sum(-1), yy.sum(-1)  # S_j = [[a, b], [b, c]], (B, J)
    D = np.stack([np.stack([xx.sum(1), xy.sum(1)], -1), np.stack([xy.sum(1), yy.sum(1)], -1)], -2)
    if Q is not None and Q.shape[1]:
        f, _ = _unit_links(_wrap(Z[:, :, None, :] - Q[:, None, :, :], L), R, "new agent and anchor")
        a = a + np.einsum("bja,bja->bj", f[..., 0], f[..., 0])
        b = b + np.einsum("bja,bja->bj", f[..., 0], f[..., 1])
        c = c + np.einsum("bja,bja->bj", f[..., 1], f[..., 1])
    # B_j^T (2 x 2N): row 0 is -(c_k^2, c_k s_k), row 1 is -(c_k s_k, s_k^2); X_j = L_j^-1 B_j^T
    X = _whiten(a, b, c, xx, xy, yy, rtol)  # (B, J, 2, 2N)
    X = X.reshape(B, -1, 2 * N)
    gain = -np.matmul(np.swapaxes(X, -1, -2), X)
    return add_blocks(gain, D, out=gain)


def _whiten(a, b, c, xx, xy, yy, rtol) -> NDArray[np.float64]:
    """``X = L^-1 B^T`` with ``S = L L^T`` (2 x 2 Cholesky in closed form), ``S^+`` if singular.

    ``B^T`` has rows ``-(xx, xy)`` and ``-(xy, yy)`` (each over the N agents); the result
    is written straight into its final (B, J, 2, 2N) layout.
    """
    B, J, N = xx.shape
    det = a * c - b * b
    full = (a > 0) & (c > 0) & (det > rtol * a * c)
    one = np.ones_like(a)
    l11 = np.sqrt(np.where(full, a, one))
    l21 = np.where(full, b, 0.0) / l11
    l22 = np.sqrt(np.where(full, det, one) / np.where(full, a, one))
    w0 = np.where(full, -1.0 / l11, 0.0)[..., None]  # zero rows where S_j is singular
    X = np.empty((B, J, 2, 2 * N))
    np.multiply(xx, w0, out=X[:, :, 0, :N])
    np.multiply(xy, w0, out=X[:, :, 0, N:])
    # row 1: (B^T_1 - l21 X_0) / l22 = -(xy, yy) / l22 + l21 / (l11 l22) (xx, xy)
    k1 = np.where(full, l21 / (l11 * l22), 0.0)[..., None]
    k2 = np.where(full, -1.0 / l22, 0.0)[..., None]
    X[:, :, 1, :N] = xy * k2 + xx * k1
    X[:, :, 1, N:] = yy * k2 + xy * k1
    part = ~full & (a + c > 0)
    if np.any(part):  # rank one (up to rtol): keep the top eigenvector only
        ap, bp, cp = a[part], b[part], c[part]
        top = 0.5 * (ap + cp) + np.sqrt(0.25 * (ap - cp) ** 2 + bp * bp)
        v = np.where(
            (ap >= cp)[:, None],
            np.stack([top - cp, bp], -1),
            np.stack([bp, top - ap], -1),
        )
        v /= np.linalg.norm(v, axis=-1, keepdims=True) * np.sqrt(top)[:, None]
        r0 = -np.concatenate([xx[part], xy[part]], -1)
        r1 = -np.concatenate([xy[part], yy[part]], -1)
        X[part, 0] = v[:, 0:1] * r0 + v[:, 1:2] * r1
        X[part, 1] = 0.0
    return X


# ----------------------------------------------------------------- drivers


def uniform_deployments(
    n_deployments: int, counts: tuple[int, ...], size: float, rng=None
) -> tuple[NDArray[np.float64], ...]:
    """Uniform positions in ``[0, size)^2``, one spawned generator per deployment.

    Parameters
    ----------
    n_deployments : int
        B.
    counts : tuple of int
        Number of points of each kind (e.g. agents, anchors, new nodes), drawn
        in this order from each deployment's own generator.
    size : float
        Side of the square field (or torus) [m].
    rng : seed, SeedSequence or Generator
        Spawned into ``n_deployments`` children.

    Returns
    -------
    tuple of ndarray
        One array (B, count, 2) per entry of ``counts``. Deployment b does not
        depend on B: the first B' < B deployments are those of a run with B'.

    Examples
    --------
    >>> a, = uniform_deployments(3, (2,), 1.0, rng=5)
    >>> b, = uniform_deployments(2, (2,), 1.0, rng=5)
    >>> bool(np.array_equal(a[:2], b))
    True
    """
    B = integer("n_deployments", n_deployments, minimum=0)
    sz = positive("size", size, unit="m")
    children = np.random.default_rng(rng).spawn(B)
    out = tuple(np.empty((B, integer("count", n, minimum=0), 2)) for n in counts)
    for b, gen in enumerate(children):  # a loop over generators only: chunk-invariant seeding
        for arr in out:
            arr[b] = gen.uniform(0.0, sz, size=arr.shape[1:])
    return out


def _levels(name: str, values) -> NDArray[np.intp]:
    arr = np.asarray(values)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1 or not arr.size or not np.issubdtype(arr.dtype, np.integer) or np.any(arr < 0):
        raise InvalidParameterError(
            f"{name} must be a non-empty list of integers >= 0, got {values!r}"
        )
    if np.any(np.diff(arr) <= 0):
        raise InvalidParameterError(f"{name} must be strictly increasing, got {values!r}")
    return arr.astype(np.intp)


@dataclass(frozen=True)
class TrialSummary:
    """Exact mean vs a law's mean over the localizable deployments, per level.

    Attributes
    ----------
    levels : ndarray of int
        ``M~`` or ``N~``.
    exact_mean, exact_se : ndarray
        Mean exact ``Tr(F~^-1)`` [m^2] and its Monte Carlo standard error.
    law_mean : ndarray
        Mean of the law's prediction on the same deployments [m^2].
    rel_gap, rel_gap_se : ndarray
        ``(law_mean - exact_mean) / exact_mean`` and its standard error
        (delta method on the paired ratio estimator).
    n_used, n_skipped : int
        Deployments used, and skipped because their existing ``F_G`` is singular.
    """

    levels: NDArray[np.intp]
    exact_mean: NDArray[np.float64]
    exact_se: NDArray[np.float64]
    law_mean: NDArray[np.float64]
    rel_gap: NDArray[np.float64]
    rel_gap_se: NDArray[np.float64]
    n_used: int
    n_skipped: int


def _summarize(levels, exact, law, localizable) -> TrialSummary:
    E, P = exact[localizable], law[localizable]
    n = E.shape[0]
    if n < 2:
        raise InvalidParameterError(
            f"only {n} of {exact.shape[0]} deployments have a localizable existing network; "
            "increase n_deployments, the radius or the number of anchors"
        )
    em, pm = E.mean(axis=0), P.mean(axis=0)
    ratio = pm / em
    resid = P - ratio * E
    return TrialSummary(
        levels=np.asarray(levels),
        exact_mean=em,
        exact_se=E.std(axis=0, ddof=1) / math.sqrt(n),
        law_mean=pm,
        rel_gap=ratio - 1.0,
        rel_gap_se=resid.std(axis=0, ddof=1) / math.sqrt(n) / em,
        n_used=n,
        n_skipped=exact.shape[0] - n,
    )


class _Setup(NamedTuple):
    levels: NDArray[np.intp]
    N: int
    M: int
    R: float
    L: float | None
    P: NDArray[np.float64]  # (B, N, 2) existing agents
    Q: NDArray[np.float64]  # (B, M, 2) existing anchors
    X: NDArray[np.float64]  # (B, max level, 2) new nodes
    step: int
    params: dict


def _setup(
    what, n_agents, n_anchors, radius, size, levels, torus, n_deployments, rng, chunk, base=None
):
    """Validate a driver's parameters and draw its deployments (agents, anchors, new nodes)."""
    lv = _levels(what, levels)
    N = integer("n_agents", n_agents, minimum=0)
    M = integer("n_anchors", n_anchors, minimum=0)
    if N < 1:
        raise InvalidParameterError("n_agents must be >= 1")
    R = _radius(radius)
    P, Q, X = uniform_deployments(n_deployments, (N, M, int(lv[-1])), size, rng)
    if base is not None:  # one fixed existing network; the new nodes are still random
        for name, arr, n in (("base agents", P, N), ("base anchors", Q, M)):
            fixed = np.asarray(base[0] if arr is P else base[1], dtype=float).reshape(-1, 2)
            if fixed.shape[0] != n or not np.all(np.isfinite(fixed)):
                raise InvalidParameterError(
                    f"{name} must be {n} finite 2-D positions, got shape {fixed.shape}"
                )
            arr[...] = fixed
    step = chunk or max(1, _SLOTS // max(1, N * (N + M + int(lv[-1]))))
    params = dict(
        n_agents=N, n_anchors=M, radius=R, size=float(size), torus=bool(torus),
        n_deployments=P.shape[0], fixed_base=base is not None,
    )  # fmt: skip
    return _Setup(lv, N, M, R, float(size) if torus else None, P, Q, X, step, params)


@dataclass(frozen=True)
class AnchorTrials:
    """Exact traces after adding anchors, with what Theorem 2 needs to predict them.

    Attributes
    ----------
    n_new_anchors : ndarray of int, shape (K,)
        The levels ``M~``; the new anchors of level i are the first ``M~_i``
        of one sequence per deployment (common random numbers across levels).
    exact : ndarray, shape (B, K)
        Exact ``Tr(F~_G^-1)`` (unit g) [m^2]; NaN where the existing
        network is not localizable.
    eigenvalues : ndarray, shape (B, 2N)
        Eigenvalues of each existing ``F_G``.
    localizable : ndarray of bool, shape (B,)
    params : dict
        The driver's parameters.
    """

    n_new_anchors: NDArray[np.intp]
    exact: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    localizable: NDArray[np.bool_]
    params: dict = field(default_factory=dict)

    def rho(self) -> float:
        """The exact mean probability of a link: :func:`rho_torus` or :func:`rho_square`."""
        p = self.params
        return (rho_torus if p["torus"] else rho_square)(p["radius"], p["size"])

    def law(self, rho: float, g: float = 1.0) -> NDArray[np.float64]:
        """Theorem 2 on each deployment, (B, K) [m^2]; NaN where skipped."""
        lam = np.where(self.localizable[:, None], self.eigenvalues, np.nan)
        shift = 0.5 * rho * self.n_new_anchors
        return np.sum(1.0 / (lam[:, None, :] + shift[None, :, None]), axis=-1) / g

    def summary(self, rho: float | None = None, g: float = 1.0) -> TrialSummary:
        """Exact mean vs the law's mean (default ``rho``: :meth:`rho`)."""
        r = self.rho() if rho is None else rho
        return _summarize(self.n_new_anchors, self.exact / g, self.law(r, g), self.localizable)


def anchor_trials(
    n_agents: int,
    n_anchors: int,
    radius: float,
    size: float,
    n_new_anchors: ArrayLike,
    *,
    torus: bool = False,
    n_deployments: int = 100,
    rng=None,
    chunk: int | None = None,
    rtol: float = 1e-10,
    base: tuple[ArrayLike, ArrayLike] | None = None,
) -> AnchorTrials:
    """Exact Monte Carlo counterpart of Theorem 2 (adding ``M~`` random anchors).

    Parameters
    ----------
    n_agents, n_anchors : int
        N and M of the existing network.
    radius : float
        Communication radius R [m] (``inf``: every pair).
    size : float
        Side L of the square field [m].
    n_new_anchors : sequence of int
        Strictly increasing levels ``M~``.
    torus : bool
        Wrap the field into a torus (no boundary effects).
    n_deployments : int
        Number of random deployments B.
    rng : seed, SeedSequence or Generator
        Spawned into one generator per deployment (see the module notes).
    chunk : int, optional
        Deployments processed at once (memory only: results do not depend on it).
    rtol : float
        Singularity threshold of :func:`trace_inverse`.
    base : (agents, anchors), optional
        A fixed existing network, shapes (N, 2) and (M, 2) [m], used by every
        deployment (only the new anchors are random): Appendix A's law is
        claimed for any initial placement. Default: uniform random.

    Returns
    -------
    AnchorTrials
    """
    levels, N, _, R, L, P, Q, Qn, step, params = _setup(
        "n_new_anchors", n_agents, n_anchors, radius, size, n_new_anchors, torus,
        n_deployments, rng, chunk, base,
    )  # fmt: skip
    B = P.shape[0]
    exact = np.empty((B, levels.size))
    eig = np.empty((B, 2 * N))
    for s in range(0, B, step):
        sl = slice(s, s + step)
        eig[sl] = np.linalg.eigvalsh(geometry_matrices(P[sl], Q[sl], R, torus=L))
        for i, stop in enumerate(levels):
            known = np.concatenate([Q[sl], Qn[sl, :stop]], axis=1)
            exact[sl, i] = positions_traces(P[sl], known, R, torus=L, rtol=rtol)
    localizable = np.isfinite(exact[:, 0])
    exact[~localizable] = np.nan
    return AnchorTrials(levels, exact, eig, localizable, params)


@dataclass(frozen=True)
class AgentTrials:
    """Exact traces after adding agents, with what Theorem 3 needs to predict them.

    Attributes
    ----------
    n_new_agents : ndarray of int, shape (K,)
        Levels ``N~`` (the first ``N~_i`` of one sequence per deployment).
    exact : ndarray, shape (B, K)
        Exact ``Tr(S^-1)`` (unit g) [m^2], ``S`` the Schur complement of the
        enlarged ``F~_G`` onto the existing agents; NaN where skipped.
    base : ndarray, shape (B, 2N, 2N)
        Existing ``F_G``.
    gain : ndarray, shape (B, 2N, 2N)
        ``S - F_G`` at the largest level: the exact information gain.
    eigenvalues : ndarray, shape (B, 2N)
    localizable : ndarray of bool, shape (B,)
    agents : ndarray, shape (B, N, 2)
        Existing agents' positions [m] (for the structure of ``gain``).
    params : dict
    """

    n_new_agents: NDArray[np.intp]
    exact: NDArray[np.float64]
    base: NDArray[np.float64]
    gain: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    localizable: NDArray[np.bool_]
    agents: NDArray[np.float64]
    params: dict = field(default_factory=dict)

    def rho(self) -> float:
        """Mean probability of a link: 1 for full connectivity, else rho_torus / rho_square."""
        p = self.params
        return (rho_torus if p["torus"] else rho_square)(p["radius"], p["size"])

    def law(self, rho: float, g: float = 1.0) -> NDArray[np.float64]:
        """Theorem 3's trace on each deployment, (B, K) [m^2]; NaN where skipped.

        Raises
        ------
        LawNotApplicableError
            If ``rho (N + M) < N + 1``.
        """
        p = self.params
        out = np.full(self.exact.shape, np.nan)
        ok = self.localizable
        out[ok] = agent_law_trace(
            self.base[ok], p["n_agents"], p["n_anchors"], self.n_new_agents, rho, g
        )
        return out

    def corollary(self, rho: float, g: float = 1.0) -> NDArray[np.float64]:
        """The corollary's trace on each deployment, (B, K) [m^2]; NaN where skipped."""
        out = np.full(self.exact.shape, np.nan)
        ok = self.localizable
        out[ok] = agent_law_corollary(self.base[ok], self.n_new_agents, rho, g)
        return out

    def summary(
        self, rho: float | None = None, g: float = 1.0, *, kind: str = "law"
    ) -> TrialSummary:
        """Exact mean vs Theorem 3 (``kind="law"``) or its corollary (``"corollary"``)."""
        if kind not in ("law", "corollary"):
            raise InvalidParameterError(f"kind must be 'law' or 'corollary', got {kind!r}")
        r = self.rho() if rho is None else rho
        pred = self.law(r, g) if kind == "law" else self.corollary(r, g)
        return _summarize(self.n_new_agents, self.exact / g, pred, self.localizable)


def agent_trials(
    n_agents: int,
    n_anchors: int,
    radius: float,
    size: float,
    n_new_agents: ArrayLike,
    *,
    torus: bool = False,
    n_deployments: int = 100,
    rng=None,
    chunk: int | None = None,
    rtol: float = 1e-10,
    base: tuple[ArrayLike, ArrayLike] | None = None,
) -> AgentTrials:
    """Exact Monte Carlo counterpart of Theorem 3 (adding ``N~`` random agents).

    New agents measure ranges only to the existing agents and anchors within R.
    The exact quantity is the trace of the inverse of the Schur complement of
    the enlarged Fisher matrix onto the existing agents (:func:`new_agent_gain`).
    Parameters as in :func:`anchor_trials` (including ``base``, a fixed existing
    network), with ``n_new_agents`` the levels ``N~``.

    Returns
    -------
    AgentTrials
    """
    levels, N, _, R, L, P, Q, Z, step, params = _setup(
        "n_new_agents", n_agents, n_anchors, radius, size, n_new_agents, torus,
        n_deployments, rng, chunk, base,
    )  # fmt: skip
    B = P.shape[0]
    exact = np.empty((B, levels.size))
    base = np.empty((B, 2 * N, 2 * N))
    gain = np.empty((B, 2 * N, 2 * N))
    for s in range(0, B, step):
        sl = slice(s, s + step)
        F = geometry_matrices(P[sl], Q[sl], R, torus=L)
        base[sl] = F
        G = new_agent_gain(P[sl], Q[sl], Z[sl], R, torus=L, levels=levels, rtol=rtol)
        gain[sl] = G[:, -1]
        for i in range(levels.size):
            exact[sl, i] = trace_inverse(F + G[:, i], rtol=rtol)
    base_tr = trace_inverse(base, rtol=rtol)
    localizable = np.isfinite(base_tr)
    exact[~localizable] = np.nan
    return AgentTrials(levels, exact, base, gain, np.linalg.eigvalsh(base), localizable, P, params)


# ------------------------------------------------------ studies through crlb.sweep

#: Recorded in sweep stores (:mod:`crlb.sweep`): change it when the law tasks' results change.
LAW_TASK_VERSION = "1"

#: Target compute time of one sweep unit [s] (a batch of deployments, vectorized).
UNIT_SECONDS = 0.25

_FIELDS = ("square", "torus")
_TASK_PARAMETERS = ("field", "n_agents", "n_anchors", "radius", "size", "levels", "deployments")
_DIMS = {
    "exact": ("deployment", "level"),
    "law": ("deployment", "level"),
    "corollary": ("deployment", "level"),
    "eigenvalues": ("deployment", "eigenvalue"),
    "localizable": ("deployment",),
    "base": ("deployment", "row", "column"),
    "gain": ("deployment", "row", "column"),
    "agents": ("deployment", "agent", "coordinate"),
}


def _task_trials(params: Mapping[str, Any], rng, driver):
    """Run ``driver`` (anchor_trials or agent_trials) on one unit's batch of deployments."""
    field_ = params["field"]
    if field_ not in _FIELDS:
        raise InvalidParameterError(f"field must be 'square' or 'torus', got {field_!r}")
    levels = [int(v) for v in str(params["levels"]).split(",")]
    return driver(
        params["n_agents"],
        params["n_anchors"],
        float(params["radius"]),  # "inf": every pair is linked
        params["size"],
        levels,
        torus=field_ == "torus",
        n_deployments=params["deployments"],
        rng=rng,
    )


@sweep_task("crlb.montecarlo:anchor_law_task")
def anchor_law_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, NDArray]:
    """One unit of an anchor-law study: a batch of deployments, exact traces and Theorem 2.

    A task of :func:`crlb.sweep.run_sweep` (see :func:`law_study`, which builds
    its grid): :func:`anchor_trials` on ``params["deployments"]`` deployments
    drawn from ``rng``, every level on the same deployments.

    Parameters
    ----------
    params : mapping
        ``field`` ("square" or "torus"), ``n_agents``, ``n_anchors``,
        ``radius`` [m] (a number, or the string "inf"), ``size`` [m],
        ``levels`` (the ``M~`` as a comma-separated string, e.g. "30,100"),
        ``deployments`` (the batch size b).
    rng : numpy.random.Generator
        Spawned into one generator per deployment.

    Returns
    -------
    dict
        ``exact`` (b, K) [m^2] (NaN where skipped), ``law`` (b, K) [m^2]
        (Theorem 2 at ``rho_torus`` or ``rho_square``), ``eigenvalues``
        (b, 2N) of the existing ``F_G``, ``localizable`` (b,), unit g.
    """
    t = _task_trials(params, rng, anchor_trials)
    return {
        "exact": t.exact,
        "law": t.law(t.rho()),
        "eigenvalues": t.eigenvalues,
        "localizable": t.localizable,
    }


@sweep_task("crlb.montecarlo:agent_law_task")
def agent_law_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, NDArray]:
    """One unit of an agent-law study: a batch of deployments, exact traces and Theorem 3.

    As :func:`anchor_law_task` with :func:`agent_trials` (``levels`` are the
    ``N~``). Returns ``exact``, ``law`` (Theorem 3 at ``rho_torus`` or
    ``rho_square``; NaN where :class:`~crlb.scaling.LawNotApplicableError`
    says it does not apply), ``corollary``, ``eigenvalues``, ``localizable``,
    and ``base`` (b, 2N, 2N), ``gain`` (b, 2N, 2N) at the largest level and
    ``agents`` (b, N, 2) [m] (the fields of :class:`AgentTrials`).
    """
    t = _task_trials(params, rng, agent_trials)
    rho = t.rho()
    try:
        law = t.law(rho)
    except LawNotApplicableError:  # a property of the point, not of a deployment
        law = np.full(t.exact.shape, np.nan)
    return {
        "exact": t.exact,
        "law": law,
        "corollary": t.corollary(rho),
        "eigenvalues": t.eigenvalues,
        "localizable": t.localizable,
        "base": t.base,
        "gain": t.gain,
        "agents": t.agents,
    }


anchor_law_task.sweep_parameters = _TASK_PARAMETERS  # type: ignore[attr-defined]
agent_law_task.sweep_parameters = _TASK_PARAMETERS  # type: ignore[attr-defined]

_KINDS = {"anchors": anchor_law_task, "agents": agent_law_task}


def _seconds_per_deployment(kind: str, N: int, M: int, levels: NDArray[np.intp]) -> float:
    """A fixed cost model of one deployment [s] (measured once; it sets the batch size only,
    so it must not depend on the machine: results depend on the batch size)."""
    dense = 1e-5 + 2e-9 * levels.size * (2 * N) ** 3  # its generator; a Cholesky trace a level
    if kind == "anchors":  # links of every agent to the agents and the known nodes
        return 1.5e-8 * N * (N + M + int(levels.sum())) + dense
    top = int(levels[-1])  # the new agents' links, and a (2N, 2N) product per new agent
    return 6.4e-9 * N * N * top + 1.5e-7 * top * (N + M) + dense


def _batch(kind: str, cases, levels, n_deployments: int, per_unit: int | None) -> int:
    if per_unit is not None:
        return integer("deployments_per_unit", per_unit, minimum=0) or 1
    cost = max(_seconds_per_deployment(kind, c["n_agents"], c["n_anchors"], levels) for c in cases)
    target = max(1, int(UNIT_SECONDS / cost))
    units = math.ceil(n_deployments / target)
    return math.ceil(n_deployments / units)  # equal units, fewer than `units` deployments wasted


def _case(i: int, case: Mapping[str, Any]) -> dict[str, Any]:
    known, required = {"n_agents", "n_anchors", "radius", "size", "torus"}, {"n_agents", "radius"}
    if not isinstance(case, Mapping) or set(case) - known or (required | {"size"}) - set(case):
        raise InvalidParameterError(
            f"cases[{i}] must be a dict with n_agents, radius, size and optionally n_anchors "
            f"(default 0) and torus (default False), got {case!r}"
        )
    N = integer(f"cases[{i}]['n_agents']", case["n_agents"], minimum=0)
    if N < 1:
        raise InvalidParameterError(f"cases[{i}]['n_agents'] must be >= 1, got {N}")
    size = positive(f"cases[{i}]['size']", case["size"], unit="m")
    return {
        "n_agents": N,
        "n_anchors": integer(f"cases[{i}]['n_anchors']", case.get("n_anchors", 0), minimum=0),
        "radius": _radius(case["radius"]),
        "size": size,
        "torus": bool(case.get("torus", False)),
    }


def law_study(
    kind: str,
    cases: Sequence[Mapping[str, Any]],
    levels: ArrayLike,
    *,
    n_deployments: int = 100,
    seed: int | None = 0,
    deployments_per_unit: int | None = None,
    **sweep_kw: Any,
) -> list[AnchorTrials] | list[AgentTrials]:
    r"""Exact Monte Carlo of Theorem 2 or 3 at several parameter points, through crlb.sweep.

    Each case is a grid point of :func:`crlb.sweep.run_sweep` with the task
    :func:`anchor_law_task` or :func:`agent_law_task`; a unit is a batch of
    ``deployments_per_unit`` deployments evaluated at every level. The sweep
    uses common random numbers, so every case and every level sees the same
    deployments (the same agents, anchors and new nodes, up to their counts),
    and the results are identical for any ``workers``, ``scheduler`` or
    ``chunk_size``; with ``store=DIR`` a study resumes where it stopped.

    Parameters
    ----------
    kind : {"anchors", "agents"}
        Theorem 2 (new anchors, :class:`AnchorTrials`) or Theorem 3 (new
        agents, :class:`AgentTrials`).
    cases : sequence of dict
        ``n_agents``, ``n_anchors`` (default 0), ``radius`` [m] (``inf``:
        full connectivity), ``size`` [m], ``torus`` (default False).
    levels : sequence of int
        Strictly increasing ``M~`` or ``N~``.
    n_deployments : int
        Deployments B per case.
    seed : int or None
        Root seed of the sweep.
    deployments_per_unit : int, optional
        Batch size of a unit. Default: from a fixed cost model, about
        :data:`UNIT_SECONDS` of work, adjusted so that the units are of equal
        size and cover B with fewer than one deployment per unit to spare.
    **sweep_kw
        ``workers`` (default: every core; pass 1 for small studies, which
        do not repay starting processes), ``scheduler``, ``store``,
        ``chunk_size``, ``quiet``, ``overwrite`` of :func:`crlb.sweep.run_sweep`.

    Returns
    -------
    list of AnchorTrials or AgentTrials
        One per case, in order, each with the first B deployments; ``params``
        also records ``seed`` and ``deployments_per_unit``.

    Raises
    ------
    InvalidParameterError
        Bad kind, case, levels or sweep option.
    crlb.sweep.SweepError
        A unit failed (the message names the case, the replicate and the seed).

    Notes
    -----
    Deployment ``d`` is deployment ``d mod b`` of replicate ``d // b`` (b the
    batch size), whose generator is ``unit_seed(point, d // b, seed=seed,
    common_random_numbers=True)`` spawned into b children. The results
    therefore depend on the seed, the parameters, B and b: changing B may
    change b and with it every deployment (pass ``deployments_per_unit`` to
    keep them when extending a study). Cases whose output shapes differ (other
    ``N``) or whose radius is infinite run as separate sweeps (in
    subdirectories ``group<i>`` of a store).

    Examples
    --------
    >>> s = law_study("anchors", [{"n_agents": 8, "n_anchors": 3, "radius": 0.5, "size": 1.0,
    ...                            "torus": True}], [0, 40], n_deployments=12, workers=1)
    >>> t = s[0]
    >>> t.exact.shape, bool(t.summary().exact_mean[1] < t.summary().exact_mean[0])
    ((12, 2), True)
    """
    from pathlib import Path

    from crlb.sweep import run_sweep

    if kind not in _KINDS:
        raise InvalidParameterError(f"kind must be 'anchors' or 'agents', got {kind!r}")
    what = "n_new_anchors" if kind == "anchors" else "n_new_agents"
    lv = _levels(what, levels)
    if isinstance(cases, Mapping) or not isinstance(cases, Sequence) or not cases:
        raise InvalidParameterError(f"cases must be a non-empty list of dicts, got {cases!r}")
    cs = [_case(i, c) for i, c in enumerate(cases)]
    B = integer("n_deployments", n_deployments, minimum=0)
    if B < 2:
        raise InvalidParameterError(f"n_deployments must be >= 2 (for a standard error), got {B}")
    b = _batch(kind, cs, lv, B, deployments_per_unit)
    groups: dict[tuple[int, bool], list[int]] = {}
    for i, c in enumerate(cs):
        groups.setdefault((c["n_agents"], math.isinf(c["radius"])), []).append(i)
    store = sweep_kw.pop("store", None)
    out: list[Any] = [None] * len(cs)
    for g, idx in enumerate(groups.values()):
        grid = [
            {
                "field": "torus" if cs[i]["torus"] else "square",
                "n_agents": cs[i]["n_agents"],
                "n_anchors": cs[i]["n_anchors"],
                "radius": "inf" if math.isinf(cs[i]["radius"]) else cs[i]["radius"],
                "size": cs[i]["size"],
                "levels": ",".join(str(int(v)) for v in lv),
                "deployments": b,
            }
            for i in idx
        ]
        where = None if store is None else Path(store) / (f"group{g}" if len(groups) > 1 else "")
        ds = run_sweep(
            _KINDS[kind],
            grid,
            replicates=math.ceil(B / b),
            seed=seed,
            store=where,
            version=LAW_TASK_VERSION,
            dims={k: v for k, v in _DIMS.items() if kind == "agents" or k in _ANCHOR_OUTPUTS},
            common_random_numbers=True,
            **sweep_kw,
        )
        for j, i in enumerate(idx):
            out[i] = _trials(kind, ds, j, lv, cs[i], B, b, ds.attrs["sweep_seed"])
    return out


_ANCHOR_OUTPUTS = ("exact", "law", "eigenvalues", "localizable")


def _trials(kind, ds, j: int, levels, case, B: int, b: int, seed: str):
    """The Trials object of grid point ``j`` of a law sweep: its first B deployments."""

    def get(name: str) -> NDArray:
        a = ds[name].values[j]  # (replicate, deployment, ...)
        return np.ascontiguousarray(a.reshape(-1, *a.shape[2:])[:B])

    params = dict(case, n_deployments=B, fixed_base=False, seed=seed, deployments_per_unit=b)
    if kind == "anchors":
        return AnchorTrials(levels, get("exact"), get("eigenvalues"), get("localizable"), params)
    return AgentTrials(
        levels,
        get("exact"),
        get("base"),
        get("gain"),
        get("eigenvalues"),
        get("localizable"),
        get("agents"),
        params,
    )
