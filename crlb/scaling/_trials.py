r"""Exact Monte Carlo counterparts of the scaling laws, batched over deployments.

The laws of :mod:`crlb.scaling` replace random sums by their means. This
module computes the exact quantities they approximate on many random
deployments at once, with numpy broadcasting over deployments and links (no
Python loop over either):

* :func:`~crlb.scaling.geometry_matrices` -- ``F_G`` of a stack of 2-D
  range-only deployments, shape (B, 2N, 2N); :func:`~crlb.scaling.link_blocks`
  -- the per-agent 2 x 2 blocks that anchors add;
* :func:`~crlb.scaling.trace_inverse` -- ``Tr(F^-1)`` of a stack of matrices
  by Cholesky (``inf`` for a singular one, never a number from an ill-posed
  problem); :func:`~crlb.scaling.positions_traces` -- the same straight from
  positions, each ``F_G`` assembled inside the compiled kernel;
* :func:`new_agent_gain` -- the exact information that new agents, measuring
  only to the existing nodes, bring to the existing agents: the Schur
  complement of the enlarged Fisher matrix onto the existing agents, minus
  ``F_G``;
* :func:`anchor_trials` and :func:`agent_trials` -- batched drivers that draw
  deployments, add ``M~`` anchors or ``N~`` agents, and return the exact
  traces next to what the laws predict on the same deployments;
* :func:`~crlb.scaling.law_study` -- the same studies, at several parameter
  points, through :func:`crlb.sweep.run_sweep` (module ``_study``).

Seeding and the sweep engine
    Each driver is a pure function ``(parameters, rng) -> arrays``: the
    generator made from ``rng`` is spawned into one child per deployment
    (:meth:`numpy.random.Generator.spawn`), and deployment ``b`` draws its
    agents, then its anchors, then its new nodes from child ``b`` only. The
    results therefore do not depend on ``chunk`` (the batch size), and the same
    ``rng`` gives the same base deployments to :func:`anchor_trials` and
    :func:`agent_trials`. A driver call on a batch of deployments is one unit
    of a :func:`~crlb.scaling.law_study` sweep: the unit's generator comes from
    :func:`crlb.sweep.unit_seed` with common random numbers, so every case and
    every level of a study sees the same deployments. (The paper checks and
    figures moved from direct driver calls with ``rng=SEED`` to
    :func:`~crlb.scaling.law_study` with ``seed=SEED``: their Monte Carlo numbers changed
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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.torus import min_image
from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError
from crlb.linalg import DEFAULT_RTOL

from ._coverage import allowance_from_terms, anchor_coverage, jensen_terms, rho_field
from ._deployments import (
    _SLOTS,
    _positions,
    _radius,
    _torus,
    _unit_links,
    add_blocks,
    geometry_matrices,
    uniform_deployments,
)
from ._fields import Field
from ._laws import agent_law_corollary, agent_law_trace
from ._pencil import law_spectrum
from ._traces import positions_traces, trace_inverse

__all__ = [
    "AgentTrials",
    "AnchorTrials",
    "TrialSummary",
    "agent_trials",
    "anchor_trials",
    "new_agent_gain",
]

# -------------------------------------------------------------- new agents


def new_agent_gain(
    agents: ArrayLike,
    anchors: ArrayLike | None,
    new_agents: ArrayLike,
    radius: float = math.inf,
    *,
    torus: float | None = None,
    levels: ArrayLike | None = None,
    rtol: float = DEFAULT_RTOL,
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
        ``S_j`` is rank-deficient when a coordinate of the new agent is not
        identifiable by the rule of :mod:`crlb.linalg`: for a 2 x 2 matrix,
        ``S_xx [S^{-1}]_xx = S_xx S_yy / det S > 1/rtol``.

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


def _gain_segment(P, Q, Z, R, L, rtol, weights=None) -> NDArray[np.float64]:
    """``sum_j C_j`` over the new agents Z (B, J, 2), or ``sum_j weights_j C_j`` (B, J)."""
    B, N, _ = P.shape
    e, _ = _unit_links(min_image(Z[:, :, None, :] - P[:, None, :, :], L), R, "new agent and agent")
    ex, ey = e[..., 0], e[..., 1]  # (B, J, N)
    xx, xy, yy = ex * ex, ex * ey, ey * ey
    a, b, c = xx.sum(-1), xy.sum(-1), yy.sum(-1)  # S_j = [[a, b], [b, c]], (B, J)
    if Q is not None and Q.shape[1]:
        f, _ = _unit_links(
            min_image(Z[:, :, None, :] - Q[:, None, :, :], L), R, "new agent and anchor"
        )
        a = a + np.einsum("bja,bja->bj", f[..., 0], f[..., 0])
        b = b + np.einsum("bja,bja->bj", f[..., 0], f[..., 1])
        c = c + np.einsum("bja,bja->bj", f[..., 1], f[..., 1])
    # B_j^T (2 x 2N): row 0 is -(c_k^2, c_k s_k), row 1 is -(c_k s_k, s_k^2); X_j = L_j^-1 B_j^T
    X = _whiten(a, b, c, xx, xy, yy, rtol)  # (B, J, 2, 2N)
    if weights is not None:  # C_j = D_j - X_j^T X_j: D_j scales by w_j, X_j by sqrt(w_j)
        X *= np.sqrt(weights)[..., None, None]
        xx, xy, yy = (v * weights[..., None] for v in (xx, xy, yy))
    D = np.stack([np.stack([xx.sum(1), xy.sum(1)], -1), np.stack([xy.sum(1), yy.sum(1)], -1)], -2)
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
    full = (a > 0) & (c > 0) & (det >= rtol * a * c)  # a c / det <= 1 / rtol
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


@dataclass(frozen=True, eq=False)
class TrialSummary:
    """Exact mean vs a law's mean over the localizable deployments, per level.

    Compares and hashes by identity; the array fields are read-only.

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

    def __post_init__(self) -> None:
        freeze_arrays(self)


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


