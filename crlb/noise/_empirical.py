r"""An empirical noise model: a Gaussian kernel density estimate of measured errors.

:func:`empirical` smooths measured errors :math:`x_1, \dots, x_n` [m] into

.. math:: \hat p_h(n) = \frac1n \sum_{i=1}^n \frac1h\, \varphi\!\left(\frac{n - x_i}{h}\right),

an :class:`EmpiricalNoise` that :func:`crlb.network_bounds` takes like any
model, with :math:`g(\hat p_h)` by the quadrature of :mod:`crlb.information`
and a bootstrap interval. It assumes no parametric shape, at a price: the
Fisher information depends on the bandwidth :math:`h` as much as on the data.
Smoothing lowers Fisher information (Stam's inequality: :math:`1/g(p * \varphi_h)
\ge 1/g(p) + h^2`, so :math:`g(\hat p_h) \le 1/h^2` whatever the data), and a
small :math:`h` makes :math:`\hat p_h` a comb of narrow bumps whose
:math:`g` approaches :math:`1/h^2`. :func:`empirical` therefore reports
:math:`g` at :math:`h/2` and :math:`2h` too and issues a
:class:`~crlb.errors.BandwidthSensitivityWarning` with the three values; the
bootstrap interval covers the sampling variability at the chosen bandwidth
rule, not the choice of the rule. A parametric fit
(:func:`crlb.noise.fit_los_nlos`) has no such knob.

>>> import warnings
>>> from crlb.noise import Gaussian
>>> x = Gaussian(1.0).sample(400, rng=0)
>>> with warnings.catch_warnings(record=True) as caught:
...     warnings.simplefilter("always")
...     emp = empirical(x, n_bootstrap=0)
>>> caught[0].category.__name__, round(emp.bandwidth, 3)
('BandwidthSensitivityWarning', 0.271)
>>> round(emp.g_half, 2), round(emp.g, 2), round(emp.g_double, 2)   # the data's g is 1
(2.11, 1.08, 0.8)
"""

from __future__ import annotations

import hashlib
import math
import warnings
from dataclasses import KW_ONLY, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays, readonly
from crlb._lib.typing import SeedLike, ShapeLike
from crlb._lib.validate import fraction, integer, positive
from crlb.errors import BandwidthSensitivityWarning, InvalidParameterError, NotIdentifiableError

from ._base import NoiseModel, Scaled, as_array, finish
from ._data import as_errors

__all__ = ["EmpiricalFit", "EmpiricalNoise", "bandwidth_rule", "empirical"]

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)
_BLOCK = 1 << 21  # kernel terms evaluated at once (nodes x data)
_REACH = 12.0  # beyond 12 h from every datum the density is below e^-72 of its kernel peak
_PANEL = 2.0  # panel width in h: 20-point Gauss-Legendre is exact to 1e-13 on it
_TAIL = np.array([12.0, 17.0, 25.0, 38.0])
_MIN_ERRORS = 10


def bandwidth_rule(errors: ArrayLike, rule: str = "silverman") -> float:
    """A kernel bandwidth from the errors by a rule of thumb [m].

    Parameters
    ----------
    errors : array_like
        Measured errors [m].
    rule : {"silverman", "scott"}
        Silverman's robust rule :math:`0.9 \\min(sd, IQR/1.349)\\, n^{-1/5}`
        (the default: the spread of a skewed or mixed sample is not inflated
        by its tail), or Scott's :math:`1.06\\, sd\\, n^{-1/5}`.

    Returns
    -------
    float

    Raises
    ------
    InvalidParameterError
        An unknown rule, or errors that do not spread (all equal).

    Examples
    --------
    >>> round(bandwidth_rule([0.0, 1.0, 2.0, 3.0, 4.0], "scott"), 4)
    1.2147
    """
    x = as_errors(errors)
    # spreads of x / 2**e (|x / 2**e| < 1: no square overflows), scaled back exactly
    e = math.frexp(float(np.max(np.abs(x))))[1]
    with np.errstate(under="ignore"):
        x = np.ldexp(x, -e)
    sd = float(np.std(x, ddof=1)) if x.size > 1 else 0.0
    if rule == "scott":
        spread = sd
        factor = 1.06
    elif rule == "silverman":
        iqr = float(np.subtract(*np.quantile(x, [0.75, 0.25]))) / 1.3489795003921634
        spread = min(sd, iqr) if iqr > 0.0 else sd
        factor = 0.9
    else:
        raise InvalidParameterError(
            f"bandwidth must be a number [m], 'silverman' or 'scott', got {rule!r}",
            param="bandwidth",
        )
    if not spread > 0.0:
        raise InvalidParameterError(
            "the errors do not spread (all equal): no bandwidth", param="errors"
        )
    with np.errstate(over="ignore"):
        h = float(np.ldexp(factor * spread * x.size**-0.2, e))
    if not math.isfinite(h):
        raise InvalidParameterError(
            "the errors spread beyond the float range: no bandwidth", param="errors"
        )
    return h


