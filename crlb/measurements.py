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

from .errors import InvalidParameterError

__all__ = ["RSS", "Bearing", "Elevation", "Modality", "Range", "default_modalities"]

_LN10 = float(np.log(10.0))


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
        return ~(np.linalg.norm(diff, axis=-1) > 0)


@dataclass(frozen=True)
class Range(Modality):
    """Time-of-arrival range ``f = ||diff||`` [m]; gradient ``diff / ||diff||``."""

    name: ClassVar[str] = "range"

    def value(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.linalg.norm(np.asarray(diff, dtype=float), axis=-1)

    def gradient(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        diff = np.asarray(diff, dtype=float)
        return diff / np.linalg.norm(diff, axis=-1, keepdims=True)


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
        rho2 = diff[..., 0] ** 2 + diff[..., 1] ** 2
        grad = np.zeros_like(diff)
        grad[..., 0] = -diff[..., 1] / rho2
        grad[..., 1] = diff[..., 0] / rho2
        return grad

    def degenerate(self, diff: NDArray[np.float64]) -> NDArray[np.bool_]:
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
        return np.arctan2(diff[..., 2], np.hypot(diff[..., 0], diff[..., 1]))

    def gradient(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        diff = _require_3d(np.asarray(diff, dtype=float))
        rho = np.hypot(diff[..., 0], diff[..., 1])
        d2 = rho**2 + diff[..., 2] ** 2
        grad = np.empty_like(diff)
        grad[..., 0] = -diff[..., 2] * diff[..., 0] / (rho * d2)
        grad[..., 1] = -diff[..., 2] * diff[..., 1] / (rho * d2)
        grad[..., 2] = rho / d2
        return grad

    def degenerate(self, diff: NDArray[np.float64]) -> NDArray[np.bool_]:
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

    def value(
        self, diff: ArrayLike, path_loss_exponent: ArrayLike = 2.0, **params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        d = np.linalg.norm(np.asarray(diff, dtype=float), axis=-1)
        return self.p0 - 10.0 * np.asarray(path_loss_exponent, dtype=float) * np.log10(d)

    def gradient(
        self, diff: ArrayLike, path_loss_exponent: ArrayLike = 2.0, **params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        diff = np.asarray(diff, dtype=float)
        n_p = np.asarray(path_loss_exponent, dtype=float)
        d2 = np.sum(diff**2, axis=-1)
        return (-10.0 / _LN10) * (n_p / d2)[..., None] * diff


def _require_3d(diff: NDArray[np.float64]) -> NDArray[np.float64]:
    if diff.shape[-1] != 3:
        raise InvalidParameterError(
            f"the elevation modality needs 3-D positions, got {diff.shape[-1]}-D differences"
        )
    return diff


def default_modalities() -> dict[str, Modality]:
    """The modality registry used when none is passed: name -> model."""
    return {m.name: m for m in (Range(), Bearing(), Elevation(), RSS())}
