"""Noise densities of range (or angle) measurements: LOS, NLOS and their mixture.

A measurement is ``theta = f(u) + n``; the noise ``n`` is drawn from a LOS density
with probability ``alpha`` and from an NLOS density otherwise (Section II of the
paper). This module holds the densities as small frozen (hashable) dataclasses:

* :class:`Gaussian` -- LOS thermal noise :math:`\\mathcal N(loc, \\sigma^2)`.
* :class:`ExGaussian` -- the paper's NLOS model: a Gaussian plus an independent
  exponential excess delay of mean ``tau``.
* :class:`Mixture` and :func:`los_nlos` -- ``alpha * LOS + (1 - alpha) * NLOS``.
* :class:`Exponential` and :class:`Uniform` -- irregular densities (a jump in the
  density), which Theorem 1 excludes; :mod:`crlb.information` refuses them.

Every parameter after the first is keyword-only (``ExGaussian(1.0, tau=5.0)``:
scipy's ``exponnorm`` takes its parameters in another order and meaning), and
the location is ``loc`` in every model. Every model has ``pdf``, ``logpdf`` and
``score`` (:math:`\\partial_n \\ln p(n)`), vectorized over numpy arrays,
``sample(size, rng=None)``, the properties ``mean``, ``var`` and ``support``,
``regularity()``, which returns ``None`` for a density meeting the assumptions
of Theorem 1 or the violated condition as a sentence, and ``to_scipy()``, the
equal :mod:`scipy.stats` distribution.

>>> from crlb.noise import Gaussian, ExGaussian, los_nlos
>>> p = los_nlos(0.7, Gaussian(1.0), ExGaussian(1.0, tau=3.0))
>>> round(p.mean, 12), round(p.var, 12)   # 0.3 * 3 and 0.7 * 1 + 0.3 * (10 + 9) - 0.9**2
(0.9, 5.59)
>>> p.regularity() is None
True
>>> float(p.score(0.0)) > 0   # LOS score is 0 at n = 0; the NLOS density still rises
True

Densities are evaluated in log space (the ex-Gaussian through ``log_ndtr`` and
``erfcx``, mixtures through ``logsumexp`` and responsibilities), so ``logpdf`` and
``score`` stay finite and accurate far in both tails where ``pdf`` underflows.

Ranges: every length (``sigma``, ``tau`` of :class:`Exponential`, the width of
:class:`Uniform`) is a finite float of at least 2.2e-308 (so its inverse is
finite), and an ex-Gaussian has ``tau / sigma`` in ``[1e-300, 1e300]``;
outside, the constructor raises :class:`~crlb.errors.InvalidParameterError`
naming the parameter. Inside, nothing overflows: ``mean`` and ``var`` are
``inf`` where they exceed the float range, and :func:`crlb.fisher_information`
works in units of the model's own scale (``NoiseModel.standardized``).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import KW_ONLY, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.special import erfcx, log_ndtr
from crlb._lib.typing import SeedLike, ShapeLike
from crlb._lib.validate import fraction, real
from crlb.errors import InvalidParameterError, NoScipyEquivalentError

from ._base import (
    TINY,
    NoiseModel,
    Scaled,
    as_array,
    finish,
    length,
    random_variable,
    scipy_stats,
    scipy_version,
)

__all__ = [
    "ExGaussian",
    "Exponential",
    "Gaussian",
    "Mixture",
    "Uniform",
    "los_nlos",
    "paper_mixture",
]

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)
_LOG2 = math.log(2.0)
_SQRT2 = math.sqrt(2.0)
_SQRT_2_OVER_PI = math.sqrt(2.0 / math.pi)

#: The range of tau/sigma of an ExGaussian: both the ratio and its inverse are normal floats.
RATIO_RANGE = (1e-300, 1e300)

# Where the ex-Gaussian score switches to the asymptotic series of the inverse
# Mills ratio (t = sigma/tau - (n - loc)/sigma >= _DEEP): phi(-t)/Phi(-t) - t =
# 1/t - 2/t^3 + 10/t^5 - 74/t^7 + O(t^-9) (relative truncation 706/t^8 < 1e-21), while
# the direct form phi/Phi - sigma/tau cancels two numbers of size t.
_DEEP = 1e3

# Quadrature breakpoints, in units of a component's scale (see quadrature_points):
# fine near the centre, graded in the tails. A Gaussian term beyond 38 sigma is
# below exp(-722) and an exponential tail beyond 45 tau below exp(-45) = 3e-20.
_GAUSS_OFFSETS = np.array(
    [0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5, 5.5, 6, 7, 8, 9, 10, 12, 14, 17, 20, 25, 30, 38],
    dtype=float,
)
_GAUSS_OFFSETS = np.concatenate([-_GAUSS_OFFSETS[:0:-1], _GAUSS_OFFSETS])
_EXP_OFFSETS = np.array(
    [0.25, 0.5, 1, 1.5, 2, 3, 4, 5, 6, 8, 10, 12, 15, 19, 24, 30, 37, 45], dtype=float
)


@dataclass(frozen=True)
class Gaussian(Scaled):
    """Gaussian noise :math:`\\mathcal N(loc, \\sigma^2)` (the LOS model).

    Parameters
    ----------
    sigma : float
        Standard deviation, in measurement units (m for ranges); finite and at
        least the smallest normal float (2.2e-308).
    loc : float, default 0.0, keyword-only
        Mean (bias), in measurement units.

    Raises
    ------
    InvalidParameterError
        If ``sigma`` is not in that range or a parameter is not a finite real
        number.

    Notes
    -----
    :math:`\\partial_n \\ln p(n) = -(n - loc)/\\sigma^2`, so
    :math:`g(p) = E[\\mathrm{score}^2] = 1/\\sigma^2` (Theorem 1). ``to_scipy()``
    is ``scipy.stats.norm(loc=loc, scale=sigma)``.

    Examples
    --------
    >>> Gaussian(2.0).score(1.0)
    np.float64(-0.25)
    >>> p = Gaussian(2.0, loc=1.0)
    >>> p.mean, p.var, p.to_scipy().kwds
    (1.0, 4.0, {'loc': 1.0, 'scale': 2.0})
    """

    sigma: float
    _: KW_ONLY
    loc: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma", length("Gaussian", "sigma", self.sigma))
        object.__setattr__(self, "loc", real("Gaussian: loc", self.loc))

    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        with np.errstate(over="ignore"):  # far tails: -inf, the limit
            z = (as_array(n) - self.loc) / self.sigma
            return finish(-0.5 * z * z - math.log(self.sigma) - _LOG_SQRT_2PI)

    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        with np.errstate(over="ignore"):  # a score beyond the float range: +-inf
            return finish(-((as_array(n) - self.loc) / self.sigma) / self.sigma)

    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        return np.random.default_rng(rng).normal(self.loc, self.sigma, size)

    @property
    def mean(self) -> float:
        """Mean ``loc``, in measurement units."""
        return self.loc

    @property
    def var(self) -> float:
        """Variance :math:`\\sigma^2`, in unit^2 (inf beyond the float range)."""
        return self.sigma * self.sigma

    @property
    def support(self) -> tuple[float, float]:
        return (-math.inf, math.inf)

    def regularity(self) -> str | None:
        return None

    def quadrature_points(self) -> NDArray[np.float64]:
        with np.errstate(over="ignore"):
            return self.loc + self.sigma * _GAUSS_OFFSETS

    def to_scipy(self) -> Any:
        return scipy_stats().norm(loc=self.loc, scale=self.sigma)

    def _width(self) -> float:
        return self.sigma

    def _center(self) -> float:
        return self.loc

    def _affine(self, center: float, factor: float) -> Gaussian:
        return Gaussian(self.sigma * factor, loc=(self.loc - center) * factor)


@dataclass(frozen=True)
class ExGaussian(Scaled):
    """Exponentially modified Gaussian: :math:`\\mathcal N(loc, \\sigma^2)` plus an
    independent exponential delay of mean ``tau`` (the paper's NLOS model).

    Parameters
    ----------
    sigma : float
        Standard deviation of the Gaussian part, in measurement units; finite
        and at least the smallest normal float (2.2e-308).
    tau : float, keyword-only
        Mean of the exponential excess delay, in measurement units; > 0, with
        ``tau / sigma`` in ``[1e-300, 1e300]``. As ``tau -> 0`` the density
        tends to the Gaussian: use :class:`Gaussian`.
    loc : float, default 0.0, keyword-only
        Mean of the Gaussian part, in measurement units.

    Raises
    ------
    InvalidParameterError
        If ``sigma`` or ``tau / sigma`` is outside its range, ``tau <= 0`` or
        a parameter is not a finite real number.

    Notes
    -----
    The same family as ``scipy.stats.exponnorm(K=tau/sigma, loc=loc,
    scale=sigma)``, which ``to_scipy()`` returns: scipy's shape ``K`` is the
    ratio, not ``tau`` (hence the keyword-only ``tau``). With :math:`x = n - loc`
    and :math:`u = x/\\sigma - \\sigma/\\tau`,

    .. math::

        p(n) = \\frac{1}{\\tau} e^{\\sigma^2/(2\\tau^2) - x/\\tau}\\, \\Phi(u)
             = \\frac{1}{2\\tau} e^{-x^2/(2\\sigma^2)}\\,
               \\mathrm{erfcx}(-u/\\sqrt 2),

    evaluated with ``log_ndtr`` for :math:`u \\ge 0` (as ``scipy.stats.exponnorm``
    does) and with the second form for :math:`u < 0`, where the first form
    subtracts two large numbers. The score is

    .. math::

        \\partial_n \\ln p = -\\frac{1}{\\tau} + \\frac{1}{\\sigma}
        \\frac{\\varphi(u)}{\\Phi(u)},

    with the inverse Mills ratio :math:`\\varphi/\\Phi` computed as
    ``exp(log phi - log_ndtr)`` for :math:`u \\ge 0` and as
    :math:`\\sqrt{2/\\pi}/\\mathrm{erfcx}(-u/\\sqrt2)` for :math:`u < 0` (the
    difference of logs loses all digits once :math:`u^2/2 \\gtrsim 10^{15}`). It tends
    to :math:`-(n - loc)/\\sigma^2` on the left and to :math:`-1/\\tau` on the right.
    Far left (:math:`t = -u \\ge 10^3`) the ratio minus :math:`t` comes from its
    asymptotic series :math:`1/t - 2/t^3 + 10/t^5 - 74/t^7` (and ``erfcx`` from
    :math:`\\sqrt{2/\\pi}(1 - t^{-2} + 3t^{-4} - 15t^{-6})/t`), so the score
    :math:`(\\varphi/\\Phi - \\sigma/\\tau)/\\sigma` keeps its digits when
    :math:`\\tau \\ll \\sigma` (the two terms cancel to :math:`-(n - loc)/\\sigma^2`).
    Every step is a product or quotient of numbers in the float range, so
    the density is evaluated for any ``sigma`` and ``tau / sigma`` in range.

    Examples
    --------
    >>> p = ExGaussian(1.0, tau=2.0)
    >>> p.mean, p.var
    (2.0, 5.0)
    >>> float(p.score(1e6))   # the exponential tail: -1/tau
    -0.5
    >>> float(p.to_scipy().var())
    5.0
    """

    sigma: float
    _: KW_ONLY
    tau: float
    loc: float = 0.0

    def __post_init__(self) -> None:
        sigma = length("ExGaussian", "sigma", self.sigma)
        tau = real("ExGaussian: tau", self.tau)
        if not tau > 0.0:
            raise InvalidParameterError(
                f"ExGaussian: tau must be > 0, got {self.tau!r} "
                "(tau -> 0 is the Gaussian: use Gaussian(sigma, loc=loc))",
                param="tau",
            )
        low, high = RATIO_RANGE
        if not low <= tau / sigma <= high:
            raise InvalidParameterError(
                f"ExGaussian: tau / sigma must be in [{low:g}, {high:g}], got tau={self.tau!r}, "
                f"sigma={self.sigma!r}"
                + (
                    " (below it the density is Gaussian(sigma, loc=loc + tau) to float precision)"
                    if tau / sigma < low
                    else ""
                ),
                param="tau",
            )
        object.__setattr__(self, "sigma", sigma)
        object.__setattr__(self, "tau", tau)
        object.__setattr__(self, "loc", real("ExGaussian: loc", self.loc))

    def _z_u(self, n: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``z = (n - loc) / sigma`` and ``u = z - sigma / tau``, at least 1-d."""
        z = np.atleast_1d((as_array(n) - self.loc) / self.sigma)
        return z, z - self.sigma / self.tau

    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        shape = np.shape(n)
        r = self.sigma / self.tau
        # Far tails overflow to -inf (the limit); erfcx(+inf) = 0 at n = -inf: log p = -inf.
        with np.errstate(over="ignore", divide="ignore"):
            z, u = self._z_u(n)
            out = np.empty_like(u)
            left = u < 0.0
            deep = -u >= _DEEP
            mid = left & ~deep
            right = ~left
            out[mid] = (
                -(_LOG2 + math.log(self.tau)) - 0.5 * z[mid] ** 2 + np.log(erfcx(-u[mid] / _SQRT2))
            )
            # erfcx(t/sqrt 2) = sqrt(2/pi) S / t with S = 1 - w^2 + 3 w^4 - 15 w^6 (w = 1/t)
            # and tau t = sigma (1 - z tau/sigma): no cancellation of log tau and log erfcx
            w2 = 1.0 / u[deep] ** 2
            out[deep] = (
                -_LOG_SQRT_2PI
                - math.log(self.sigma)
                - np.log1p(-z[deep] * (self.tau / self.sigma))
                - 0.5 * z[deep] ** 2
                + np.log1p(-w2 * (1.0 - w2 * (3.0 - 15.0 * w2)))
            )
            # sigma^2/(2 tau^2) - x/tau, as a product that cannot overflow to inf - inf
            out[right] = -math.log(self.tau) + r * (0.5 * r - z[right]) + log_ndtr(u[right])
        return finish(out.reshape(shape))

    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        shape = np.shape(n)
        r = self.sigma / self.tau
        # u = -inf: the ratio is +inf, the correct limit; far tails overflow to +-inf.
        with np.errstate(over="ignore", divide="ignore"):
            z, u = self._z_u(n)
            t = -u
            out = np.empty_like(u)  # sigma * score = phi(u) / Phi(u) - sigma / tau
            left = u < 0.0
            deep = t >= _DEEP
            mid = left & ~deep
            right = ~left
            out[mid] = _SQRT_2_OVER_PI / erfcx(t[mid] / _SQRT2) - r
            w = 1.0 / t[deep]
            w2 = w * w
            out[deep] = w * (1.0 - w2 * (2.0 - w2 * (10.0 - 74.0 * w2))) - z[deep]
            ur = u[right]
            out[right] = np.exp(-0.5 * ur * ur - _LOG_SQRT_2PI - log_ndtr(ur)) - r
            return finish((out / self.sigma).reshape(shape))

    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        gen = np.random.default_rng(rng)
        return gen.normal(self.loc, self.sigma, size) + gen.exponential(self.tau, size)

    @property
    def mean(self) -> float:
        """Mean ``loc + tau``, in measurement units."""
        return self.loc + self.tau

    @property
    def var(self) -> float:
        """Variance ``sigma**2 + tau**2``, in unit^2 (inf beyond the float range)."""
        return self.sigma * self.sigma + self.tau * self.tau

    @property
    def support(self) -> tuple[float, float]:
        return (-math.inf, math.inf)

    def regularity(self) -> str | None:
        return None

    def quadrature_points(self) -> NDArray[np.float64]:
        with np.errstate(over="ignore"):
            return np.concatenate(
                [self.loc + self.sigma * _GAUSS_OFFSETS, self.loc + self.tau * _EXP_OFFSETS]
            )

    def to_scipy(self) -> Any:
        k = self.tau / self.sigma
        return scipy_stats().exponnorm(K=k, loc=self.loc, scale=self.sigma)

    def _width(self) -> float:
        return self.sigma

    def _center(self) -> float:
        return self.loc

    def _affine(self, center: float, factor: float) -> ExGaussian:
        return ExGaussian(
            self.sigma * factor, tau=self.tau * factor, loc=(self.loc - center) * factor
        )


@dataclass(frozen=True)
class Mixture(Scaled):
    """Finite mixture :math:`p = \\sum_i w_i p_i` of noise models.

    Parameters
    ----------
    components : sequence of NoiseModel
        Component densities (stored as a tuple).
    weights : sequence of float, keyword-only
        Mixture weights, each in [0, 1], summing to 1 within 1e-12 (stored as a
        tuple). Components of weight 0 are ignored by every method.

    Raises
    ------
    InvalidParameterError
        If the lengths differ, a component is not a noise model, a weight is not
        a finite number in [0, 1], or the weights do not sum to 1.

    Notes
    -----
    ``logpdf`` is a log-sum-exp of :math:`\\ln w_i + \\ln p_i(n)`; the score is
    :math:`\\sum_i r_i(n)\\, \\partial_n \\ln p_i(n)` with responsibilities
    :math:`r_i = w_i p_i / p` computed in log space, never :math:`p'/p` with an
    underflowing :math:`p`. A mixture is regular iff every component of positive
    weight is.

    ``to_scipy()`` returns a ``scipy.stats.Mixture`` (scipy 1.15 or later;
    :class:`~crlb.errors.NoScipyEquivalentError` before) of the components of
    positive weight, nested mixtures flattened. It is a distribution of scipy's
    new infrastructure, so its methods are ``pdf``, ``logpdf``, ``cdf``,
    ``mean()``, ``variance()`` and ``sample(shape, rng=...)`` (not ``var``/``rvs``).

    Examples
    --------
    >>> m = Mixture([Gaussian(1.0), Gaussian(1.0, loc=4.0)], weights=[0.25, 0.75])
    >>> m.mean, m.var
    (3.0, 4.0)
    >>> float(m.to_scipy().variance())
    4.0
    """

    components: tuple[NoiseModel, ...]
    _: KW_ONLY
    weights: tuple[float, ...]

    def __post_init__(self) -> None:
        comps, weights = self.components, self.weights
        if isinstance(comps, NoiseModel) or not isinstance(comps, Sequence):
            raise InvalidParameterError(
                f"Mixture: components must be a sequence of noise models, got {comps!r}"
            )
        if isinstance(weights, str) or not isinstance(weights, Sequence | np.ndarray):
            raise InvalidParameterError(
                f"Mixture: weights must be a sequence of numbers, got {weights!r}"
            )
        comps, weights = tuple(comps), tuple(weights)
        if len(comps) == 0:
            raise InvalidParameterError("Mixture: components must not be empty")
        if len(comps) != len(weights):
            raise InvalidParameterError(
                f"Mixture: {len(comps)} components but {len(weights)} weights"
            )
        for i, c in enumerate(comps):
            if not isinstance(c, NoiseModel):
                raise InvalidParameterError(
                    f"Mixture: components[{i}] must be a noise model, got {c!r}"
                )
        w = tuple(fraction(f"Mixture: weights[{i}]", v) for i, v in enumerate(weights))
        total = math.fsum(w)
        if abs(total - 1.0) > 1e-12:
            raise InvalidParameterError(f"Mixture: weights must sum to 1, got sum {total!r}")
        object.__setattr__(self, "components", comps)
        object.__setattr__(self, "weights", w)

    def active(self) -> tuple[tuple[float, NoiseModel], ...]:
        """The components that count.

        Returns
        -------
        tuple of (float, NoiseModel)
            ``(weight, component)`` pairs of positive weight, in order.

        Examples
        --------
        >>> los_nlos(1.0, Gaussian(1.0), ExGaussian(1.0, tau=3.0)).active()
        ((1.0, Gaussian(sigma=1.0, loc=0.0)),)
        """
        return tuple((w, c) for w, c in zip(self.weights, self.components) if w > 0.0)

    def _log_terms(self, n: ArrayLike) -> NDArray[np.float64]:
        return np.stack([math.log(w) + np.asarray(c.logpdf(n)) for w, c in self.active()])

    @staticmethod
    def _logsumexp(terms: NDArray[np.float64]) -> NDArray[np.float64]:
        top = np.max(terms, axis=0)
        shift = np.where(np.isfinite(top), top, 0.0)
        with np.errstate(divide="ignore"):  # every term -inf: log(0) = -inf, the answer
            return shift + np.log(np.sum(np.exp(terms - shift), axis=0))

    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        return finish(self._logsumexp(self._log_terms(n)))

    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        terms = self._log_terms(n)
        logp = self._logsumexp(terms)
        inside = np.isfinite(logp)
        resp = np.exp(terms - np.where(inside, logp, 0.0))
        scores = np.stack([np.asarray(c.score(n)) for _, c in self.active()])
        # A component with zero responsibility may have an undefined (nan) score.
        out = np.sum(resp * np.where(resp > 0.0, scores, 0.0), axis=0)
        return finish(np.where(inside, out, np.nan))

    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        gen = np.random.default_rng(rng)
        w = np.array(self.weights)
        label = gen.choice(len(w), size=size, p=w / w.sum())
        out = np.empty(label.shape)
        for i, c in enumerate(self.components):
            hit = label == i
            if hit.any():
                out[hit] = c.sample(int(hit.sum()), rng=gen)
        return out

    @property
    def mean(self) -> float:
        """Mean :math:`\\sum_i w_i \\mu_i`, in measurement units."""
        return math.fsum(w * c.mean for w, c in self.active())

    @property
    def var(self) -> float:
        """Variance :math:`\\sum_i w_i (\\sigma_i^2 + \\mu_i^2) - \\mu^2`, in unit^2
        (inf beyond the float range)."""
        mu = self.mean
        if not math.isfinite(mu):
            return math.inf
        return math.fsum(w * (c.var + (c.mean - mu) * (c.mean - mu)) for w, c in self.active())

    @property
    def support(self) -> tuple[float, float]:
        ends = [c.support for _, c in self.active()]
        return (min(lo for lo, _ in ends), max(hi for _, hi in ends))

    def regularity(self) -> str | None:
        for i, (w, c) in enumerate(zip(self.weights, self.components)):
            reason = c.regularity() if w > 0.0 else None
            if reason is not None:
                return f"component {i} ({c!r}, weight {w:g}) is irregular: {reason}"
        return None

    def quadrature_points(self) -> NDArray[np.float64]:
        return np.concatenate([c.quadrature_points() for _, c in self.active()])

    def _narrowest(self) -> Scaled:
        return min((c for _, c in self.active()), key=lambda c: c._width())

    def _width(self) -> float:
        return self._narrowest()._width()

    def _center(self) -> float:
        return self._narrowest()._center()

    def _affine(self, center: float, factor: float) -> Mixture:
        active = self.active()
        return Mixture(
            [c._affine(center, factor) for _, c in active], weights=[w for w, _ in active]
        )

    def standardized(self) -> tuple[NoiseModel, int]:
        if all(isinstance(c, Scaled) for _, c in self.active()):
            return super().standardized()
        return self, 0  # a component defined elsewhere: no rescaling

    def _leaves(self) -> list[tuple[float, NoiseModel]]:
        """Active ``(weight, component)`` pairs with nested mixtures multiplied out."""
        out: list[tuple[float, NoiseModel]] = []
        for w, c in self.active():
            if isinstance(c, Mixture):
                out.extend((w * v, leaf) for v, leaf in c._leaves())
            else:
                out.append((w, c))
        return out

    def to_scipy(self) -> Any:
        stats = scipy_stats()
        if not (hasattr(stats, "Mixture") and hasattr(stats, "make_distribution")):
            raise NoScipyEquivalentError(
                self,
                "scipy.stats.Mixture needs scipy 1.15 or later (installed: "
                f"{scipy_version()}); use the model's own pdf, logpdf and sample",
            )
        leaves = self._leaves()
        weights = np.array([w for w, _ in leaves])
        parts = [random_variable(c.to_scipy()) for _, c in leaves]
        return stats.Mixture(parts, weights=weights / weights.sum())


def los_nlos(alpha: float, los: NoiseModel, nlos: NoiseModel) -> Mixture:
    """LOS/NLOS mixture ``alpha * los + (1 - alpha) * nlos`` (Section II).

    Parameters
    ----------
    alpha : float
        Probability that a measurement is LOS, in [0, 1].
    los, nlos : NoiseModel
        LOS and NLOS noise densities.

    Returns
    -------
    Mixture
        With ``components=(los, nlos)`` and ``weights=(alpha, 1 - alpha)``.

    Raises
    ------
    InvalidParameterError
        If ``alpha`` is not a finite number in [0, 1], or ``los`` or ``nlos`` is
        not a noise model.

    Examples
    --------
    >>> los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=3.0)).weights
    (0.5, 0.5)
    """
    a = fraction("los_nlos: alpha", alpha)
    return Mixture((los, nlos), weights=(a, 1.0 - a))


def paper_mixture(
    alpha: float, sigma: float, *, tau: float, nlos: str = "exgaussian"
) -> NoiseModel:
    """The paper's ranging noise: LOS ``N(0, sigma^2)``, NLOS the same plus an excess delay.

    The one place the command line, the vehicular scenario and the checks
    build the model of Section II from ``(alpha, sigma, tau)``.

    Parameters
    ----------
    alpha : float
        LOS fraction, in [0, 1].
    sigma : float
        Standard deviation of the Gaussian part [m]; > 0.
    tau : float, keyword-only
        Mean excess delay of an NLOS reading [m]; > 0.
    nlos : {"exgaussian", "gaussian"}, keyword-only
        ``"exgaussian"``: the NLOS noise is ``N(0, sigma^2)`` plus an
        exponential of mean ``tau`` (the paper's model); ``"gaussian"``: the
        Gaussian with the same mean ``tau`` and variance ``sigma^2 + tau^2``.

    Returns
    -------
    NoiseModel
        The LOS or NLOS model alone when ``alpha`` is 1 or 0, else
        :func:`los_nlos` of the two.

    Raises
    ------
    InvalidParameterError
        If a parameter is outside its domain or ``nlos`` is not one of the two
        names.

    Examples
    --------
    >>> paper_mixture(0.5, 1.0, tau=5.0).weights
    (0.5, 0.5)
    >>> paper_mixture(0.0, 1.0, tau=5.0, nlos="gaussian")
    Gaussian(sigma=5.0990195135927845, loc=5.0)
    """
    a = fraction("paper_mixture: alpha", alpha)
    los = Gaussian(sigma)
    if not isinstance(nlos, str):
        nlos = repr(nlos)  # refused below, by name
    if nlos == "gaussian":
        t = real("paper_mixture: tau", tau, minimum=0.0)
        delayed: NoiseModel = Gaussian(math.hypot(los.sigma, t), loc=t)  # no overflow in var
    elif nlos == "exgaussian":
        delayed = ExGaussian(sigma, tau=tau)
    else:
        raise InvalidParameterError(
            f"paper_mixture: nlos must be 'exgaussian' or 'gaussian', got {nlos!r}", param="nlos"
        )
    if a == 1.0:
        return los
    if a == 0.0:
        return delayed
    return los_nlos(a, los, delayed)


@dataclass(frozen=True)
class Exponential(Scaled):
    """Exponential noise of mean ``tau`` starting at ``loc`` (irregular).

    Parameters
    ----------
    tau : float
        Mean, in measurement units; finite and at least the smallest normal
        float (2.2e-308).
    loc : float, default 0.0, keyword-only
        Left end of the support, in measurement units.

    Raises
    ------
    InvalidParameterError
        If ``tau`` is not in that range or a parameter is not a finite real
        number.

    Notes
    -----
    The density jumps from 0 to :math:`1/\\tau` at ``loc``, so Theorem 1 does not
    apply: :func:`crlb.information.fisher_information` raises
    :class:`~crlb.errors.IrregularDensityError`. The score is :math:`-1/\\tau` on the
    support and nan outside it. ``to_scipy()`` is
    ``scipy.stats.expon(loc=loc, scale=tau)``.

    Examples
    --------
    >>> Exponential(2.0).regularity()[:32]
    'density is not differentiable at'
    >>> Exponential(2.0, loc=1.0).to_scipy().mean()
    np.float64(3.0)
    """

    tau: float
    _: KW_ONLY
    loc: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "tau", length("Exponential", "tau", self.tau))
        object.__setattr__(self, "loc", real("Exponential: loc", self.loc))

    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        with np.errstate(over="ignore"):  # far right: -inf, the limit
            x = as_array(n) - self.loc
            return finish(np.where(x >= 0.0, -math.log(self.tau) - x / self.tau, -np.inf))

    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        with np.errstate(over="ignore"):
            x = as_array(n) - self.loc
        return finish(np.where(x >= 0.0, -1.0 / self.tau, np.nan))

    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        return self.loc + np.random.default_rng(rng).exponential(self.tau, size)

    @property
    def mean(self) -> float:
        """Mean ``loc + tau``, in measurement units."""
        return self.loc + self.tau

    @property
    def var(self) -> float:
        """Variance ``tau**2``, in unit^2 (inf beyond the float range)."""
        return self.tau * self.tau

    @property
    def support(self) -> tuple[float, float]:
        return (self.loc, math.inf)

    def regularity(self) -> str | None:
        return (
            f"density is not differentiable at n={self.loc:g} and "
            f"p({self.loc:g}+)=1/tau={1.0 / self.tau:.6g} differs from p(-inf)=0 "
            f"(and from p(+inf)=0), so its Fisher information is not finite"
        )

    def quadrature_points(self) -> NDArray[np.float64]:
        with np.errstate(over="ignore"):
            return self.loc + self.tau * np.concatenate([[0.0], _EXP_OFFSETS])

    def to_scipy(self) -> Any:
        return scipy_stats().expon(loc=self.loc, scale=self.tau)

    def _width(self) -> float:
        return self.tau

    def _center(self) -> float:
        return self.loc

    def _affine(self, center: float, factor: float) -> Exponential:
        return Exponential(self.tau * factor, loc=(self.loc - center) * factor)


