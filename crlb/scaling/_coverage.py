r"""What one random anchor gives an agent in a bounded field: exact disk-polygon integrals.

An anchor uniform in a field A, linked to an agent at u when ``|a - u| <= R``,
adds ``e e^T`` (``e`` the unit vector between them) to the agent's diagonal
block of ``F_G``. Its expectation,

.. math::

    \Phi(u) = \frac1{|A|} \int_{A \cap B(u, R)} e\,e^T \, da,

is the per-agent matrix that replaces Theorem 2's ``rho/2 I``
(:func:`anchor_coverage`): ``pi R^2 / |A| * I/2`` for a disk inside the field,
``rho_torus/2 I`` on the torus, smaller and anisotropic near an edge or a
corner (fewer anchors, from fewer directions).

How it is computed (no sampling, no quadrature)
    In polar coordinates around u, ``da = r dr dphi``, so any moment
    ``int f(phi) da`` over ``A ∩ B(u, R)`` is ``int w(phi) f(phi) dphi`` with
    ``w = r^2/2`` summed over the ray's in-field segments clipped to [0, R].
    For a simple polygon (convex or not) the region is the signed sum, over
    the counter-clockwise edges ``p -> q``, of the triangles ``(u, p, q)``
    clipped to the disk (the winding number of the fan: rays that leave and
    re-enter a non-convex polygon are counted right). Along one edge, in the
    frame of its normal from u (distance h, angle ``psi`` from the normal),
    the ray meets the edge at ``r = h / cos psi``: inside the disk where
    ``|psi| <= arccos(h/R)``, on the circle ``r = R`` outside that. Every
    Fourier moment ``int w cos(k phi)``, ``int w sin(k phi)`` (k = 0, 2, 4)
    then has a closed form in ``s = h tan psi`` (the position along the edge)
    and ``psi``; k = 0, 2 give ``Phi``, k = 4 the fourth moments that set the
    law's Jensen gap (:func:`anchor_law_allowance`). The torus is the same
    integral over the square ``[-L/2, L/2]^2`` around u (the minimum image).

Examples
--------
>>> import numpy as np
>>> from crlb.scaling import Field
>>> Phi = anchor_coverage(np.array([[50.0, 50.0], [0.0, 0.0]]), 30.0, Field.square(100.0))
>>> np.round(Phi[0] / (np.pi * 900 / 1e4 / 2), 12) + 0.0   # a disk inside: rho/2 I
array([[1., 0.],
       [0., 1.]])
>>> np.round(Phi[1] / (np.pi * 900 / 1e4 / 2), 4)     # a corner: a quarter of the disk
array([[0.25  , 0.1592],
       [0.1592, 0.25  ]])
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import real
from crlb.errors import InvalidParameterError

from ._fields import Field
from ._laws import rho_square, rho_torus

__all__ = [
    "allowance_from_terms",
    "anchor_coverage",
    "anchor_law_allowance",
    "coverage_moments",
    "jensen_terms",
    "rho_field",
]


def _radius(radius) -> float:
    R = real("radius", radius, unit="m", minimum=0.0, allow_inf=True)
    if R <= 0:
        raise InvalidParameterError(f"radius must be > 0 m, got {radius!r}", param="radius")
    return R


def _field(field) -> Field:
    if not isinstance(field, Field):
        raise InvalidParameterError(
            f"field must be a crlb.scaling.Field (Field.square(L), Field.polygon(...), ...), "
            f"got {field!r}",
            param="field",
        )
    return field


def _agents(agents) -> NDArray[np.float64]:
    U = np.asarray(agents, dtype=float)
    if U.ndim < 2 or U.shape[-1] != 2 or not np.all(np.isfinite(U)):
        raise InvalidParameterError(
            f"agents must be an array (..., N, 2) of finite 2-D positions [m], got shape {U.shape}",
            param="agents",
        )
    return U


def _edge_moments(A, B, R: float) -> NDArray[np.float64]:
    """Signed Fourier moments of the fan triangles (0, A, B) clipped to the disk of radius R.

    ``A``, ``B`` (..., 2) are the edge's end points relative to the agent; returns (..., 5):
    ``int w dphi, int w cos 2phi, int w sin 2phi, int w cos 4phi, int w sin 4phi``.
    """
    d = B - A
    length = np.sqrt(np.sum(d * d, axis=-1))
    t = d / np.where(length > 0, length, 1.0)[..., None]
    sa = np.sum(A * t, axis=-1)
    sb = np.sum(B * t, axis=-1)
    foot = A - sa[..., None] * t
    h = np.sqrt(np.sum(foot * foot, axis=-1))
    scale = np.maximum(np.abs(sa), np.abs(sb))
    live = (h > 1e-14 * scale) & (length > 0)  # else a degenerate triangle: zero area
    hs = np.where(live, h, 1.0)
    n = np.where(live[..., None], foot / hs[..., None], np.stack([t[..., 1], -t[..., 0]], -1))
    sigma = np.sign(n[..., 0] * t[..., 1] - n[..., 1] * t[..., 0])  # +1: phi grows with s
    phin = np.arctan2(n[..., 1], n[..., 0])
    psi_a, psi_b = np.arctan2(sa, hs), np.arctan2(sb, hs)
    half = np.full_like(h, np.inf) if math.isinf(R) else np.sqrt(np.maximum(R * R - hs * hs, 0.0))
    beta = np.arctan2(half, hs)  # |psi| <= beta: the edge is inside the disk

    # local (psi-frame) integrals of w cos(k psi), w sin(k psi), k = 0, 2, 4
    s_lo, s_hi = np.clip(sa, -half, half), np.clip(sb, -half, half)
    Ic, Is = [], []
    for k in (0, 2, 4):
        c_hi, s_hi_ = _line_antiderivative(s_hi, hs, k)
        c_lo, s_lo_ = _line_antiderivative(s_lo, hs, k)
        Ic.append(c_hi - c_lo)
        Is.append(s_hi_ - s_lo_)
    if not math.isinf(R):  # the arcs r = R beyond the disk's chord, on either side
        for lo, hi in (
            (np.minimum(psi_a, -beta), np.minimum(psi_b, -beta)),
            (np.maximum(psi_a, beta), np.maximum(psi_b, beta)),
        ):
            for i, k in enumerate((0, 2, 4)):
                c, s = _arc_integrals(lo, hi, R, k)
                Ic[i] = Ic[i] + c
                Is[i] = Is[i] + s
    out = np.empty((*h.shape, 5))
    out[..., 0] = sigma * Ic[0]
    for j, (i, k) in ((1, (1, 2)), (3, (2, 4))):
        c, s = np.cos(k * phin), np.sin(k * phin)
        out[..., j] = sigma * c * Ic[i] - s * Is[i]
        out[..., j + 1] = sigma * s * Ic[i] + c * Is[i]
    return np.where(live[..., None], out, 0.0)


def _line_antiderivative(s, h, k: int):
    """Antiderivatives in ``s`` of ``(h^2/2) sec^2(psi) (cos k psi, sin k psi) dpsi``,
    ``tan psi = s / h`` (the chord part, r = h / cos psi)."""
    psi = np.arctan2(s, h)
    if k == 0:
        return 0.5 * h * s, np.zeros_like(s)
    q = s * s / (h * h + s * s)  # sin^2 psi
    log_sec2 = np.log1p((s / h) ** 2)  # -2 ln cos psi
    if k == 2:
        return h * h * psi - 0.5 * h * s, 0.5 * h * h * log_sec2
    return (
        -2.0 * h * h * psi + 2.0 * s * h * (1.0 - q) + 0.5 * h * s,  # s h^3 / (h^2 + s^2)
        2.0 * h * h * q - h * h * log_sec2,
    )


def _arc_integrals(lo, hi, R: float, k: int):
    """``(R^2/2) int_lo^hi (cos k psi, sin k psi) dpsi`` (the arc part, r = R)."""
    c = 0.5 * R * R
    if k == 0:
        return c * (hi - lo), np.zeros_like(lo)
    return (
        c * (np.sin(k * hi) - np.sin(k * lo)) / k,
        -c * (np.cos(k * hi) - np.cos(k * lo)) / k,
    )


def coverage_moments(agents: ArrayLike, radius: float, field: Field) -> NDArray[np.float64]:
    r"""Fourier moments of the coverage region ``A ∩ B(u, R)`` seen from each agent, over ``|A|``.

    Parameters
    ----------
    agents : array_like, shape (..., N, 2)
        Agent positions [m] (inside the field, or anywhere: the region is
        then what of the disk lies in the field).
    radius : float
        Communication radius R [m] (``inf``: the whole field).
    field : Field
        Where the anchors are uniform.

    Returns
    -------
    ndarray, shape (..., N, 5)
        ``(1/|A|) int_{A ∩ B(u, R)} (1, cos 2phi, sin 2phi, cos 4phi, sin 4phi) da``,
        ``phi`` the direction from the agent: the probability that a uniform
        anchor is within R, then the moments that give ``Phi``
        (:func:`anchor_coverage`) and the fourth moments of the direction.

    Raises
    ------
    InvalidParameterError
        Bad positions, radius or field.

    Examples
    --------
    >>> import numpy as np
    >>> m = coverage_moments(np.array([[50.0, 50.0]]), 30.0, Field.square(100.0))
    >>> (np.round(m[0], 12) + 0.0).tolist()   # the disk inside: pi R^2 / A, then zeros
    [0.282743338823, 0.0, 0.0, 0.0, 0.0]
    """
    U = _agents(agents)
    R, f = _radius(radius), _field(field)
    if f.is_torus:  # the minimum image: the square [-L/2, L/2]^2 around every agent
        L = f.size
        sq = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]) * L
        a, b = sq, np.roll(sq, -1, axis=0)
        one = _edge_moments(a, b, R).sum(axis=0) / f.area
        return np.broadcast_to(one, (*U.shape[:-1], 5)).copy()
    a, b = f.edges
    rel_a = a - U[..., None, :]  # (..., N, E, 2)
    rel_b = b - U[..., None, :]
    return _edge_moments(rel_a, rel_b, R).sum(axis=-2) / f.area


def anchor_coverage(
    agents: ArrayLike, radius: float, field: Field, *, moments: ArrayLike | None = None
) -> NDArray[np.float64]:
    r"""Expected information ``Phi(u)`` one uniform anchor gives each agent (unit g).

    .. math::

        \Phi(u) = \frac1{|A|} \int_{A \cap B(u, R)} e\,e^T\,da
        = \frac12 \begin{pmatrix} m_0 + m_{c2} & m_{s2} \\ m_{s2} & m_0 - m_{c2}
          \end{pmatrix},

    with the moments ``m`` of :func:`coverage_moments`. ``M~`` new anchors
    give agent k ``M~ Phi(u_k)`` on average: the matrix that replaces
    Theorem 2's ``rho M~ / 2 I`` (:func:`bounded_anchor_law`).

    Parameters
    ----------
    agents : array_like, shape (..., N, 2)
        Agent positions [m].
    radius : float
        Communication radius R [m] (``inf``: every anchor of the field).
    field : Field
        Where the new anchors are uniform.
    moments : array_like, shape (..., N, 5), optional
        :func:`coverage_moments` of these agents, radius and field, if already
        computed (they are not computed again).

    Returns
    -------
    ndarray, shape (..., N, 2, 2)
        Symmetric positive semidefinite; ``rho/2 I`` on the torus
        (:func:`rho_torus`), ``pi R^2 / |A| * I/2`` for a disk inside a
        bounded field.

    Raises
    ------
    InvalidParameterError
        Bad positions, radius or field.

    Examples
    --------
    >>> import numpy as np
    >>> from crlb.scaling import rho_torus
    >>> Phi = anchor_coverage(np.zeros((1, 2)), 70.0, Field.torus(100.0))   # R > L/2
    >>> bool(np.allclose(Phi[0], rho_torus(70.0, 100.0) / 2 * np.eye(2), rtol=1e-13))
    True
    """
    m = _moments(agents, radius, field, moments)
    Phi = np.empty((*m.shape[:-1], 2, 2))
    Phi[..., 0, 0] = 0.5 * (m[..., 0] + m[..., 1])
    Phi[..., 1, 1] = 0.5 * (m[..., 0] - m[..., 1])
    Phi[..., 0, 1] = Phi[..., 1, 0] = 0.5 * m[..., 2]
    return Phi


def _moments(agents, radius, field, moments) -> NDArray[np.float64]:
    """:func:`coverage_moments`, unless the caller passed them (checked for shape)."""
    if moments is None:
        return coverage_moments(agents, radius, field)
    m = np.asarray(moments, dtype=float)
    shape = (*np.shape(agents)[:-1], 5)
    if m.shape != shape:
        raise InvalidParameterError(
            f"moments must have shape {shape} (coverage_moments of the agents), got {m.shape}",
            param="moments",
        )
    return m


def _trig_parts(P):
    """``e^T P e = p0 + pc cos 2phi + ps sin 2phi`` for symmetric 2 x 2 ``P``."""
    return 0.5 * (P[..., 0, 0] + P[..., 1, 1]), 0.5 * (P[..., 0, 0] - P[..., 1, 1]), P[..., 0, 1]


def _quartic_mean(m, P, Q):
    """``(1/|A|) int 1{a in B} (e^T P e)(e^T Q e) da`` from the moments ``m`` (..., 5)."""
    p0, pc, ps = _trig_parts(P)
    q0, qc, qs = _trig_parts(Q)
    m0, c2, s2, c4, s4 = (m[..., i] for i in range(5))
    return (
        p0 * q0 * m0
        + (p0 * qc + pc * q0) * c2
        + (p0 * qs + ps * q0) * s2
        + 0.5 * pc * qc * (m0 + c4)
        + 0.5 * (pc * qs + ps * qc) * s4
        + 0.5 * ps * qs * (m0 - c4)
    )


def anchor_law_allowance(
    agents: ArrayLike, radius: float, field: Field, n_new_anchors: ArrayLike
) -> NDArray[np.float64]:
    r"""The Jensen gap the bounded-field anchor law must allow, relative, for each ``M~``.

    ``E[Tr(F~^-1)]`` exceeds ``Tr(E[F~]^-1)`` (the trace of an inverse is
    convex, and :func:`bounded_anchor_law` is exactly ``Tr(E[F~]^-1)``). To
    leading order, with ``F_G`` negligible against the anchors' information
    and the number of links of each agent Poisson, agent k's excess is
    ``Q_k / M~^2`` with
    :math:`Q_k = \frac1{|A|}\int_{A\cap B(u_k,R)} (e^T\Phi_k^{-1}e)(e^T\Phi_k^{-2}e)\,da`
    against a law of ``Tr(Phi_k^-1) / M~``, so the relative gap of the mean
    over all the agents given is ``J / M~`` with
    ``J = sum Q_k / sum Tr(Phi_k^-1)``. The allowance is

    .. math:: a(\tilde M) = \frac{J}{\tilde M} + \frac74 \left(\frac{J}{\tilde M}\right)^2,

    which on the torus (``Phi = rho/2 I``, ``J = 2/rho``) is exactly
    ``2/m + 7/m^2``, ``m = rho M~``: the allowance of Theorem 2's check
    (``paper_checks/check_anchor_law.py``). ``F_G`` only shrinks the gap.

    Parameters
    ----------
    agents : array_like, shape (..., N, 2)
        Agent positions [m] of one or many deployments (pooled).
    radius : float
        R [m].
    field : Field
        The field of the new anchors.
    n_new_anchors : int or array_like of int
        ``M~`` (> 0).

    Returns
    -------
    ndarray
        ``a(M~)``, the shape of ``n_new_anchors``.

    Raises
    ------
    InvalidParameterError
        Bad inputs, ``M~ <= 0``, or an agent without coverage (``Phi_k`` singular).

    Examples
    --------
    >>> import numpy as np
    >>> from crlb.scaling import rho_torus
    >>> a = anchor_law_allowance(np.zeros((3, 2)), 30.0, Field.torus(100.0), [100])
    >>> m = rho_torus(30.0, 100.0) * 100
    >>> bool(np.isclose(a[0], 2 / m + 7 / m**2, rtol=1e-12))
    True
    """
    q, tr = jensen_terms(agents, radius, field)
    return allowance_from_terms(float(np.sum(q) / np.sum(tr)), n_new_anchors)


def allowance_from_terms(J: float, n_new_anchors: ArrayLike) -> NDArray[np.float64]:
    """``J / M~ + (7/4)(J / M~)^2`` (:func:`anchor_law_allowance`) for a pooled ``J``."""
    M = np.asarray(n_new_anchors, dtype=float)
    if np.any(~np.isfinite(M)) or np.any(M <= 0):
        raise InvalidParameterError(
            f"n_new_anchors must be > 0, got {n_new_anchors!r}", param="n_new_anchors"
        )
    x = J / M
    return x + 1.75 * x * x


def jensen_terms(
    agents: ArrayLike, radius: float, field: Field, *, moments: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per agent ``Q_k`` and ``Tr(Phi_k^-1)`` of :func:`anchor_law_allowance`, each (..., N).

    ``moments``: :func:`coverage_moments` of these agents, if already computed (as for
    :func:`anchor_coverage`); both come from one call of it.

    Examples
    --------
    >>> import numpy as np
    >>> P, f = np.array([[10.0, 10.0], [50.0, 50.0]]), Field.square(100.0)
    >>> m = coverage_moments(P, 30.0, f)
    >>> q, tr = jensen_terms(P, 30.0, f, moments=m)
    >>> bool(np.allclose(q, jensen_terms(P, 30.0, f)[0], rtol=0, atol=0)), bool(tr[0] > tr[1])
    (True, True)

    Raises
    ------
    InvalidParameterError
        An agent without coverage (``Phi_k`` singular): its Jensen gap is unbounded.
    """
    m = _moments(agents, radius, field, moments)
    Phi = anchor_coverage(agents, radius, field, moments=m)
    det = Phi[..., 0, 0] * Phi[..., 1, 1] - Phi[..., 0, 1] ** 2
    tr = Phi[..., 0, 0] + Phi[..., 1, 1]
    if np.any(det <= 1e-12 * tr * tr):
        raise InvalidParameterError(
            "an agent has no (or a degenerate) coverage: no anchor of the field is within R from "
            "enough directions, so the law's Jensen gap is unbounded",
            param="agents",
        )
    P = np.linalg.inv(Phi)
    return _quartic_mean(m, P, P @ P), np.trace(P, axis1=-2, axis2=-1)


