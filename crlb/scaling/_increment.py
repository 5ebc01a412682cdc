r"""Theorem 3 at finite radius: the expected Schur increment of one new agent, by quadrature.

A new agent at w, ranging to the existing agents and anchors within R of it,
leaves the existing agents (once its own position is eliminated) the
information

.. math:: S(w) = D_w - B_w\, S_w^{+} B_w^T,

the Schur complement of its links (:func:`crlb.scaling.new_agent_gain`): PSD
for every w, zero unless w has at least three links, and coupling agents k
and l only when both are within R of w, i.e. ``|u_k - u_l| <= 2R``, through
the lens ``B(u_k, R) ∩ B(u_l, R)``. Theorem 3 replaces ``S_w^{-1}`` by
``2/K I`` and the angles by independent uniform ones; here the expectation
over w uniform in the field,

.. math:: \Gamma = \frac1{|A|} \int_A S(w)\, dw,

is computed for the given deployment (:func:`agent_increment`), so
``F_G + N~ Gamma`` is PSD by construction, and exactly the mean Schur
complement when the new agents do not range to each other
(:func:`bounded_agent_law`).

The quadrature
    ``S(w)`` vanishes unless w is within R of an existing agent, so with
    ``n(w)`` the number of agents within R of w,
    ``int_A S = sum_k int_{A ∩ B(u_k, R)} S(w) / n(w) dw``. Each term is an
    integral in polar coordinates around ``u_k``: along each ray the set of
    links of w changes only where the ray crosses a circle ``|w - x_o| = R``
    of another node or an edge of the field, and these radii are computed
    exactly, so the radial integral is Gauss-Legendre on pieces where the
    integrand is smooth; the angle uses the periodic midpoint rule. With the
    default 256 angles and 4 nodes per piece the relative error is about 1e-4
    (``tests/scaling/test_increment.py`` measures it against Monte Carlo and a
    refined rule). With ``R = inf`` (full connectivity) one polar integral
    around any agent covers the field.

Examples
--------
Four agents and an anchor in a square; agent 3 is more than 2R from agent 0,
so no new agent links both:

>>> import numpy as np
>>> from crlb.scaling import Field
>>> P = np.array([[20.0, 20.0], [45.0, 20.0], [30.0, 40.0], [90.0, 90.0]])
>>> G = agent_increment(P, np.array([[35.0, 25.0]]), 30.0, Field.square(100.0), n_angles=64)
>>> G.shape, bool(np.linalg.eigvalsh(G)[0] > -1e-15), float(G[0, 3]), float(G[0, 1]) < 0
((8, 8), True, 0.0, True)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.torus import min_image
from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError
from crlb.linalg import DEFAULT_RTOL, check_rtol

from ._coverage import _field, _radius
from ._fields import Field
from ._trials import _gain_segment

__all__ = ["agent_increment"]

_CHUNK = 8192  # quadrature points per call of the Schur-increment kernel (memory only)


def _stack(name: str, x, B: int | None = None) -> NDArray[np.float64]:
    arr = np.zeros((0, 2)) if x is None else np.asarray(x, dtype=float)
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[-1] != 2 or not np.all(np.isfinite(arr)):
        raise InvalidParameterError(
            f"{name} must be (N, 2) or (B, N, 2) finite positions [m], got shape {arr.shape}",
            param=name,
        )
    if B is not None and arr.shape[0] not in (1, B):
        raise InvalidParameterError(
            f"{name} has {arr.shape[0]} deployments, agents has {B}", param=name
        )
    return arr


def agent_increment(
    agents: ArrayLike,
    anchors: ArrayLike | None,
    radius: float,
    field: Field,
    *,
    n_angles: int = 256,
    n_gauss: int = 4,
    rtol: float = DEFAULT_RTOL,
) -> NDArray[np.float64]:
    r"""``Gamma = E_w[S(w)]``: the mean information one new agent uniform in the field adds.

    Parameters
    ----------
    agents : array_like, shape (N, 2) or (B, N, 2)
        Existing agents [m] (one or B deployments).
    anchors : array_like, shape (M, 2) or (B, M, 2), or None
        Existing anchors [m].
    radius : float
        Communication radius R [m]; ``inf`` (every pair linked) in a bounded
        field only. On the torus ``R <= L/2``.
    field : Field
        Where the new agents are uniform (and the links' geometry: the
        minimum image on a torus).
    n_angles, n_gauss : int
        Angles of the polar rule around each agent, Gauss-Legendre nodes per
        radial piece.
    rtol : float
        The identifiability rule for the new agent's own 2 x 2 block ``S_w``
        (:func:`crlb.scaling.new_agent_gain`).

    Returns
    -------
    ndarray, shape (2N, 2N) or (B, 2N, 2N)
        ``Gamma`` (unit g, paper ordering), symmetric PSD; per new agent.

    Raises
    ------
    InvalidParameterError
        Bad positions, radius or field; on a torus ``R > L/2`` (a new agent
        could then see two images of a node).

    Notes
    -----
    ``N~`` new agents that range only to the existing nodes add
    ``sum_j S(w_j)``, whose mean is ``N~ Gamma`` exactly; compare with
    :func:`crlb.scaling.agent_trials` (``gain / N~``). Theorem 3 (eqn (H))
    is ``Gamma ~ (rho/2)((1 - 1/K) I - (1/K) blockdiag(1 1^T, 1 1^T))``.
    """
    P = _stack("agents", agents)
    B = P.shape[0]
    Q = _stack("anchors", anchors, B)
    R, f = _radius(radius), _field(field)
    n_th = integer("n_angles", n_angles, minimum=4)
    n_g = integer("n_gauss", n_gauss, minimum=1)
    r = check_rtol(rtol)
    if f.is_torus and not R <= 0.5 * f.size:
        raise InvalidParameterError(
            f"agent_increment on a torus needs R <= L/2 = {0.5 * f.size:g} m, got R = {R:g} m",
            param="radius",
        )
    squeeze = np.ndim(agents) == 2
    out = np.stack(
        [_one_deployment(P[b], Q[b if Q.shape[0] > 1 else 0], R, f, n_th, n_g, r) for b in range(B)]
    )
    return out[0] if squeeze else out


def _one_deployment(P, Q, R, f: Field, n_th: int, n_g: int, rtol: float) -> NDArray[np.float64]:
    N = P.shape[0]
    X = np.concatenate([P, Q])
    L = f.size if f.is_torus else None
    x_g, w_g = np.polynomial.legendre.leggauss(n_g)
    theta = 2.0 * math.pi * (np.arange(n_th) + 0.5) / n_th
    e = np.stack([np.cos(theta), np.sin(theta)], -1)  # (T, 2)
    total = np.zeros((2 * N, 2 * N))
    for k in range(X.shape[0]):  # the Voronoi cell of every node, in polar coordinates around it
        u = X[k]
        d = _others(X, k, u, L)
        exit_ = _cell_exit(e, d, _reach(u, f))  # (T,)
        cuts = [_circle_crossings(e, d, R, exit_)]
        if not math.isinf(R):
            cuts.append(np.where(R < exit_, R, exit_)[:, None])  # its own circle
        if not f.is_torus:
            cuts.append(_edge_crossings(e, u, f, exit_))
        br = np.concatenate([np.zeros((n_th, 1)), exit_[:, None], *cuts], axis=1)
        br.sort(axis=1)
        lo, length = br[:, :-1], np.diff(br, axis=1)  # (T, pieces)
        t_i, p_i = np.nonzero(length > 0)
        half = 0.5 * length[t_i, p_i]
        rad = lo[t_i, p_i][:, None] + half[:, None] * (x_g + 1.0)  # (pieces, n_g)
        wts = ((w_g * half[:, None]) * rad * (2.0 * math.pi / n_th)).reshape(-1)
        pts = (u + rad[..., None] * e[t_i][:, None, :]).reshape(-1, 2)
        keep = f.contains(pts) & (wts > 0)
        if not math.isinf(R):  # no agent within R: no increment
            dd = f.difference(pts[:, None, :], P[None, :, :])
            keep &= np.any(dd[..., 0] ** 2 + dd[..., 1] ** 2 <= R * R, axis=1)
        pts, wts = pts[keep], wts[keep] / f.area
        for s in range(0, len(pts), _CHUNK):
            total += _gain_segment(
                P[None], Q[None], pts[None, s : s + _CHUNK], R, L, rtol, wts[None, s : s + _CHUNK]
            )[0]
    return 0.5 * (total + total.T)


def _reach(u, f: Field) -> float:
    """A radius beyond which the field has no point (around u): its far side, or a torus cell."""
    if f.is_torus:
        return f.size  # the Voronoi cell of a node of the periodic set lies within L of it
    d = f.vertices - u
    return float(np.sqrt(np.max(np.sum(d * d, axis=1)))) * (1.0 + 1e-12)


def _others(X, k: int, u, L: float | None) -> NDArray[np.float64]:
    """Positions relative to u of the other nodes (on a torus: their images near u, and u's)."""
    d = np.delete(X, k, axis=0) - u
    if L is None:
        return d
    d = min_image(d, L)
    shifts = L * np.array([[i, j] for i in (-1, 0, 1) for j in (-1, 0, 1)], dtype=float)
    images = (d[:, None, :] + shifts[None]).reshape(-1, 2)
    own = shifts[np.any(shifts != 0, axis=1)]
    return np.concatenate([images, own])


def _cell_exit(e, d, reach: float) -> NDArray[np.float64]:
    """Where each ray from the origin leaves the Voronoi cell of the origin among nodes ``d``."""
    if d.shape[0] == 0:
        return np.full(e.shape[0], reach)
    p = e @ d.T  # (T, K)
    with np.errstate(divide="ignore"):
        r = np.where(p > 0, 0.5 * np.sum(d * d, axis=1)[None, :] / np.where(p > 0, p, 1.0), np.inf)
    return np.minimum(r.min(axis=1), reach)


def _circle_crossings(e, d, R: float, r_max: float) -> NDArray[np.float64]:
    """Radii (T, 2K) where each ray from the origin crosses the circles ``|x - d_o| = R``
    (``r_max`` where it does not: a zero-length piece)."""
    if math.isinf(R) or d.shape[0] == 0:
        return np.zeros((e.shape[0], 0))
    p = e @ d.T  # (T, K)
    disc = p * p - np.sum(d * d, axis=1)[None, :] + R * R
    root = np.sqrt(np.maximum(disc, 0.0))
    both = np.concatenate([p - root, p + root], axis=1)
    cap = np.broadcast_to(np.asarray(r_max, dtype=float).reshape(-1, 1), both.shape)
    ok = (np.concatenate([disc, disc], axis=1) > 0) & (both > 0) & (both < cap)
    return np.where(ok, both, cap)


def _edge_crossings(e, u, f: Field, r_max: float) -> NDArray[np.float64]:
    """Radii (T, E) where each ray from u crosses an edge of the field (``r_max`` if not)."""
    a, b = f.edges
    A, S = a - u, b - a  # the edge is A + s S, s in [0, 1]
    den = e[:, None, 0] * S[None, :, 1] - e[:, None, 1] * S[None, :, 0]  # cross(e, S)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (A[None, :, 0] * S[None, :, 1] - A[None, :, 1] * S[None, :, 0]) / den
        s = (A[None, :, 0] * e[:, None, 1] - A[None, :, 1] * e[:, None, 0]) / den
    cap = np.broadcast_to(np.asarray(r_max, dtype=float).reshape(-1, 1), r.shape)
    ok = (den != 0) & (s >= 0) & (s <= 1) & (r > 0) & (r < cap)
    return np.where(ok, r, cap)
