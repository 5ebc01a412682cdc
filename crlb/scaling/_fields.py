r"""Deployment fields: squares, rectangles, simple polygons, and the square torus.

A :class:`Field` is where nodes are deployed uniformly at random. A bounded
field is a simple polygon (convex or not) given by its vertices; the torus is
the square ``[0, L)^2`` with opposite sides identified (differences are the
minimum image, so no node sees a boundary). The scaling laws of
:mod:`crlb.scaling` that hold in bounded fields (:func:`anchor_coverage`,
:func:`agent_increment`) and the exact Monte Carlo draw from and integrate
over the same field.

In a sweep grid a field is a string (:meth:`Field.spec`) together with the
study's ``size``: ``"square"`` and ``"torus"`` are the fields of the original
studies (their grid points, and so their stores, are unchanged), and
``"polygon:x0 y0,x1 y1,..."`` is any other field with its vertices in units
of ``size``.

Examples
--------
>>> import numpy as np
>>> f = Field.polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])   # an L shape
>>> f.kind, f.area, f.contains(np.array([[0.5, 1.5], [1.5, 1.5]])).tolist()
('polygon', 3.0, [True, False])
>>> Field.from_spec(*f.spec()).area
3.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.torus import min_image
from crlb._lib.validate import integer, positive
from crlb.errors import InvalidParameterError

__all__ = ["Field"]

_KINDS = ("square", "rectangle", "polygon", "torus")


@dataclass(frozen=True, eq=False)
class Field:
    """A 2-D deployment field: a simple polygon, or the square torus.

    Build one with :meth:`square`, :meth:`rectangle`, :meth:`polygon` or
    :meth:`torus` (or :meth:`from_spec`). Compares and hashes by identity;
    the vertex array is read-only.

    Attributes
    ----------
    kind : {"square", "rectangle", "polygon", "torus"}
    vertices : ndarray, shape (n, 2)
        Counter-clockwise vertices [m] (no repeated closing vertex); the
        torus's fundamental square ``[0, L]^2``.
    size : float
        The scale of the sweep specification [m]: the side of a square or
        torus, the larger side of the bounding box of a polygon.
    """

    kind: str
    vertices: NDArray[np.float64]
    size: float

    def __post_init__(self) -> None:
        freeze_arrays(self)

    # ---------------------------------------------------------------- builders

    @classmethod
    def square(cls, side: float) -> Field:
        """The square ``[0, L]^2``; its sampling is that of the original studies.

        Examples
        --------
        >>> Field.square(100.0).area
        10000.0
        """
        L = positive("side", side, unit="m")
        return cls("square", _box(L, L), L)

    @classmethod
    def rectangle(cls, width: float, height: float) -> Field:
        """The rectangle ``[0, width] x [0, height]`` [m].

        Examples
        --------
        >>> Field.rectangle(200.0, 50.0).bounds
        (0.0, 0.0, 200.0, 50.0)
        """
        W = positive("width", width, unit="m")
        H = positive("height", height, unit="m")
        return cls("rectangle", _box(W, H), max(W, H))

    @classmethod
    def polygon(cls, vertices: ArrayLike) -> Field:
        """A simple polygon (convex or not) from its vertices, in either orientation.

        Raises
        ------
        InvalidParameterError
            Fewer than 3 distinct vertices, non-finite ones, zero area, or
            edges that cross (not a simple polygon).

        Examples
        --------
        >>> Field.polygon([(0, 0), (0, 1), (1, 0)]).vertices.tolist()   # made counter-clockwise
        [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
        """
        V = _simple_polygon(vertices)
        lo, hi = V.min(axis=0), V.max(axis=0)
        return cls("polygon", V, float(np.max(hi - lo)))

    @classmethod
    def torus(cls, side: float) -> Field:
        """The square torus of side L: ``[0, L)^2`` with the minimum-image difference.

        Examples
        --------
        >>> Field.torus(10.0).difference(np.array([9.0, 1.0]), np.array([1.0, 1.0]))
        array([-2.,  0.])
        """
        L = positive("side", side, unit="m")
        return cls("torus", _box(L, L), L)

    @classmethod
    def from_spec(cls, spec: str, size: float) -> Field:
        """The field of a sweep specification (:meth:`spec`) and scale ``size`` [m].

        Raises
        ------
        InvalidParameterError
            An unknown or malformed specification.

        Examples
        --------
        >>> Field.from_spec("polygon:0 0,1 0,1 0.25,0 0.25", 200.0).bounds
        (0.0, 0.0, 200.0, 50.0)
        """
        L = positive("size", size, unit="m")
        if spec == "square":
            return cls.square(L)
        if spec == "torus":
            return cls.torus(L)
        if isinstance(spec, str) and spec.startswith("polygon:"):
            try:
                pts = [[float(c) for c in p.split()] for p in spec[len("polygon:") :].split(",")]
                V = np.array(pts, dtype=float) * L
            except ValueError:
                V = np.zeros((0, 3))
            if V.ndim != 2 or V.shape[1] != 2:
                raise InvalidParameterError(
                    f"field {spec!r}: a polygon is 'polygon:x0 y0,x1 y1,...' (vertices in units "
                    "of size)",
                    param="field",
                )
            f = cls.polygon(V)
            W, H = f.bounds[2] - f.bounds[0], f.bounds[3] - f.bounds[1]
            if len(V) == 4 and np.isclose(f.area, W * H, rtol=1e-12, atol=0.0):
                return cls("rectangle", f.vertices, L)
            return cls("polygon", f.vertices, L)
        raise InvalidParameterError(
            f"field must be 'square', 'torus' or 'polygon:x0 y0,x1 y1,...', got {spec!r}",
            param="field",
        )

    # -------------------------------------------------------------- properties

    @property
    def is_torus(self) -> bool:
        return self.kind == "torus"

    @property
    def area(self) -> float:
        """Area ``|A|`` [m^2] (shoelace formula)."""
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` [m]."""
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    @property
    def edges(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Start and end points of the counter-clockwise edges, each (n, 2) [m]."""
        return self.vertices, np.roll(self.vertices, -1, axis=0)

    def spec(self) -> tuple[str, float]:
        """``(specification, size)`` for a sweep grid (inverse of :meth:`from_spec`).

        Examples
        --------
        >>> Field.rectangle(200.0, 50.0).spec()
        ('polygon:0 0,1 0,1 0.25,0 0.25', 200.0)
        """
        if self.kind in ("square", "torus"):
            return self.kind, self.size
        rel = self.vertices / self.size
        body = ",".join(f"{_num(x)} {_num(y)}" for x, y in rel)
        return f"polygon:{body}", self.size

    def describe(self) -> str:
        """A short description, e.g. ``"200 x 50 m rectangle"``.

        Examples
        --------
        >>> Field.torus(100.0).describe(), Field.square(100.0).describe()
        ('100 m torus', '100 m square')
        """
        x0, y0, x1, y1 = self.bounds
        if self.kind in ("square", "torus"):
            return f"{self.size:g} m {self.kind}"
        if self.kind == "rectangle":
            return f"{x1 - x0:g} x {y1 - y0:g} m rectangle"
        return f"{len(self.vertices)}-gon of {self.area:.4g} m^2 in {x1 - x0:g} x {y1 - y0:g} m"

    def triangles(self) -> NDArray[np.float64]:
        """A triangulation of the polygon (the torus: of its fundamental square), (n - 2, 3, 2).

        Ear clipping of the counter-clockwise vertices; every triangle is
        counter-clockwise and their areas add up to :attr:`area`.

        Examples
        --------
        >>> f = Field.polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
        >>> t = f.triangles()
        >>> t.shape, float(np.sum(_cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])) / 2)
        ((4, 3, 2), 3.0)
        """
        return _ear_clip(self.vertices)

    # ------------------------------------------------------------- operations

    def difference(self, a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
        """``a - b`` [m]: the minimum image on the torus, plain in a bounded field."""
        d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
        return min_image(d, self.size) if self.is_torus else d

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Whether each point (..., 2) lies in the field (even-odd rule; all True on a torus)."""
        P = np.asarray(points, dtype=float)
        if self.is_torus:
            return np.ones(P.shape[:-1], dtype=bool)
        a, b = self.edges
        x, y = P[..., None, 0], P[..., None, 1]
        straddle = (a[:, 1] > y) != (b[:, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        return (np.sum(straddle & (x < xc), axis=-1) % 2) == 1

    def sample(self, rng: np.random.Generator, n: int) -> NDArray[np.float64]:
        """``n`` uniform points of the field, shape (n, 2) [m].

        A field that fills its bounding box (a square, a rectangle, the torus)
        draws exactly ``2 n`` uniforms, ``rng.uniform(lo, hi, (n, 2))`` (for the
        square ``[0, L]^2`` the draws of the original studies); any other
        polygon draws from its bounding box and keeps the points inside, in
        rounds, in order.

        Examples
        --------
        >>> f = Field.square(10.0)
        >>> bool(np.array_equal(f.sample(np.random.default_rng(1), 3),
        ...                     np.random.default_rng(1).uniform(0.0, 10.0, size=(3, 2))))
        True
        """
        k = integer("n", n, minimum=0)
        x0, y0, x1, y1 = self.bounds
        if self.kind in ("square", "torus"):
            return rng.uniform(0.0, self.size, size=(k, 2)) + np.array([x0, y0])
        lo, hi = np.array([x0, y0]), np.array([x1, y1])
        fill = self.area / float(np.prod(hi - lo))
        if fill >= 1.0 - 1e-12:
            return rng.uniform(lo, hi, size=(k, 2))
        out, have = np.empty((k, 2)), 0
        while have < k:
            cand = rng.uniform(lo, hi, size=(math.ceil((k - have) / fill) + 8, 2))
            keep = cand[self.contains(cand)][: k - have]
            out[have : have + len(keep)] = keep
            have += len(keep)
        return out


# ------------------------------------------------------------------ helpers


def _num(x: float) -> str:
    return f"{float(x):.17g}"


def _box(w: float, h: float) -> NDArray[np.float64]:
    return np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])


