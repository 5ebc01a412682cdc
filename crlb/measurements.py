"""Measurement models: the function f of a link and its analytic gradient.

A link between node k and node m yields ``theta = f(x_k - x_m) + n`` (Section III
of the paper). Every model here depends on the positions only through the
difference ``diff = x_k - x_m``, so the gradient with respect to ``x_m`` is minus
the gradient with respect to ``x_k``; :meth:`Modality.gradient` returns the latter,
batch-first, for an array of differences of shape ``(L, D)``.

==============  ==========================================  ===========
modality        f(diff)                                     unit of f
==============  ==========================================  ===========
``range``       ``||diff||`` (time of arrival)              m
``bearing``     ``atan2(diff_y, diff_x)`` (azimuth)         rad
``elevation``   ``atan2(diff_z, hypot(diff_x, diff_y))``    rad
``rss``         ``P0 - 10 n_p log10 ||diff||``              dB
==============  ==========================================  ===========

The Fisher matrix only uses the outer product of the gradient, so the sign
convention of ``diff`` (k minus m or m minus k) does not matter.

Every distance is taken without overflow or underflow (:func:`norm`), and
every gradient is built from unit vectors, so a range gradient is exact for
any separation in the float range (1e-300 m or 1e300 m); the bearing,
elevation and RSS gradients scale as ``1/distance`` and are ``+-inf`` only
where that exceeds the float range. At coincident points (see
:meth:`Modality.degenerate`) the gradient is nan.

Examples
--------
>>> import numpy as np
>>> from crlb.measurements import Range, Bearing
>>> diff = np.array([[3.0, 4.0]])
>>> Range().gradient(diff)
array([[0.6, 0.8]])
>>> Bearing().gradient(diff)  # (-dy, dx) / (dx^2 + dy^2)
array([[-0.16,  0.12]])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import real

from .errors import InvalidParameterError

__all__ = [
    "RSS",
    "Bearing",
    "Elevation",
    "Modality",
    "Range",
    "default_modalities",
    "norm",
    "unit",
]

_LN10 = float(np.log(10.0))

# Squared distances are safe between these (no overflow, no subnormal).
_SAFE = (1e-150, 1e150)


def _split(diff: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(u, d)``: ``u = diff / d`` (unit vectors) and ``d = |diff|`` over the last axis.

    Rows whose squared norm is safe go directly; the others are first divided
    by a power of two near their largest entry (exact, also for subnormal
    entries), so ``u`` is a unit vector to rounding and ``d`` neither
    overflows nor underflows. Zero rows give ``u = nan`` (0 / 0).
    """
    with np.errstate(over="ignore", under="ignore"):
        d = np.sqrt(np.add.reduce(diff * diff, axis=-1))
    bad = ~((d > _SAFE[0]) & (d < _SAFE[1]))
    # 0 / 0 at coincident points: nan; x / 0 of an underflowed row: replaced below
    with np.errstate(invalid="ignore", divide="ignore"):
        if not np.any(bad):
            return diff / d[..., None], d
        rows = np.reshape(diff[bad] if d.ndim else diff, (-1, diff.shape[-1]))
        top = np.max(np.abs(rows), axis=-1, keepdims=True)
        e = np.where(np.isfinite(top) & (top > 0), np.frexp(top)[1], 0)
        with np.errstate(under="ignore", over="ignore"):  # |diff| > 1.8e308: inf
            scaled = np.ldexp(rows, -e)
            ds = np.sqrt(np.add.reduce(scaled * scaled, axis=-1))
            fixed = np.ldexp(ds, e[:, 0])
        if d.ndim == 0:
            return (scaled / ds[:, None])[0], fixed[0]
        u = diff / d[..., None]
        u[bad] = scaled / ds[:, None]
    d[bad] = fixed
    return u, d


def norm(diff: ArrayLike) -> NDArray[np.float64]:
    """Euclidean norm over the last axis, without intermediate overflow or underflow.

    ``sqrt(sum(diff**2))`` (as :func:`numpy.linalg.norm` computes it) where
    that is safe, and otherwise the same on ``diff`` divided by a power of two
    near its largest entry, times that power: positions 1e300 m apart have a
    distance, not ``inf``, positions 1e-300 m apart are not at distance 0, and
    ``norm(2**k diff) == 2**k norm(diff)`` exactly.

    Examples
    --------
    >>> norm(np.array([[3e300, 4e300], [3.0, 4.0]])).tolist()
    [5e+300, 5.0]
    >>> bool(norm(2.0**-1000 * np.array([3.0, 4.0])) == 5.0 * 2.0**-1000)
    True
    """
    return _split(np.asarray(diff, dtype=float))[1]


def unit(diff: ArrayLike) -> NDArray[np.float64]:
    """``diff / |diff|`` over the last axis: unit vectors at any scale (nan for a zero row).

    Examples
    --------
    >>> unit(np.array([[0.0, 5e-324], [3e300, 4e300]])).tolist()
    [[0.0, 1.0], [0.6, 0.8]]
    """
    return _split(np.asarray(diff, dtype=float))[0]


