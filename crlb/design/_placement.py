r"""Where to put anchors: greedy placement from candidate sites, and bound maps.

Two planning tools beyond the paper, both for range measurements in 2-D.

:func:`bound_map` answers "how well is a device localized *here*?" for a
given anchor layout: for every point of a grid, the CRLB RMSE of a single
agent placed there that ranges to every anchor within ``radius`` and,
optionally, to static cooperating devices. The map is ``inf`` exactly where
the agent is not localizable (fewer than two links, or all its links
collinear with it). :func:`crlb.plotting.plot_bound_map` draws it as a heat
map in metres with the anchors and the target contour.

:func:`greedy_placement` chooses ``K`` anchor sites out of a list of candidates,
one at a time, each time the site that most improves an objective of the
network's Fisher matrix ``F``: the total bound ``trace(F^{-1})``, the worst
agent's RMSE bound, or ``log det F`` (D-optimal). An anchor at site ``s``
adds ``g u_ks u_ks^T`` to agent ``k``'s diagonal block for every agent
within reach, a term ``U_s U_s^T`` of rank ``n_s`` (the agents it reaches),
so every candidate is scored by the Woodbury identity from one factorization
of ``F`` per step, vectorized over the candidates (no refactorization per
candidate).

>>> import numpy as np
>>> from crlb.design import bound_map, greedy_placement
>>> anchors = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
>>> x = y = np.linspace(0.5, 9.5, 4)
>>> rmse = bound_map(x, y, anchors, radius=12.0, noise=1.0)  # g = 1 / m^2
>>> rmse.shape, bool(np.isfinite(rmse).all())
((4, 4), True)
>>> agents = np.array([[2.0, 2.0], [8.0, 3.0], [5.0, 8.0]])
>>> sites = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0], [5.0, 5.0]])
>>> p = greedy_placement(agents, sites, 3, radius=9.0, objective="trace")
>>> len(p.chosen), bool(np.all(np.diff(p.objective[np.isfinite(p.objective)]) <= 0))
(3, True)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import networkx as nx
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from crlb._lib.frozen import freeze_arrays
from crlb._lib.torus import min_image, torus_side
from crlb._lib.validate import integer, positions_2d, positive
from crlb.bounds import PositionBounds, position_bounds
from crlb.errors import InvalidParameterError
from crlb.fisher import add_diagonal_blocks, geometry_matrix
from crlb.information import fisher_information
from crlb.linalg import DEFAULT_RTOL, check_rtol, dense_inverse, nullity
from crlb.noise import NoiseModel

__all__ = [
    "OBJECTIVES",
    "Placement",
    "bound_at",
    "bound_map",
    "deployment_graph",
    "greedy_placement",
    "placement_objective",
]

OBJECTIVES = {
    "trace": "trace(F^-1) [m^2], the bound on the network's sum of squared errors",
    "worst": "max_k RMSE_k [m], the worst agent's RMSE bound",
    "logdet": "-log det F [log m^2] (D-optimal design; minimized, i.e. log det F maximized)",
}

_GUARANTEE = {
    "logdet": (
        "log det F is monotone submodular in the chosen set once F is nonsingular, so the "
        "greedy's gain in log det is at least (1 - 1/e) of the best K-subset's gain "
        "(Nemhauser, Wolsey and Fisher 1978)"
    ),
    "trace": (
        "no approximation guarantee: trace(F^-1) (A-optimality) is monotone but not "
        "supermodular in general"
    ),
    "worst": "no approximation guarantee: the worst-agent bound is not supermodular",
}


def _points(name: str, value, *, allow_empty: bool = True) -> NDArray[np.float64]:
    P = positions_2d(name, value)
    if not allow_empty and len(P) == 0:
        raise InvalidParameterError(f"{name} must hold at least one position")
    return P


def _g(noise) -> float:
    """g [1/m^2] from a noise model or a positive number (g itself)."""
    if isinstance(noise, NoiseModel):
        return fisher_information(noise)
    return positive("noise (g in 1/m^2)", noise)


def deployment_graph(
    agent_positions: ArrayLike,
    anchor_positions: ArrayLike | None,
    radius: float,
    *,
    torus: float | None = None,
    agent_edges: Sequence[tuple[int, int]] | None = None,
) -> nx.Graph:
    """A range network of given positions: links between nodes within ``radius``.

    Parameters
    ----------
    agent_positions : array_like, shape (N, 2)
        Agent positions [m] (nodes ``0..N-1``).
    anchor_positions : array_like, shape (M, 2), optional
        Anchor positions [m] (nodes ``N..N+M-1``, ``anchor=True``).
    radius : float
        Communication radius R [m]: pairs at distance <= R are linked.
    torus : float, optional
        Side of a square torus [m] (minimum-image distances; the graph
        attribute ``torus``); positions are taken modulo it.
    agent_edges : sequence of (i, j), optional
        Agent-agent links to use instead of every pair within ``radius``.

    Returns
    -------
    networkx.Graph

    Examples
    --------
    >>> G = deployment_graph([[0.0, 0.0], [1.0, 0.0]], [[0.0, 1.0]], radius=1.2)
    >>> sorted(G.edges)
    [(0, 1), (0, 2)]
    """
    A = _points("agent_positions", agent_positions, allow_empty=False)
    B = _points("anchor_positions", anchor_positions)
    R = positive("radius", radius, unit="m")
    box = torus_side(torus)
    N = len(A)
    P = np.vstack([A, B])
    if box is not None:
        P = np.mod(P, box)
    tree = cKDTree(P, boxsize=box)
    pairs = tree.query_pairs(R, output_type="ndarray")
    pairs = pairs[(pairs[:, 0] < N) & (pairs[:, 1] >= N)]  # agent-anchor links
    if agent_edges is None:
        aa = cKDTree(P[:N], boxsize=box).query_pairs(R, output_type="ndarray")
    else:
        aa = np.asarray(agent_edges, dtype=np.intp).reshape(-1, 2)
        if aa.size and (aa.min() < 0 or aa.max() >= N):
            raise InvalidParameterError(
                f"agent_edges must index agents 0..{N - 1}, got an edge with {aa.max()}"
            )
    G = nx.Graph(radius=R)
    if box is not None:
        G.graph["torus"] = box
    G.add_nodes_from((i, {"pos": tuple(P[i].tolist())}) for i in range(N))
    G.add_nodes_from((i, {"pos": tuple(P[i].tolist()), "anchor": True}) for i in range(N, len(P)))
    G.add_edges_from(aa.tolist())
    G.add_edges_from(pairs.tolist())
    return G


# ---------------------------------------------------------------------------
# Bound map
# ---------------------------------------------------------------------------


def _reference_weights(
    points: NDArray[np.float64],
    refs: NDArray[np.float64],
    cov: NDArray[np.float64],
    g: float,
    R: float,
    box: float | None,
):
    """Per (point, reference) link weight w and unit direction u; w = 0 beyond reach."""
    diff = min_image(points[:, None, :] - refs[None, :, :], box)  # (P, A, 2)
    dist = np.hypot(diff[..., 0], diff[..., 1])
    reach = (dist <= R) & (dist > 0)  # a point exactly on a reference: no direction, skipped
    u = np.where(reach[..., None], diff / np.where(reach, dist, 1.0)[..., None], 0.0)
    if cov is None:
        w = np.where(reach, g, 0.0)
    else:  # uncertain reference: effective variance 1/g + u^T Sigma u (Schur complement)
        var = 1.0 / g + np.einsum("pai,aij,paj->pa", u, cov, u)
        w = np.where(reach, 1.0 / var, 0.0)
    return w, u


def _cooperator_cov(cov, n: int) -> NDArray[np.float64] | None:
    if cov is None:
        return None
    C = np.asarray(cov, dtype=float)
    if C.ndim == 0:
        C = np.full(n, float(C))
    if C.ndim == 1:  # one std per cooperator [m], isotropic
        if C.shape != (n,) or np.any(~np.isfinite(C)) or np.any(C < 0):
            raise InvalidParameterError(
                f"cooperator_std must be >= 0 [m], one per cooperator ({n}), got {cov!r}"
            )
        return C[:, None, None] ** 2 * np.eye(2)
    if C.shape != (n, 2, 2) or not np.all(np.isfinite(C)):
        raise InvalidParameterError(
            f"cooperator_std must be a std [m], one per cooperator, or covariances of shape "
            f"({n}, 2, 2) [m^2], got shape {C.shape}"
        )
    if np.any(np.linalg.eigvalsh(0.5 * (C + C.transpose(0, 2, 1)))[:, 0] < 0):
        raise InvalidParameterError("cooperator covariances must be positive semidefinite")
    return C


def bound_at(
    points: ArrayLike,
    anchors: ArrayLike,
    *,
    radius: float,
    noise: NoiseModel | float,
    cooperators: ArrayLike | None = None,
    cooperator_std: ArrayLike | None = None,
    torus: float | None = None,
    rtol: float = DEFAULT_RTOL,
) -> NDArray[np.float64]:
    r"""CRLB RMSE [m] of a single agent at each of ``points`` (inf where not localizable).

    Parameters
    ----------
    points : array_like, shape (P, 2)
        Candidate agent positions [m].
    anchors : array_like, shape (A, 2)
        Anchor positions [m].
    radius : float
        Communication radius R [m].
    noise : NoiseModel or float
        Ranging noise (``g`` from :func:`crlb.fisher_information`), or ``g``
        itself [1/m^2].
    cooperators : array_like, shape (C, 2), optional
        Static cooperating devices the agent also ranges to (same noise).
    cooperator_std : float, array_like (C,) or (C, 2, 2), optional
        Uncertainty of the cooperators' positions: a std [m] (isotropic) or
        covariances [m^2]. Omitted: their positions are known (they act as
        anchors).
    torus : float, optional
        Side of a square torus [m] (minimum-image distances).
    rtol : float
        Localizability threshold, as in :func:`crlb.position_bounds`: the
        agent is localizable when ``det F / (F_xx F_yy) >= rtol``.

    Returns
    -------
    ndarray, shape (P,)

    Notes
    -----
    The agent's 2 x 2 Fisher matrix is
    :math:`F(p) = \sum_{a:\ \|p - a\| \le R} w_a u_a u_a^T` with
    :math:`u_a = (p - a)/\|p - a\|` and :math:`w_a = g` for a reference of
    known position. A cooperator whose position has a Gaussian prior of
    covariance :math:`\Sigma_c` is a nuisance parameter; eliminating it (Schur
    complement of the hybrid information matrix, Sherman-Morrison) gives
    :math:`w_c = 1 / (1/g + u_c^T \Sigma_c u_c)`, exact because each cooperator
    enters only its own link. The RMSE is
    :math:`\sqrt{\operatorname{tr} F^{-1}} = \sqrt{(F_{xx} + F_{yy}) / \det F}`.
    Two anchors not collinear with ``p`` already make it localizable.

    Examples
    --------
    Four anchors at equal angles: RMSE = 2 sigma / sqrt(4) = sigma.

    >>> pts = np.array([[0.0, 0.0]])
    >>> anc = np.array([[1.0, 0], [0, 1.0], [-1.0, 0], [0, -1.0]])
    >>> float(bound_at(pts, anc, radius=2.0, noise=1 / 0.5**2)[0])
    0.5
    """
    P = _points("points", points)
    A = _points("anchors", anchors)
    Cp = _points("cooperators", cooperators)
    R = positive("radius", radius, unit="m")
    g = _g(noise)
    box = torus_side(torus)
    check_rtol(rtol)
    cov = _cooperator_cov(cooperator_std, len(Cp)) if len(Cp) else None
    out = np.empty(len(P))
    n_ref = max(len(A) + len(Cp), 1)
    step = max(1, 2_000_000 // n_ref)  # bound the (P, A, 2) temporaries to ~50 MB
    for s in range(0, len(P), step):
        pts = P[s : s + step]
        F = np.zeros((len(pts), 2, 2))
        for refs, c in ((A, None), (Cp, cov)):
            if len(refs):
                w, u = _reference_weights(pts, refs, c, g, R, box)
                F += np.einsum("pa,pai,paj->pij", w, u, u)
        fxx, fyy, fxy = F[:, 0, 0], F[:, 1, 1], F[:, 0, 1]
        det = fxx * fyy - fxy * fxy
        denom = fxx * fyy
        # the rule of crlb.linalg for a 2 x 2 F: F_xx [F^-1]_xx = F_xx F_yy / det <= 1 / rtol
        ok = (denom > 0) & (det >= rtol * np.where(denom > 0, denom, 1.0))
        out[s : s + step] = np.where(
            ok, np.sqrt(np.where(ok, fxx + fyy, 1.0) / np.where(ok, det, 1.0)), np.inf
        )
    return out


def bound_map(
    x: ArrayLike,
    y: ArrayLike,
    anchors: ArrayLike,
    *,
    radius: float,
    noise: NoiseModel | float,
    cooperators: ArrayLike | None = None,
    cooperator_std: ArrayLike | None = None,
    torus: float | None = None,
    rtol: float = DEFAULT_RTOL,
) -> NDArray[np.float64]:
    """:func:`bound_at` on the grid ``x`` by ``y``: an array of shape ``(len(y), len(x))`` [m].

    Row ``i``, column ``j`` is the point ``(x[j], y[i])`` (``meshgrid``'s
    ``"xy"`` indexing, ready for ``pcolormesh(x, y, map)``). Parameters as in
    :func:`bound_at`.
    """
    xs = np.asarray(x, dtype=float).ravel()
    ys = np.asarray(y, dtype=float).ravel()
    X, Y = np.meshgrid(xs, ys)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    vals = bound_at(
        pts,
        anchors,
        radius=radius,
        noise=noise,
        cooperators=cooperators,
        cooperator_std=cooperator_std,
        torus=torus,
        rtol=rtol,
    )
    return vals.reshape(len(ys), len(xs))


# ---------------------------------------------------------------------------
# Greedy placement
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Placement:
    """Result of :func:`greedy_placement`.

    Attributes
    ----------
    chosen : tuple of int
        Indices into the candidate sites, in the order picked.
    sites : ndarray, shape (K, 2)
        The chosen sites [m].
    objective : ndarray, shape (K,)
        The objective after each pick (``inf`` while some agent is not
        localizable); units in :data:`OBJECTIVES`.
    objective_name : str
    bounds : PositionBounds
        Per-agent bounds with every chosen anchor in place.
    guarantee : str
        What is known about the greedy's optimality for this objective.
    """

    chosen: tuple
    sites: NDArray[np.float64]
    objective: NDArray[np.float64]
    objective_name: str
    bounds: PositionBounds
    guarantee: str

    def __post_init__(self) -> None:
        freeze_arrays(self)


def placement_objective(bounds: PositionBounds, objective: str, F=None) -> float:
    """The objective value of a network's bounds (inf when some agent is not localizable)."""
    if not bounds.localizable.all():
        return math.inf
    if objective == "trace":
        return bounds.trace
    if objective == "worst":
        return float(np.max(bounds.rmse))
    sign, logdet = np.linalg.slogdet(F)
    return -float(logdet) if sign > 0 else math.inf


