r"""Random deployments and their geometry matrices, batched over deployments.

The Monte Carlo of :mod:`crlb.scaling` works on stacks of 2-D range-only
deployments, arrays of shape (B, n, 2), with numpy broadcasting over
deployments and links (no Python loop over either):
:func:`uniform_deployments` draws them (one spawned generator per
deployment), :func:`geometry_matrices` gives their ``F_G`` (B, 2N, 2N) and
:func:`link_blocks` the per-agent 2 x 2 blocks that anchors add, both through
the one dense assembly of :func:`crlb.fisher.geometry_from_pairs`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.torus import min_image, torus_side
from crlb._lib.validate import integer, positive, real
from crlb.errors import InvalidParameterError
from crlb.fisher import add_diagonal_blocks, geometry_from_pairs

__all__ = [
    "add_blocks",
    "geometry_matrices",
    "link_blocks",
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
    if torus is False:  # a bool here is a mistake, not "no torus"
        return positive("torus", torus, unit="m")
    return torus_side(torus)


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
    dx = min_image(A[:, :, None, 0] - C[:, None, :, 0], L)
    dy = min_image(A[:, :, None, 1] - C[:, None, :, 1], L)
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
    B = P.shape[0]
    R, L = _radius(radius), _torus(torus)
    xx, xy, yy = _link_products(P, P, R, L, True, "agents")  # (B, N, N)
    known = None
    if anchors is not None:
        known = link_blocks(P, _positions("anchors", anchors, B), R, torus=L)
    return geometry_from_pairs([[xx, xy], [xy, yy]], known)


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

    ``out=F`` adds in place (no copy of the stack). The batched case of
    :func:`crlb.fisher.add_diagonal_blocks`.
    """
    return add_diagonal_blocks(F, blocks, out=out)


def uniform_deployments(
    n_deployments: int, counts: tuple[int, ...], size: float, rng=None, *, field=None
) -> tuple[NDArray[np.float64], ...]:
    """Uniform positions in ``[0, size)^2`` (or a field), one spawned generator per deployment.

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
    field : crlb.scaling.Field, optional
        Draw uniformly in this field instead (``size`` is then ignored);
        :meth:`Field.square` and :meth:`Field.torus` draw exactly as the square
        ``[0, size)^2``.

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
    sz = positive("size", size, unit="m") if field is None else None
    children = np.random.default_rng(rng).spawn(B)
    out = tuple(np.empty((B, integer("count", n, minimum=0), 2)) for n in counts)
    for b, gen in enumerate(children):  # a loop over generators only: chunk-invariant seeding
        for arr in out:
            if field is None:
                arr[b] = gen.uniform(0.0, sz, size=arr.shape[1:])
            else:
                arr[b] = field.sample(gen, arr.shape[1])
    return out