@dataclass(frozen=True)
class Modality:
    """Base class: a measurement function of the position difference.

    Subclasses define :meth:`value` and :meth:`gradient`. ``edge_params`` maps
    the names of per-edge attributes the model reads to their defaults; the
    network extraction passes them as keyword arrays of shape ``(L,)``.
    """

    name: ClassVar[str] = ""
    edge_params: ClassVar[dict[str, float]] = {}

    def value(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        """``f(diff)`` for differences of shape ``(L, D)``: shape ``(L,)``."""
        raise NotImplementedError

    def gradient(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        """The gradient of ``f`` with respect to ``x_k``, shape ``(L, D)``."""
        raise NotImplementedError

    def degenerate(self, diff: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Links where f is not differentiable (coincident nodes by default)."""
        return ~(norm(diff) > 0)


@dataclass(frozen=True)
class Range(Modality):
    """Time-of-arrival range ``f = ||diff||`` [m]; gradient ``diff / ||diff||``."""

    name: ClassVar[str] = "range"

    def value(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        return norm(diff)

    def gradient(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        return unit(diff)


@dataclass(frozen=True)
class Bearing(Modality):
    """Angle of arrival in the horizontal plane, ``f = atan2(dy, dx)`` [rad].

    The gradient is ``(-dy, dx, 0) / (dx^2 + dy^2)``: the bearing carries no
    information along the line of sight, and is undefined when the horizontal
    separation is zero.
    """

    name: ClassVar[str] = "bearing"

    def value(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        diff = np.asarray(diff, dtype=float)
        return np.arctan2(diff[..., 1], diff[..., 0])

    def gradient(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        diff = np.asarray(diff, dtype=float)
        u, rho = _split(diff[..., :2])  # the horizontal direction and distance
        grad = np.zeros_like(diff)
        with np.errstate(over="ignore", invalid="ignore"):  # +-inf beyond the range; nan at 0
            grad[..., 0] = -u[..., 1] / rho
            grad[..., 1] = u[..., 0] / rho
        return grad

    def degenerate(self, diff: NDArray[np.float64]) -> NDArray[np.bool_]:
        with np.errstate(over="ignore"):  # inf > 0: not degenerate
            return ~(np.hypot(diff[..., 0], diff[..., 1]) > 0)


@dataclass(frozen=True)
class Elevation(Modality):
    """Elevation angle ``f = atan2(dz, hypot(dx, dy))`` [rad] (3-D links only).

    Together with :class:`Bearing` on a second edge of a multigraph it forms a
    3-D angle-of-arrival measurement.
    """

    name: ClassVar[str] = "elevation"

    def value(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        diff = _require_3d(np.asarray(diff, dtype=float))
        return np.arctan2(diff[..., 2], norm(diff[..., :2]))

    def gradient(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        diff = _require_3d(np.asarray(diff, dtype=float))
        h = _split(diff[..., :2])[0]  # the horizontal direction
        v, d = _split(diff)  # line-of-sight direction and distance
        cos_el = np.hypot(v[..., 0], v[..., 1])
        grad = np.empty_like(diff)
        with np.errstate(over="ignore", invalid="ignore"):  # +-inf beyond the range; nan at 0
            grad[..., 0] = -(v[..., 2] * h[..., 0]) / d
            grad[..., 1] = -(v[..., 2] * h[..., 1]) / d
            grad[..., 2] = cos_el / d
        return grad

    def degenerate(self, diff: NDArray[np.float64]) -> NDArray[np.bool_]:
        with np.errstate(over="ignore"):  # inf > 0: not degenerate
            return ~(np.hypot(diff[..., 0], diff[..., 1]) > 0)


@dataclass(frozen=True)
class RSS(Modality):
    """Received signal strength, log-distance model ``f = P0 - 10 n_p log10 d`` [dB].

    The path-loss exponent ``n_p`` is read per edge from the attribute
    ``path_loss_exponent`` (default 2.0). The transmit power ``P0`` does not
    enter the Fisher information. Gradient: ``-10 n_p / ln(10) * diff / d^2``.
    """

    name: ClassVar[str] = "rss"
    edge_params: ClassVar[dict[str, float]] = {"path_loss_exponent": 2.0}
    p0: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "p0", real("RSS: p0", self.p0, unit="dB"))

    def value(
        self, diff: ArrayLike, path_loss_exponent: ArrayLike = 2.0, **params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        d = norm(diff)
        with np.errstate(divide="ignore"):  # +inf at d = 0
            return self.p0 - 10.0 * np.asarray(path_loss_exponent, dtype=float) * np.log10(d)

    def gradient(
        self, diff: ArrayLike, path_loss_exponent: ArrayLike = 2.0, **params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        n_p = np.asarray(path_loss_exponent, dtype=float)
        u, d = _split(np.asarray(diff, dtype=float))
        with np.errstate(over="ignore", invalid="ignore"):  # +-inf beyond the range; nan at 0
            return (-10.0 / _LN10) * n_p[..., None] * (u / d[..., None])


def _require_3d(diff: NDArray[np.float64]) -> NDArray[np.float64]:
    if diff.shape[-1] != 3:
        raise InvalidParameterError(
            f"the elevation modality needs 3-D positions, got {diff.shape[-1]}-D differences"
        )
    return diff


def default_modalities() -> dict[str, Modality]:
    """The modality registry used when none is passed: name -> model."""
    return {m.name: m for m in (Range(), Bearing(), Elevation(), RSS())}