def _candidate_links(agent_pos, sites, R, box, g):
    """Padded per-candidate link lists: agent index K (S, n), direction u (S, n, 2), mask."""
    tree = cKDTree(np.mod(agent_pos, box) if box else agent_pos, boxsize=box)
    lists = tree.query_ball_point(np.mod(sites, box) if box else sites, R)
    n_max = max(1, max((len(x) for x in lists), default=1))
    S = len(sites)
    K = np.zeros((S, n_max), dtype=np.intp)
    mask = np.zeros((S, n_max), dtype=bool)
    for s, lst in enumerate(lists):
        K[s, : len(lst)] = lst
        mask[s, : len(lst)] = True
    diff = min_image(agent_pos[K] - sites[:, None, :], box)
    dist = np.hypot(diff[..., 0], diff[..., 1])
    mask &= dist > 0  # a site exactly at an agent gives that agent no direction
    u = np.where(mask[..., None], diff / np.where(mask, dist, 1.0)[..., None], 0.0)
    return K, u * math.sqrt(g), mask


def _score_candidates(C, K, u, chunk: int = 256):
    """Per-agent MSE decrease and log det gain of adding each candidate, by Woodbury.

    With ``C = F^{-1}`` (2N x 2N) and candidate term ``U U^T``, ``U`` of shape
    (2N, n) with column j equal to ``u_j`` placed at agent ``K_j``'s rows:
    ``(F + U U^T)^{-1} = C - C U (I + U^T C U)^{-1} U^T C``, so agent k's MSE
    drops by the sum over its two rows of ``(CU) (I + S)^{-1} (CU)^T`` and
    ``log det`` grows by ``log det(I + S)``, ``S = U^T C U``.
    """
    n2 = C.shape[0]
    N = n2 // 2
    S_all = len(K)
    dmse = np.empty((S_all, N))
    dlogdet = np.empty(S_all)
    for s0 in range(0, S_all, chunk):
        k, uu = K[s0 : s0 + chunk], u[s0 : s0 + chunk]  # (s, n), (s, n, 2)
        CU = C[:, k] * uu[None, :, :, 0] + C[:, N + k] * uu[None, :, :, 1]  # (2N, s, n)
        CU = CU.transpose(1, 0, 2)  # (s, 2N, n)
        rows_x = np.take_along_axis(CU, k[:, :, None], axis=1)  # (s, n, n): CU[k_i, j]
        rows_y = np.take_along_axis(CU, (N + k)[:, :, None], axis=1)
        Smat = uu[:, :, 0, None] * rows_x + uu[:, :, 1, None] * rows_y  # U^T C U
        Smat = 0.5 * (Smat + Smat.transpose(0, 2, 1))
        Mmat = Smat + np.eye(Smat.shape[1])[None]
        L = np.linalg.cholesky(Mmat)  # I + S is positive definite
        dlogdet[s0 : s0 + chunk] = 2.0 * np.log(np.diagonal(L, axis1=1, axis2=2)).sum(axis=1)
        Y = np.linalg.solve(L, CU.transpose(0, 2, 1))  # L^{-1} (CU)^T, (s, n, 2N)
        red = np.einsum("snr,snr->sr", Y, Y)  # diag of CU M^{-1} CU^T per row
        dmse[s0 : s0 + chunk] = red[:, :N] + red[:, N:]
    return dmse, dlogdet