@dataclass(frozen=True)
class EmpiricalNoise(Scaled):
    """Gaussian kernel density estimate of measured errors, as a noise model.

    Parameters
    ----------
    data : array_like, shape (n,)
        The measured errors [m] (stored sorted and read-only).
    bandwidth : float, keyword-only
        Kernel standard deviation h [m]; > 0.

    Raises
    ------
    InvalidParameterError
        Non-finite errors or a bandwidth that is not a positive number.

    Notes
    -----
    Two models are equal when their data and bandwidth are. ``logpdf`` is a
    log-sum-exp over the data, ``score`` the responsibility-weighted mean of
    :math:`(x_i - n)/h^2`; both cost O(n) per point. ``to_scipy()`` is a
    ``scipy.stats.Mixture`` of n normals (scipy 1.15 or later).

    Examples
    --------
    >>> p = EmpiricalNoise([-1.0, 1.0], bandwidth=0.5)
    >>> p, float(p.score(0.0)), p.var
    (EmpiricalNoise(n=2, bandwidth=0.5), 0.0, 1.25)
    """

    data: NDArray[np.float64] = field(repr=False, compare=False)
    _: KW_ONLY
    bandwidth: float
    _digest: str = field(init=False, repr=False)
    _memo: dict = field(init=False, repr=False, compare=False, default_factory=dict)

    def __post_init__(self) -> None:
        x = np.sort(as_errors(self.data, "data"))
        object.__setattr__(self, "data", readonly(x))
        object.__setattr__(self, "bandwidth", positive("bandwidth [m]", self.bandwidth))
        object.__setattr__(self, "_digest", hashlib.sha1(x.tobytes()).hexdigest())

    def __repr__(self) -> str:
        return f"EmpiricalNoise(n={self.data.size}, bandwidth={self.bandwidth:.6g})"

    def _evaluate(self, n: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """``(logpdf, score)`` at the flat points ``n``, in blocks of :data:`_BLOCK` terms.

        Each point's terms are scaled by its nearest datum's (the largest), found
        by bisection in the sorted data rather than by a pass over the block.
        The last result is kept: :mod:`crlb.information` asks for ``logpdf``
        and then ``score`` at the same quadrature nodes.
        """
        key = (n.size, hashlib.sha1(n.tobytes()).digest())
        if self._memo.get("key") == key:
            return self._memo["value"]
        x, h = self.data, self.bandwidth
        i = np.clip(np.searchsorted(x, n), 1, x.size - 1)
        nearest = np.where(np.abs(n - x[i - 1]) <= np.abs(n - x[i]), x[i - 1], x[i])
        z0 = (n - nearest) / h
        logp, score = np.empty(n.shape), np.empty(n.shape)
        step = max(1, _BLOCK // x.size)
        for start in range(0, n.size, step):
            where = slice(start, start + step)
            z = (n[where, None] - x[None, :]) / h
            w = np.exp(-0.5 * (z * z - z0[where, None] ** 2))
            total = w.sum(axis=1)
            logp[where] = np.log(total) - 0.5 * z0[where] ** 2
            score[where] = ((w @ x) / total - n[where]) / h**2
        value = (logp - self._log_norm(), score)
        self._memo.update(key=key, value=value)
        return value

    def _log_norm(self) -> float:
        return math.log(self.data.size) + math.log(self.bandwidth) + _LOG_SQRT_2PI

    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        x = as_array(n)
        return finish(self._evaluate(x.ravel())[0].reshape(x.shape))

    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        x = as_array(n)
        return finish(self._evaluate(x.ravel())[1].reshape(x.shape))

    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        gen = np.random.default_rng(rng)
        pick = gen.integers(0, self.data.size, size=size)
        return self.data[pick] + gen.normal(0.0, self.bandwidth, size=np.shape(pick))

    @property
    def mean(self) -> float:
        """Mean of the data, in measurement units."""
        e = math.frexp(float(np.max(np.abs(self.data))))[1]  # the sum of data / 2**e is finite
        return math.ldexp(float(np.mean(np.ldexp(self.data, -e))), e)

    @property
    def var(self) -> float:
        """Variance of the data (ddof 0) plus ``bandwidth**2``, in unit^2 (inf beyond floats)."""
        e = math.frexp(float(np.max(np.abs(self.data))))[1]  # |data / 2**e| < 1
        with np.errstate(over="ignore", under="ignore"):
            scaled = float(np.var(np.ldexp(self.data, -e))) + math.ldexp(self.bandwidth, -e) ** 2
            return float(np.ldexp(scaled, 2 * e))

    # the unit of the quadrature (crlb.information): a power of two near the bandwidth
    def _width(self) -> float:
        return self.bandwidth

    def _center(self) -> float:
        return float(self.data[self.data.size // 2])

    def _affine(self, center: float, factor: float) -> NoiseModel:
        with np.errstate(over="ignore"):  # refused below: a datum beyond floats in these units
            data = (self.data - center) * factor
        if not np.all(np.isfinite(data)):
            raise InvalidParameterError(f"{self!r}: data beyond the float range", param="data")
        return EmpiricalNoise(data, bandwidth=self.bandwidth * factor)

    @property
    def support(self) -> tuple[float, float]:
        return (-math.inf, math.inf)

    def regularity(self) -> str | None:
        return None

    def quadrature_points(self) -> NDArray[np.float64]:
        """Panels of width 2h wherever a datum lies within 12h; one panel across wider gaps."""
        h, x = self.bandwidth, self.data
        gaps = np.flatnonzero(np.diff(x) > 2.0 * _REACH * h)
        starts = np.concatenate([[x[0]], x[gaps + 1]]) - _REACH * h
        ends = np.concatenate([x[gaps], [x[-1]]]) + _REACH * h
        pts = [np.arange(a, b, _PANEL * h) for a, b in zip(starts, ends)]
        pts += [ends, x[0] - h * _TAIL, x[-1] + h * _TAIL]
        return np.unique(np.concatenate(pts))

    def to_scipy(self) -> Any:
        from scipy import stats

        if not hasattr(stats, "Mixture"):
            from crlb.errors import NoScipyEquivalentError

            raise NoScipyEquivalentError(self, "scipy.stats.Mixture needs scipy 1.15 or later")
        parts = [stats.Normal(mu=float(v), sigma=self.bandwidth) for v in self.data]
        return stats.Mixture(parts, weights=np.full(self.data.size, 1.0 / self.data.size))


def _fisher_information(model: NoiseModel) -> float:
    from crlb.information import fisher_information  # crlb.information imports crlb.noise

    return fisher_information(model)


@dataclass(frozen=True, eq=False)
class EmpiricalFit:
    """A kernel density estimate of measured errors with its Fisher information.

    Attributes
    ----------
    model : EmpiricalNoise
        The estimate (usable in :func:`crlb.network_bounds`).
    bandwidth : float
        The kernel standard deviation h [m].
    rule : str
        How h was chosen: ``"silverman"``, ``"scott"`` or ``"given"``.
    g : float
        :func:`crlb.fisher_information` of ``model`` [1/m^2].
    g_half, g_double : float
        The same at h/2 and 2h: how much of ``g`` is the bandwidth's.
    g_interval : ndarray, shape (2,)
        Bootstrap percentile interval of ``g`` at ``confidence`` (the rule
        applied to each resample); nan without bootstrap.
    g_bootstrap : ndarray, shape (B,)
        The bootstrap values of ``g``.
    confidence : float
        Level of ``g_interval``.
    n : int
        Number of errors.
    """

    model: EmpiricalNoise
    bandwidth: float
    rule: str
    g: float
    g_half: float
    g_double: float
    g_interval: NDArray[np.float64]
    g_bootstrap: NDArray[np.float64]
    confidence: float
    n: int

    def __post_init__(self) -> None:
        freeze_arrays(self)

    def summary(self) -> str:
        """A short report: h, g at h/2, h, 2h, and the interval."""
        lo, hi = self.g_interval
        return "\n".join(
            [
                f"empirical (Gaussian KDE): n = {self.n}, bandwidth h = {self.bandwidth:.5g} m "
                f"({self.rule})",
                f"  g = {self.g:.6g} 1/m^2 at h; {self.g_half:.6g} at h/2, {self.g_double:.6g} "
                f"at 2h (g <= 1/h^2 = {self.bandwidth**-2:.6g})",
                f"  {100 * self.confidence:g}% bootstrap interval [{lo:.6g}, {hi:.6g}] "
                f"({self.g_bootstrap.size} resamples)",
            ]
        )

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        return {
            "model": "empirical",
            "bandwidth": self.bandwidth,
            "rule": self.rule,
            "g": self.g,
            "g_half_bandwidth": self.g_half,
            "g_double_bandwidth": self.g_double,
            "g_interval": self.g_interval.tolist(),
            "confidence": self.confidence,
            "n_bootstrap": int(self.g_bootstrap.size),
            "n": self.n,
        }


def _bandwidth(x: NDArray[np.float64], bandwidth: float | str | None) -> tuple[float, str]:
    if bandwidth is None or isinstance(bandwidth, str):
        rule = bandwidth or "silverman"
        return bandwidth_rule(x, rule), rule
    return positive("bandwidth [m]", bandwidth), "given"


def empirical(
    errors: ArrayLike,
    bandwidth: float | str | None = None,
    *,
    n_bootstrap: int = 200,
    confidence: float = 0.95,
    rng: SeedLike = None,
) -> EmpiricalFit:
    """A Gaussian kernel density estimate of measured errors, with g and a bootstrap interval.

    Parameters
    ----------
    errors : array_like, shape (n,)
        Measured errors (measured minus true range) [m]; at least 10.
    bandwidth : float or {"silverman", "scott"}, optional
        The kernel standard deviation h [m], or a rule (default Silverman's
        robust rule, :func:`bandwidth_rule`).
    n_bootstrap : int, default 200
        Bootstrap resamples for the interval of g (0: no interval; else >= 20).
    confidence : float, default 0.95
        Level of the interval.
    rng : SeedLike, optional
        Seeds the bootstrap (one spawned generator per resample).

    Returns
    -------
    EmpiricalFit

    Warns
    -----
    BandwidthSensitivityWarning
        Always: g of a KDE depends on the bandwidth; the message gives g at
        h/2, h and 2h.

    Raises
    ------
    InvalidParameterError
        Non-finite errors, a bad bandwidth or bootstrap size.
    NotIdentifiableError
        Fewer than 10 errors (``reason="too_few_samples"``).

    Examples
    --------
    >>> import warnings
    >>> from crlb.noise import ExGaussian
    >>> x = ExGaussian(1.0, tau=3.0).sample(300, rng=1)
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")
    ...     fit = empirical(x, n_bootstrap=40, rng=2)
    >>> lo, hi = fit.g_interval
    >>> bool(lo < fit.g < hi), bool(fit.g_half > fit.g > fit.g_double)
    (True, True)
    """
    x = as_errors(errors)
    if x.size < _MIN_ERRORS:
        raise NotIdentifiableError(
            f"empirical: {x.size} errors: at least {_MIN_ERRORS} are needed for a density estimate",
            family="empirical",
            reason="too_few_samples",
        )
    h, rule = _bandwidth(x, bandwidth)
    conf = fraction("confidence", confidence, interval="(0, 1)")
    B = integer("n_bootstrap", n_bootstrap, minimum=0)
    if 0 < B < 20:
        raise InvalidParameterError(
            f"n_bootstrap must be 0 or at least 20, got {n_bootstrap!r}", param="n_bootstrap"
        )
    model = EmpiricalNoise(x, bandwidth=h)
    g = _fisher_information(model)
    g_half = _fisher_information(EmpiricalNoise(x, bandwidth=h / 2))
    g_double = _fisher_information(EmpiricalNoise(x, bandwidth=2 * h))
    warnings.warn(
        f"g of a kernel density estimate depends on its bandwidth: g = {g_half:.4g}, {g:.4g}, "
        f"{g_double:.4g} 1/m^2 at h/2, h = {h:.4g} m ({rule}), 2h; g <= 1/h^2 = {h**-2:.4g} "
        "whatever the data, and smoothing biases g low: prefer a parametric fit "
        "(crlb.noise.fit_los_nlos, compare_noise_models) where one fits",
        BandwidthSensitivityWarning,
        stacklevel=2,
    )
    boot = np.array(
        [
            _fisher_information(EmpiricalNoise(xb, bandwidth=_bandwidth(xb, bandwidth)[0]))
            for xb in (
                x[c.integers(0, x.size, x.size)] for c in np.random.default_rng(rng).spawn(B)
            )
        ]
    )
    q = [0.5 - 0.5 * conf, 0.5 + 0.5 * conf]
    interval = np.quantile(boot, q) if B else np.full(2, np.nan)
    return EmpiricalFit(
        model=model,
        bandwidth=h,
        rule=rule,
        g=g,
        g_half=g_half,
        g_double=g_double,
        g_interval=interval,
        g_bootstrap=boot,
        confidence=conf,
        n=x.size,
    )