class _Trials:
    """What both trial results share: read-only arrays and the field's link probability."""

    params: dict

    def __post_init__(self) -> None:
        freeze_arrays(self)

    def field(self) -> Field:
        """The deployment field (:class:`Field`)."""
        p = self.params
        spec = p.get("field", "torus" if p["torus"] else "square")
        return Field.from_spec(spec, p["size"])

    def rho(self) -> float:
        """The exact mean probability of a link: :func:`rho_torus`, :func:`rho_square` or
        :func:`rho_field` at the field's radius (1 for full connectivity)."""
        return rho_field(self.params["radius"], self.field())


class _Setup(NamedTuple):
    field: Field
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
    f = _field_of(size, torus)
    P, Q, X = uniform_deployments(n_deployments, (N, M, int(lv[-1])), f.size, rng, field=f)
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
        n_agents=N, n_anchors=M, radius=R, size=f.size, torus=f.is_torus,
        n_deployments=P.shape[0], fixed_base=base is not None,
    )  # fmt: skip
    if f.kind not in ("square", "torus"):
        params["field"] = f.spec()[0]
    return _Setup(f, lv, N, M, R, f.size if f.is_torus else None, P, Q, X, step, params)


def _field_of(size, torus) -> Field:
    """The deployment field of a driver: ``size`` a :class:`Field`, or the square/torus side."""
    if isinstance(size, Field):
        if torus:
            raise InvalidParameterError(
                "torus=True with a Field: pass Field.torus(L) as the field instead", param="torus"
            )
        return size
    return Field.torus(size) if torus else Field.square(size)