def _anchor_term(K, u, mask, s: int, N: int) -> NDArray[np.float64]:
    """Per-agent 2 x 2 blocks ``u u^T`` that an anchor at candidate ``s`` adds, (N, 2, 2)."""
    k, uu = K[s][mask[s]], u[s][mask[s]]
    blocks = np.zeros((N, 2, 2))
    np.add.at(blocks, k, uu[:, :, None] * uu[:, None, :])
    return blocks


def _singular_scores(F, K, u, mask, available, objective: str, rtol: float):
    """Lexicographic scores of the candidates while some agent is not localizable.

    For each candidate, ``F + U_s U_s^T`` is factored exactly (the rule of
    :mod:`crlb.linalg`, no regularization): first the unobservable directions
    left (its nullity), then the agents left not localizable, then the
    objective over the localizable agents (their worst RMSE for ``"worst"``,
    the sum of their MSE bounds otherwise). Returns the order of preference.
    """
    N = F.shape[0] // 2
    keys = np.full((3, len(K)), np.inf)
    for s in np.flatnonzero(available):
        Fs = add_diagonal_blocks(F, _anchor_term(K, u, mask, s, N))
        b = position_bounds(Fs, allow_singular=True, rtol=rtol)
        loc = b.localizable
        mse = b.rmse[loc] ** 2
        rest = (np.sqrt(mse.max()) if mse.size else 0.0) if objective == "worst" else mse.sum()
        keys[:, s] = nullity(Fs), np.count_nonzero(~loc), rest
    return np.lexsort(keys[::-1])