@dataclass(frozen=True)
class Uniform(Scaled):
    """Uniform noise on ``[low, high]`` (irregular).

    Parameters
    ----------
    low : float
        Left end of the support, in measurement units.
    high : float, keyword-only
        Right end of the support, in measurement units; ``> low``, with the
        width ``high - low`` a normal float (in [2.2e-308, 1.8e308]).

    Raises
    ------
    InvalidParameterError
        If ``low >= high``, the width is outside that range, or a parameter is
        not a finite real number.

    Notes
    -----
    ``high`` is keyword-only because scipy's ``uniform(loc, scale)`` takes a
    width, not an end. ``to_scipy()`` is
    ``scipy.stats.uniform(loc=low, scale=high - low)``.

    The paper states that the assumption of Theorem 1 "holds for ... uniform
    distribution". It does not: the density jumps from 0 to :math:`1/(high-low)`
    at both ends, so it is not differentiable there. Its values at the two ends
    are equal, which is why the stated condition :math:`p(UL) = p(LL)` seems to
    hold, but the score is 0 inside the support, so :math:`E[score^2]` would give
    :math:`g = 0` (an infinite bound), while the location family is not regular
    (the support moves with the location): its Fisher information is infinite and
    the CRLB does not apply (the sample midrange has variance
    :math:`O(1/N^2)`).

    Examples
    --------
    >>> Uniform(-1.0, high=1.0).var
    0.3333333333333333
    >>> Uniform(-1.0, high=1.0).to_scipy().support()
    (np.float64(-1.0), np.float64(1.0))
    """

    low: float
    _: KW_ONLY
    high: float

    def __post_init__(self) -> None:
        low = real("Uniform: low", self.low)
        high = real("Uniform: high", self.high)
        if not low < high:
            raise InvalidParameterError(
                f"Uniform: low must be < high, got low={self.low!r}, high={self.high!r}"
            )
        if not TINY <= high - low <= sys.float_info.max:
            raise InvalidParameterError(
                f"Uniform: high - low must be in [{TINY!r}, {sys.float_info.max!r}] (a normal "
                f"float), got low={self.low!r}, high={self.high!r}",
                param="high",
            )
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def _inside(self, n: ArrayLike) -> NDArray[np.bool_]:
        x = as_array(n)
        return (x >= self.low) & (x <= self.high)

    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        return finish(np.where(self._inside(n), -math.log(self.high - self.low), -np.inf))

    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        return finish(np.where(self._inside(n), 0.0, np.nan))

    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        return np.random.default_rng(rng).uniform(self.low, self.high, size)

    @property
    def mean(self) -> float:
        """Mean ``(low + high) / 2``, in measurement units."""
        return 0.5 * self.low + 0.5 * self.high

    @property
    def var(self) -> float:
        """Variance ``(high - low)**2 / 12``, in unit^2 (inf beyond the float range)."""
        width = self.high - self.low
        return width * width / 12.0

    @property
    def support(self) -> tuple[float, float]:
        return (self.low, self.high)

    def regularity(self) -> str | None:
        h = 1.0 / (self.high - self.low)
        return (
            f"density is not differentiable at n={self.low:g} and n={self.high:g}: it jumps "
            f"from 0 to 1/(high-low)={h:.6g} at both ends of its support; the score is 0 "
            "inside, so E[score^2]=0, but the location family is not regular (its support "
            "moves with the location) and its Fisher information is infinite, so the CRLB "
            "of Theorem 1 does not apply"
        )

    def quadrature_points(self) -> NDArray[np.float64]:
        return np.array([self.low, self.high])

    def to_scipy(self) -> Any:
        return scipy_stats().uniform(loc=self.low, scale=self.high - self.low)

    def _width(self) -> float:
        return self.high - self.low

    def _center(self) -> float:
        return self.low

    def _affine(self, center: float, factor: float) -> Uniform:
        return Uniform((self.low - center) * factor, high=(self.high - center) * factor)