# Degree-5 rule on the reference triangle (Dunavant's 7 points): barycentric points, weights.
_A1, _B1 = 0.059715871789770, 0.470142064105115
_A2, _B2 = 0.797426985353087, 0.101286507323456
_BARY = np.array(
    [
        [1 / 3, 1 / 3, 1 / 3],
        *([_A1, _B1, _B1], [_B1, _A1, _B1], [_B1, _B1, _A1]),
        *([_A2, _B2, _B2], [_B2, _A2, _B2], [_B2, _B2, _A2]),
    ]
)
_WEIGHTS = np.array([0.225] + [0.132394152788506] * 3 + [0.125939180544827] * 3)


def _triangle_rule(triangles: NDArray[np.float64], n_sub: int):
    """Points and weights of a composite rule: each triangle cut into ``n_sub^2`` similar ones."""
    i, j = np.meshgrid(np.arange(n_sub), np.arange(n_sub), indexing="ij")
    up = (i + j) < n_sub
    dn = (i + j) < n_sub - 1
    st = [
        np.stack([i[up], j[up]], -1)[:, None, :] + np.array([[0, 0], [1, 0], [0, 1]]),
        np.stack([i[dn], j[dn]], -1)[:, None, :] + np.array([[1, 0], [0, 1], [1, 1]]),
    ]
    sub = np.concatenate(st) / n_sub  # (n_sub^2, 3, 2) in (s, t)
    local = np.einsum("qv,svc->sqc", _BARY, sub)  # (n_sub^2, 7, 2)
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    pts = (
        a[:, None, None, :]
        + local[None, ..., 0:1] * (b - a)[:, None, None, :]
        + local[None, ..., 1:2] * (c - a)[:, None, None, :]
    )
    area = (
        0.5
        * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
        / (n_sub * n_sub)
    )
    wts = area[:, None, None] * _WEIGHTS[None, None, :] * np.ones(local.shape[:2])[None]
    return pts.reshape(-1, 2), wts.reshape(-1)