def _woodbury_scores(C, K, u, mask, available, objective: str, N: int):
    """Objective after adding each candidate, from ``C = F^{-1}`` by Woodbury (inf: taken)."""
    dmse, dlogdet = _score_candidates(C, K, np.where(mask[..., None], u, 0.0))
    mse = np.diag(C)[:N] + np.diag(C)[N:]
    if objective == "trace":
        score = mse.sum() - dmse.sum(axis=1)
    elif objective == "worst":
        score = np.max(mse[None, :] - dmse, axis=1)
    else:
        score = -dlogdet
    return np.where(available, score, np.inf)


def greedy_placement(
    agent_positions: ArrayLike,
    candidates: ArrayLike,
    budget: int,
    *,
    radius: float,
    objective: str = "trace",
    noise: NoiseModel | float = 1.0,
    anchors: ArrayLike | None = None,
    agent_edges: Sequence[tuple[int, int]] | None = None,
    torus: float | None = None,
    rtol: float = DEFAULT_RTOL,
) -> Placement:
    r"""Pick ``budget`` anchor sites from ``candidates`` greedily.

    Parameters
    ----------
    agent_positions : array_like, shape (N, 2)
        Agent positions [m] (static, or a snapshot).
    candidates : array_like, shape (S, 2)
        Candidate anchor sites [m]; each can be chosen once.
    budget : int
        Number of anchors to place, ``1 <= budget <= S``.
    radius : float
        Communication radius R [m] (agent-agent and agent-anchor links).
    objective : {"trace", "worst", "logdet"}
        See :data:`OBJECTIVES`.
    noise : NoiseModel or float
        Ranging noise of every link, or ``g`` [1/m^2] (the pick does not
        depend on ``g`` when all links share it: ``F = g F_G``).
    anchors : array_like, shape (M0, 2), optional
        Anchors already in place [m].
    agent_edges : sequence of (i, j), optional
        Agent-agent links (default: every pair within ``radius``).
    torus : float, optional
        Side of a square torus [m].
    rtol : float
        Localizability threshold of :func:`crlb.position_bounds`.

    Returns
    -------
    Placement

    Raises
    ------
    InvalidParameterError
        Bad positions, ``budget`` outside ``1..S`` or an unknown objective.

    Notes
    -----
    Step ``t`` factors ``F_t`` once (Cholesky of the unit-diagonal scaling)
    and scores every remaining candidate ``s`` from ``C = F_t^{-1}`` by the
    Woodbury identity (see :func:`_score_candidates`):
    ``trace((F + U_s U_s^T)^{-1}) = trace C - trace(C U (I + S)^{-1} U^T C)``
    and ``log det(F + U_s U_s^T) = log det F + log det(I + S)``, ``S = U_s^T
    C U_s``, at a cost of ``O(n_s^2 N)`` per candidate instead of the
    ``O(N^3)`` of refactoring. While some agent is not localizable (e.g. no
    anchors yet: range-only agents can translate and rotate) there is no
    ``F^{-1}`` and each candidate is scored by factoring ``F + U_s U_s^T``
    (the identifiability rule of :mod:`crlb.linalg`, no regularization):
    first by the unobservable directions left (the nullity), then by the
    agents left not localizable, then by the objective over the localizable
    agents (their worst RMSE for ``"worst"``, the sum of their MSE bounds
    otherwise). Ties go to the lowest candidate index.
    The greedy's guarantees are in :attr:`Placement.guarantee`: only
    ``logdet`` is submodular.
    """
    if objective not in OBJECTIVES:
        raise InvalidParameterError(
            f"objective must be one of {', '.join(map(repr, OBJECTIVES))}, got {objective!r}"
        )
    A = _points("agent_positions", agent_positions, allow_empty=False)
    S = _points("candidates", candidates, allow_empty=False)
    B = _points("anchors", anchors)
    integer("budget", budget)
    if not 1 <= budget <= len(S):
        raise InvalidParameterError(f"budget must be in 1..{len(S)} (the candidates), got {budget}")
    R = positive("radius", radius, unit="m")
    g = _g(noise)
    box = torus_side(torus)
    N = len(A)
    F = g * geometry_matrix(deployment_graph(A, B, R, torus=box, agent_edges=agent_edges))
    K, u, mask = _candidate_links(A, S, R, box, g)
    available = np.ones(len(S), dtype=bool)
    chosen: list[int] = []
    values = []
    for _ in range(budget):
        C = dense_inverse(F, rtol)  # None while some agent is not localizable
        if C is None:
            best = int(_singular_scores(F, K, u, mask, available, objective, rtol)[0])
        else:
            best = int(np.argmin(_woodbury_scores(C, K, u, mask, available, objective, N)))
        available[best] = False
        chosen.append(best)
        add_diagonal_blocks(F, _anchor_term(K, u, mask, best, N), out=F)
        b = position_bounds(F, allow_singular=True, rtol=rtol)
        values.append(placement_objective(b, objective, F))
    return Placement(
        chosen=tuple(chosen),
        sites=S[chosen],
        objective=np.asarray(values),
        objective_name=objective,
        bounds=b,
        guarantee=_GUARANTEE[objective],
    )