@dataclass(frozen=True, eq=False)
class AnchorTrials(_Trials):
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
    bounded : ndarray, shape (B, K), or None
        The bounded-field law :func:`bounded_anchor_law` on each deployment
        (unit g) [m^2], when the driver ran with ``bounded=True``.
    jensen : ndarray, shape (B, 2), or None
        Per deployment, ``sum_k Q_k`` and ``sum_k Tr(Phi_k^-1)`` of
        :func:`anchor_law_allowance` (with ``bounded=True``).
    """

    n_new_anchors: NDArray[np.intp]
    exact: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    localizable: NDArray[np.bool_]
    params: dict = field(default_factory=dict)
    bounded: NDArray[np.float64] | None = None
    jensen: NDArray[np.float64] | None = None

    def law(self, rho: float, g: float = 1.0) -> NDArray[np.float64]:
        """Theorem 2 on each deployment, (B, K) [m^2]; NaN where skipped."""
        lam = np.where(self.localizable[:, None], self.eigenvalues, np.nan)
        shift = 0.5 * rho * self.n_new_anchors
        return np.sum(1.0 / (lam[:, None, :] + shift[None, :, None]), axis=-1) / g

    def bounded_law(self, g: float = 1.0) -> NDArray[np.float64]:
        """The bounded-field law on each deployment, (B, K) [m^2]; NaN where skipped."""
        if self.bounded is None:
            raise InvalidParameterError(
                "these trials have no bounded-field law: run them with bounded=True"
            )
        return np.where(self.localizable[:, None], self.bounded, np.nan) / g

    def allowance(self) -> NDArray[np.float64]:
        """The Jensen allowance of the bounded law at each level, pooled over the localizable
        deployments (:func:`anchor_law_allowance`); NaN at ``M~ = 0``."""
        if self.jensen is None:
            raise InvalidParameterError("these trials have no Jensen terms: run with bounded=True")
        q, tr = self.jensen[self.localizable].sum(axis=0)
        m = self.n_new_anchors.astype(float)
        out = np.full(m.shape, np.nan)
        out[m > 0] = allowance_from_terms(float(q / tr), m[m > 0])
        return out

    def summary(
        self, rho: float | None = None, g: float = 1.0, *, kind: str = "law"
    ) -> TrialSummary:
        """Exact mean vs Theorem 2 (``kind="law"``, default ``rho``: :meth:`rho`) or the
        bounded-field law (``"bounded"``)."""
        if kind not in ("law", "bounded"):
            raise InvalidParameterError(f"kind must be 'law' or 'bounded', got {kind!r}")
        r = self.rho() if rho is None else rho
        pred = self.law(r, g) if kind == "law" else self.bounded_law(g)
        return _summarize(self.n_new_anchors, self.exact / g, pred, self.localizable)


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
    rtol: float = DEFAULT_RTOL,
    base: tuple[ArrayLike, ArrayLike] | None = None,
    bounded: bool = False,
) -> AnchorTrials:
    """Exact Monte Carlo counterpart of Theorem 2 (adding ``M~`` random anchors).

    Parameters
    ----------
    n_agents, n_anchors : int
        N and M of the existing network.
    radius : float
        Communication radius R [m] (``inf``: every pair).
    size : float or Field
        Side L of the square field [m], or the field itself (:class:`Field`:
        a rectangle, any simple polygon, the torus).
    n_new_anchors : sequence of int
        Strictly increasing levels ``M~``.
    torus : bool
        Wrap the square field into a torus (no boundary effects).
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
    bounded : bool
        Also evaluate the bounded-field law (:func:`bounded_anchor_law`) and
        its Jensen terms on every deployment.

    Returns
    -------
    AnchorTrials
    """
    f, levels, N, _, R, L, P, Q, Qn, step, params = _setup(
        "n_new_anchors", n_agents, n_anchors, radius, size, n_new_anchors, torus,
        n_deployments, rng, chunk, base,
    )  # fmt: skip
    B = P.shape[0]
    exact = np.empty((B, levels.size))
    eig = np.empty((B, 2 * N))
    law = np.empty((B, levels.size)) if bounded else None
    jensen = np.empty((B, 2)) if bounded else None
    for s in range(0, B, step):
        sl = slice(s, s + step)
        F = geometry_matrices(P[sl], Q[sl], R, torus=L)
        eig[sl] = np.linalg.eigvalsh(F)
        if bounded:
            law[sl] = law_spectrum(F, anchor_coverage(P[sl], R, f), rtol=rtol).trace(levels)
            jensen[sl] = np.stack([v.sum(axis=-1) for v in jensen_terms(P[sl], R, f)], -1)
        for i, stop in enumerate(levels):
            known = np.concatenate([Q[sl], Qn[sl, :stop]], axis=1)
            exact[sl, i] = positions_traces(P[sl], known, R, torus=L, rtol=rtol)
    localizable = np.isfinite(exact[:, 0])
    exact[~localizable] = np.nan
    return AnchorTrials(levels, exact, eig, localizable, params, law, jensen)


@dataclass(frozen=True, eq=False)
class AgentTrials(_Trials):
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
    increment : ndarray, shape (B, 2N, 2N), or None
        ``Gamma`` of :func:`agent_increment` on each localizable deployment
        (with ``bounded=True``; NaN elsewhere): the expected gain per new agent.
    bounded : ndarray, shape (B, K), or None
        The finite-radius law :func:`bounded_agent_law` (unit g) [m^2].
    anchors : ndarray, shape (B, M, 2), or None
        Existing anchors' positions [m] (with ``bounded=True``: what the
        increment of one new agent depends on besides ``agents``).
    """

    n_new_agents: NDArray[np.intp]
    exact: NDArray[np.float64]
    base: NDArray[np.float64]
    gain: NDArray[np.float64]
    eigenvalues: NDArray[np.float64]
    localizable: NDArray[np.bool_]
    agents: NDArray[np.float64]
    params: dict = field(default_factory=dict)
    increment: NDArray[np.float64] | None = None
    bounded: NDArray[np.float64] | None = None
    anchors: NDArray[np.float64] | None = None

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

    def bounded_law(self, g: float = 1.0) -> NDArray[np.float64]:
        """The finite-radius law on each deployment, (B, K) [m^2]; NaN where skipped."""
        if self.bounded is None:
            raise InvalidParameterError(
                "these trials have no finite-radius law: run them with bounded=True"
            )
        return np.where(self.localizable[:, None], self.bounded, np.nan) / g

    def summary(
        self, rho: float | None = None, g: float = 1.0, *, kind: str = "law"
    ) -> TrialSummary:
        """Exact mean vs Theorem 3 (``kind="law"``), its corollary (``"corollary"``) or the
        finite-radius law (``"bounded"``)."""
        if kind not in ("law", "corollary", "bounded"):
            raise InvalidParameterError(
                f"kind must be 'law', 'corollary' or 'bounded', got {kind!r}"
            )
        if kind == "bounded":
            pred = self.bounded_law(g)
        else:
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
    rtol: float = DEFAULT_RTOL,
    base: tuple[ArrayLike, ArrayLike] | None = None,
    bounded: bool = False,
) -> AgentTrials:
    """Exact Monte Carlo counterpart of Theorem 3 (adding ``N~`` random agents).

    New agents measure ranges only to the existing agents and anchors within R.
    The exact quantity is the trace of the inverse of the Schur complement of
    the enlarged Fisher matrix onto the existing agents (:func:`new_agent_gain`).
    Parameters as in :func:`anchor_trials` (including ``base``, a fixed existing
    network, and ``size`` a :class:`Field`), with ``n_new_agents`` the levels
    ``N~``; ``bounded=True`` also computes :func:`agent_increment` and the
    finite-radius law on every localizable deployment (a quadrature, ~0.1-1 s
    each; NaN elsewhere).

    Returns
    -------
    AgentTrials
    """
    f, levels, N, _, R, L, P, Q, Z, step, params = _setup(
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
    inc = law = None
    if bounded:
        from ._increment import agent_increment  # (it imports this module)

        inc = np.full(base.shape, np.nan)  # only where the existing network is localizable
        law = np.full(exact.shape, np.nan)
        if localizable.any():
            ok = localizable
            inc[ok] = agent_increment(P[ok], Q[ok], R, f, rtol=rtol)
            law[ok] = law_spectrum(base[ok], inc[ok], rtol=rtol).trace(levels)
    eig = np.linalg.eigvalsh(base)
    anchors = Q if bounded else None
    return AgentTrials(levels, exact, base, gain, eig, localizable, P, params, inc, law, anchors)