def _simple_polygon(vertices: ArrayLike) -> NDArray[np.float64]:
    try:
        V = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            "vertices must be an (n, 2) array of positions [m]", param="vertices"
        ) from None
    if V.ndim != 2 or V.shape[1] != 2 or not np.all(np.isfinite(V)):
        raise InvalidParameterError(
            f"vertices must be an (n, 2) array of finite positions [m], got shape {V.shape}",
            param="vertices",
        )
    keep = np.any(V != np.roll(V, 1, axis=0), axis=1)  # drop repeats, incl. a closing vertex
    V = V[keep] if keep.any() else V[:1]
    if len(V) < 3:
        raise InvalidParameterError(
            f"a polygon needs at least 3 distinct vertices, got {len(V)}", param="vertices"
        )
    x, y = V[:, 0], V[:, 1]
    signed = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    scale = float(np.max(np.ptp(V, axis=0)))
    if abs(signed) <= 1e-12 * scale * scale:
        raise InvalidParameterError("the polygon has zero area", param="vertices")
    if signed < 0:
        V = np.concatenate([V[:1], V[:0:-1]])  # clockwise: reverse, keeping the first vertex
    _require_simple(V)
    return V


def _cross(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _require_simple(V: NDArray[np.float64]) -> None:
    """Raise if two non-adjacent edges meet (a self-intersecting or touching polygon)."""
    n = len(V)
    a, b = V, np.roll(V, -1, axis=0)
    i, j = np.triu_indices(n, 2)
    pair = ~((i == 0) & (j == n - 1))  # the first and the last edge are adjacent
    i, j = i[pair], j[pair]
    p, r = a[i], b[i] - a[i]
    q, s = a[j], b[j] - a[j]
    d1 = _cross(r, q - p)
    d2 = _cross(r, q + s - p)
    d3 = _cross(s, p - q)
    d4 = _cross(s, p + r - q)
    proper = (d1 * d2 <= 0) & (d3 * d4 <= 0)
    parallel = (d1 == 0) & (d2 == 0)  # collinear: they meet only if their extents overlap
    if np.any(parallel):
        t = np.einsum("ij,ij->i", r, r)
        u0 = np.einsum("ij,ij->i", q - p, r) / t
        u1 = np.einsum("ij,ij->i", q + s - p, r) / t
        overlap = (np.maximum(u0, u1) >= 0) & (np.minimum(u0, u1) <= 1)
        proper = np.where(parallel, overlap, proper)
    if np.any(proper):
        k = int(np.argmax(proper))
        raise InvalidParameterError(
            f"the polygon is not simple: edges {int(i[k])} and {int(j[k])} meet",
            param="vertices",
        )


def _ear_clip(V: NDArray[np.float64]) -> NDArray[np.float64]:
    """Triangles of a simple counter-clockwise polygon by ear clipping (O(n^3), small n)."""
    idx = list(range(len(V)))
    out = []
    while len(idx) > 3:
        n = len(idx)
        for j in range(n):
            i0, i1, i2 = idx[j - 1], idx[j], idx[(j + 1) % n]
            a, b, c = V[i0], V[i1], V[i2]
            if _cross(b - a, c - a) <= 0:  # reflex or flat corner: not an ear
                continue
            others = np.array([V[i] for i in idx if i not in (i0, i1, i2)])
            if others.size and np.any(_in_triangle(others, a, b, c)):
                continue
            out.append([a, b, c])
            del idx[j]
            break
        else:  # pragma: no cover - a simple polygon always has an ear
            raise InvalidParameterError("the polygon could not be triangulated", param="vertices")
    out.append([V[i] for i in idx])
    return np.array(out, dtype=float)


def _in_triangle(p, a, b, c) -> NDArray[np.bool_]:
    """Points p (n, 2) inside or on the counter-clockwise triangle (a, b, c)."""
    return (_cross(b - a, p - a) >= 0) & (_cross(c - b, p - b) >= 0) & (_cross(a - c, p - c) >= 0)