def rho_field(radius: float, field: Field, *, n_sub: int = 24) -> float:
    r"""Probability that two independent uniform points of the field are within R.

    The ``rho`` of Theorem 2 with the boundary taken into account: the mean
    over agents uniform in the field of ``|A ∩ B(u, R)| / |A|``. Closed
    forms for the square (:func:`rho_square`) and the torus
    (:func:`rho_torus`); for another polygon the exact coverage of
    :func:`coverage_moments` integrated over u by a composite degree-5 rule
    on a triangulation of the field (``n_sub^2`` sub-triangles each; the
    integrand is continuously differentiable: about 1e-6 absolute at the default).

    Parameters
    ----------
    radius : float
        R [m] (``inf`` gives 1).
    field : Field
    n_sub : int
        Subdivisions of each triangle's side (polygons only).

    Returns
    -------
    float

    Examples
    --------
    >>> f = Field.polygon([(0, 0), (100, 0), (100, 100), (0, 100)])   # a square, as a polygon
    >>> abs(rho_field(30.0, f) - rho_square(30.0, 100.0)) < 1e-6
    True
    """
    R, f = _radius(radius), _field(field)
    if f.kind == "square":
        return rho_square(R, f.size)
    if f.is_torus:
        return rho_torus(R, f.size)
    if math.isinf(R):
        return 1.0
    pts, wts = _triangle_rule(f.triangles(), n_sub)
    m0 = coverage_moments(pts, R, f)[:, 0]
    return float(np.clip(np.sum(wts * m0) / f.area, 0.0, 1.0))
