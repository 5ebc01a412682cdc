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
``qrss``        the level of the RSS among thresholds       (a level)
``proximity``   whether the RSS exceeds a threshold         (0 or 1)
==============  ==========================================  ===========

``qrss`` and ``proximity`` (:class:`QuantizedRSS`, :class:`Proximity`) are
not additive-noise models: their information depends on the distance through
the quantizer (:mod:`crlb.quantized`), so ``F = g F_G`` does not hold for
them and no noise model is applied to them (``separable = False``, their
:meth:`Modality.information` gives each link's scalar information).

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

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import real

from .errors import InvalidNetworkError, InvalidParameterError
from .quantized import quantized_information

__all__ = [
    "RSS",
    "Bearing",
    "Elevation",
    "Modality",
    "Proximity",
    "QuantizedRSS",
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
    the names of per-edge numeric attributes the model reads to their
    defaults (``None``: the attribute is required); ``edge_lists`` names
    per-edge attributes that are lists of numbers. The network extraction
    reads both with :meth:`edge_values` and passes them as keyword arrays of
    shape ``(L,)`` (lists: ``(L, K)``, NaN-padded).

    ``separable`` is True for the additive-noise models, whose link
    information is ``g |grad f|^2`` with ``g`` from the link's noise model
    (Theorem 1). A model with ``separable = False`` has no noise model: its
    :meth:`information` gives each link's scalar information, which
    multiplies the gradient's outer product instead of ``g``.
    """

    name: ClassVar[str] = ""
    edge_params: ClassVar[dict[str, float | None]] = {}
    edge_lists: ClassVar[tuple[str, ...]] = ()
    separable: ClassVar[bool] = True

    def value(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        """``f(diff)`` for differences of shape ``(L, D)``: shape ``(L,)``."""
        raise NotImplementedError

    def gradient(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        """The gradient of ``f`` with respect to ``x_k``, shape ``(L, D)``."""
        raise NotImplementedError

    def information(self, diff: ArrayLike, **params: NDArray[np.float64]) -> NDArray[np.float64]:
        """Each link's scalar information (``separable = False`` models only), shape ``(L,)``."""
        raise NotImplementedError(f"the {self.name} modality is separable: F = g F_G")

    def degenerate(self, diff: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Links where f is not differentiable (coincident nodes by default)."""
        return ~(norm(diff) > 0)

    def edge_values(
        self, read_number: Callable, read_list: Callable, sel: NDArray[np.intp], labels
    ) -> dict[str, NDArray[np.float64]]:
        """The per-edge parameters of links ``sel``: name -> array with ``len(sel)`` rows.

        Parameters
        ----------
        read_number : callable
            ``read_number(name, default, sel)``: the numeric attribute ``name``
            of links ``sel`` (``default`` where an edge has none; NaN where a
            required attribute, ``default=None``, is missing), checked by the
            type rule for numbers, naming the edge.
        read_list : callable
            ``read_list(name, modality, sel)``: the list attribute ``name`` of
            links ``sel`` as an array of shape ``(len(sel), K)`` padded with
            NaN, checked likewise.
        sel : ndarray of int
            The links of this modality.
        labels : sequence
            Edge labels of all links, for messages.

        Returns
        -------
        dict of str to ndarray
            Each of ``edge_params`` (shape ``(len(sel),)``) and ``edge_lists``
            (shape ``(len(sel), K)``).

        Raises
        ------
        InvalidNetworkError
            A required attribute is missing, or a reader refuses a value;
            names the edge.
        """
        out = {}
        for name, default in self.edge_params.items():
            arr = np.asarray(read_number(name, default, sel), dtype=float)
            if default is None and np.isnan(arr).any():
                e = labels[sel[int(np.flatnonzero(np.isnan(arr))[0])]]
                raise InvalidNetworkError(
                    f"edge {e!r}: a {self.name} link needs a {name!r} attribute",
                    edge=e,
                    param=name,
                )
            out[name] = arr
        for name in self.edge_lists:
            out[name] = read_list(name, self.name, sel)
        return out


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


@dataclass(frozen=True)
class QuantizedRSS(Modality):
    """RSS quantized to levels: the link reports which level its received power falls in.

    Log-normal shadowing, ``P = p0 - 10 n_p log10 d + N(0, sigma_db^2)`` [dB],
    observed only through its level among increasing ``thresholds``
    (Patwari and Hero, 2003; :mod:`crlb.quantized`). Per-edge attributes:

    ``thresholds`` (required)
        Strictly increasing finite numbers [dB], at least one; equal
        thresholds (a level that can never occur) are refused.
    ``sigma_db`` (default 6.0)
        Shadowing standard deviation [dB], positive. 6 dB sits inside the
        4 to 12 dB reported for indoor and urban shadowing (Rappaport,
        *Wireless Communications*, ch. 4) and near Patwari et al.'s measured
        3.9 dB scaled up for less benign sites; give the measured value.
    ``path_loss_exponent`` (default 2.0)
        ``n_p``, as for :class:`RSS`.
    ``p0`` (default 0.0)
        Mean received power at 1 m [dB]; with the default the thresholds are
        relative to it.

    The link's information is ``I(d) grad mu grad mu^T``
    (:func:`crlb.quantized.quantized_information` times the :class:`RSS`
    gradient). ``I`` depends on the distance through the quantizer, so the
    separation ``F = g F_G`` (Theorem 1) does not hold: no noise model is
    applied to these links (the ``noise`` argument of
    :func:`crlb.fisher_matrix` is not used for them). :meth:`value` is the
    mean power ``mu(d)`` before quantization.

    Examples
    --------
    >>> diff = np.array([[10.0, 0.0]])
    >>> q = QuantizedRSS()
    >>> q.value(diff, path_loss_exponent=np.array([2.0]), p0=np.array([0.0]))
    array([-20.])
    >>> info = q.information(diff, sigma_db=np.array([4.0]), path_loss_exponent=np.array([2.0]),
    ...                      p0=np.array([0.0]), thresholds=np.array([[-20.0]]))
    >>> bool(np.isclose(info[0], 2 / np.pi / 16))  # a threshold at the mean: 2/pi of 1/sigma^2
    True
    """

    name: ClassVar[str] = "qrss"
    edge_params: ClassVar[dict[str, float | None]] = {
        "sigma_db": 6.0,
        "path_loss_exponent": 2.0,
        "p0": 0.0,
    }
    edge_lists: ClassVar[tuple[str, ...]] = ("thresholds",)
    separable: ClassVar[bool] = False

    def value(
        self,
        diff: ArrayLike,
        path_loss_exponent: ArrayLike = 2.0,
        p0: ArrayLike = 0.0,
        **params: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Mean received power ``mu = p0 - 10 n_p log10 d`` [dB], shape ``(L,)``."""
        d = norm(diff)
        with np.errstate(divide="ignore"):  # +inf at d = 0
            return np.asarray(p0, dtype=float) - 10.0 * np.asarray(
                path_loss_exponent, dtype=float
            ) * np.log10(d)

    def gradient(
        self, diff: ArrayLike, path_loss_exponent: ArrayLike = 2.0, **params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The gradient of ``mu``: that of :class:`RSS` [dB/m]."""
        return RSS().gradient(diff, path_loss_exponent)

    def levels(self, params: Mapping[str, NDArray[np.float64]]) -> NDArray[np.float64]:
        """The thresholds of the links as an ``(L, K - 1)`` array [dB] (NaN-padded)."""
        return np.asarray(params["thresholds"], dtype=float)

    def information(
        self,
        diff: ArrayLike,
        sigma_db: ArrayLike = 6.0,
        path_loss_exponent: ArrayLike = 2.0,
        p0: ArrayLike = 0.0,
        **params: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """``I(d)`` of each link [1/dB^2] (:func:`crlb.quantized.quantized_information`)."""
        mu = self.value(diff, path_loss_exponent, p0)
        return quantized_information(mu, sigma_db, self.levels(params))

    def edge_values(
        self, read_number: Callable, read_list: Callable, sel: NDArray[np.intp], labels
    ) -> dict[str, NDArray[np.float64]]:
        """As :meth:`Modality.edge_values`; also refuses ``sigma_db <= 0`` and bad thresholds."""
        out = super().edge_values(read_number, read_list, sel, labels)
        bad = np.flatnonzero(~(out["sigma_db"] > 0))
        if bad.size:
            e = labels[sel[bad[0]]]
            raise InvalidNetworkError(
                f"edge {e!r}: sigma_db must be > 0 [dB] (the shadowing standard deviation), "
                f"got {out['sigma_db'][bad[0]]!r}",
                edge=e,
                param="sigma_db",
            )
        _check_thresholds(self, out, sel, labels)
        return out


def _check_thresholds(model: QuantizedRSS, out: dict, sel, labels) -> None:
    """At least one threshold per link, strictly increasing (NaN is only padding here)."""
    tau = model.levels(out)
    count = np.sum(~np.isnan(tau), axis=1)
    with np.errstate(invalid="ignore"):
        step = np.diff(tau, axis=1)
    # a padded row: NaN steps after its last threshold, which are fine
    bad_step = np.isfinite(step) & ~(step > 0)
    bad = np.flatnonzero((count == 0) | bad_step.any(axis=1))
    if not bad.size:
        return
    r = int(bad[0])
    e = labels[sel[r]]
    given = tau[r, : count[r]].tolist()
    if count[r] == 0:
        problem = "needs at least one threshold [dB], got an empty list"
    elif np.any(np.diff(given) == 0):
        problem = (
            f"thresholds must be strictly increasing [dB], got {given}: equal thresholds "
            "leave a level that can never occur"
        )
    else:
        problem = f"thresholds must be strictly increasing [dB], got {given}"
    param = "threshold" if "threshold" in model.edge_params else "thresholds"
    raise InvalidNetworkError(f"edge {e!r}: {problem}", edge=e, param=param)


@dataclass(frozen=True)
class Proximity(QuantizedRSS):
    """Proximity: the pair detects each other when the received power reaches a threshold.

    The binary case of :class:`QuantizedRSS` (one threshold, two levels),
    with the edge attribute ``threshold`` [dB] (required) instead of
    ``thresholds``; ``sigma_db``, ``path_loss_exponent`` and ``p0`` as there.
    Its information is ``phi(b)^2 / (sigma_db^2 Phi(b) Phi(-b))`` with
    ``b = (threshold - mu(d)) / sigma_db``: largest where the link is detected
    half of the time, and not of the form ``g`` times geometry.

    Examples
    --------
    >>> diff = np.array([[10.0, 0.0], [100.0, 0.0]])
    >>> info = Proximity().information(diff, sigma_db=np.array([4.0, 4.0]),
    ...                                path_loss_exponent=np.array([2.0, 2.0]),
    ...                                p0=np.array([0.0, 0.0]), threshold=np.array([-20.0, -20.0]))
    >>> (info * 16).round(4)  # at the threshold, and 20 dB (5 sigma) beyond it
    array([0.6366, 0.    ])
    """

    name: ClassVar[str] = "proximity"
    edge_params: ClassVar[dict[str, float | None]] = {
        "sigma_db": 6.0,
        "path_loss_exponent": 2.0,
        "p0": 0.0,
        "threshold": None,
    }
    edge_lists: ClassVar[tuple[str, ...]] = ()

    def levels(self, params: Mapping[str, NDArray[np.float64]]) -> NDArray[np.float64]:
        """The threshold of each link as an ``(L, 1)`` array [dB]."""
        return np.asarray(params["threshold"], dtype=float)[:, None]


def _require_3d(diff: NDArray[np.float64]) -> NDArray[np.float64]:
    if diff.shape[-1] != 3:
        raise InvalidParameterError(
            f"the elevation modality needs 3-D positions, got {diff.shape[-1]}-D differences"
        )
    return diff


def default_modalities() -> dict[str, Modality]:
    """The modality registry used when none is passed: name -> model."""
    return {
        m.name: m for m in (Range(), Bearing(), Elevation(), RSS(), QuantizedRSS(), Proximity())
    }
