"""The interface every noise density of :mod:`crlb.noise` implements.

:class:`NoiseModel` names the methods :mod:`crlb.information` and the
simulators rely on; the helpers here are shared by the concrete models of
:mod:`crlb.noise._models`.
"""

from __future__ import annotations

import functools
import math
import sys
from abc import ABC, abstractmethod
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.typing import SeedLike, ShapeLike
from crlb._lib.validate import real
from crlb.errors import InvalidParameterError

__all__ = ["NoiseModel"]


def as_array(n: ArrayLike) -> NDArray[np.float64]:
    """``n`` as a float array (the argument of every density method)."""
    return np.asarray(n, dtype=float)


def finish(out: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return a numpy scalar for 0-d input, the array otherwise."""
    return out[()] if out.ndim == 0 else out


@functools.cache
def _random_variable_class(dist: Any) -> Any:
    from scipy import stats

    return stats.make_distribution(dist)


def random_variable(frozen: Any) -> Any:
    """The scipy >= 1.15 random variable equal to a frozen classic distribution.

    ``frozen`` must have been built with keyword arguments only (as every
    ``to_scipy`` of this package does), so its shapes, ``loc`` and ``scale``
    are in ``frozen.kwds``.
    """
    shapes = dict(frozen.kwds)
    loc, scale = shapes.pop("loc", 0.0), shapes.pop("scale", 1.0)
    return scale * _random_variable_class(frozen.dist)(**shapes) + loc


class NoiseModel(ABC):
    """Interface of a noise density :math:`p(n)` on the real line.

    Subclasses are frozen dataclasses (hashable, so :mod:`crlb.information` can
    cache :math:`g(p)` per model; equal when their parameters are equal). Every
    method is vectorized over numpy arrays; ``n`` is in measurement units (m for
    ranges).

    Examples
    --------
    >>> from crlb.noise import ExGaussian, NoiseModel
    >>> p = ExGaussian(1.0, tau=2.0)
    >>> isinstance(p, NoiseModel), p.mean, p.var, p.support
    (True, 2.0, 5.0, (-inf, inf))
    """

    @abstractmethod
    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        """Natural log of the density.

        Parameters
        ----------
        n : array_like
            Noise values, in measurement units.

        Returns
        -------
        ndarray or numpy scalar
            :math:`\\ln p(n)`, shaped like ``n`` (a numpy scalar for a scalar);
            ``-inf`` outside the support. Finite far in the tails where ``pdf``
            underflows.

        Raises
        ------
        ValueError
            If ``n`` cannot be converted to a float array (numpy's error).

        Examples
        --------
        >>> from crlb.noise import Gaussian
        >>> float(Gaussian(1.0).logpdf(-40.0))
        -800.9189385332047
        """

    def pdf(self, n: ArrayLike) -> NDArray[np.float64]:
        """Density, in 1/unit: ``exp(logpdf(n))``.

        Parameters
        ----------
        n : array_like
            Noise values, in measurement units.

        Returns
        -------
        ndarray or numpy scalar
            :math:`p(n)`, shaped like ``n``.

        Raises
        ------
        ValueError
            If ``n`` cannot be converted to a float array (numpy's error).

        Examples
        --------
        >>> from crlb.noise import Uniform
        >>> Uniform(0.0, high=4.0).pdf([1.0, 5.0]).tolist()
        [0.25, 0.0]
        """
        return np.exp(self.logpdf(n))

    @abstractmethod
    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        """Score :math:`\\partial_n \\ln p(n)`, in 1/unit.

        Parameters
        ----------
        n : array_like
            Noise values, in measurement units.

        Returns
        -------
        ndarray or numpy scalar
            The score, shaped like ``n``; nan where :math:`p(n) = 0` (and,
            for a mixture, where every component's ``logpdf`` is ``-inf``:
            below :math:`e^{-1.8 \\cdot 10^{308}}`); ``+-inf`` where it exceeds
            the float range.

        Raises
        ------
        ValueError
            If ``n`` cannot be converted to a float array (numpy's error).

        Examples
        --------
        >>> from crlb.noise import Gaussian
        >>> Gaussian(2.0, loc=1.0).score([1.0, 3.0]).tolist()
        [-0.0, -0.5]
        """

    @abstractmethod
    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        """Independent draws from the density.

        Parameters
        ----------
        size : int or tuple of int
            Number (or array shape) of draws.
        rng : SeedLike, optional
            Anything :func:`numpy.random.default_rng` accepts (a Generator is
            used as it is); fresh entropy if None.

        Returns
        -------
        ndarray, shape ``size``
            Draws, in measurement units.

        Raises
        ------
        ValueError
            If ``size`` is negative (numpy's error).

        Examples
        --------
        >>> from crlb.noise import ExGaussian
        >>> p = ExGaussian(1.0, tau=2.0)
        >>> bool((p.sample(5, rng=1) == p.sample(5, rng=1)).all()), p.sample((2, 3)).shape
        (True, (2, 3))
        """

    @property
    @abstractmethod
    def mean(self) -> float:
        """Mean :math:`E[n]`, in measurement units."""

    @property
    @abstractmethod
    def var(self) -> float:
        """Variance :math:`E[(n - E n)^2]`, in unit^2."""

    @property
    @abstractmethod
    def support(self) -> tuple[float, float]:
        """``(lower, upper)`` end points of the support (possibly infinite), in units."""

    @abstractmethod
    def regularity(self) -> str | None:
        """Whether the density meets the assumptions of Theorem 1.

        The density must be differentiable on the whole real line (no jump at
        the ends of its support) and take equal values at both ends of the
        support (limits at +-inf).

        Returns
        -------
        str or None
            None for a regular density, otherwise a sentence naming the violated
            condition (:mod:`crlb.information` puts it in its error message).

        Examples
        --------
        >>> from crlb.noise import Exponential, Gaussian
        >>> Gaussian(1.0).regularity() is None
        True
        >>> Exponential(1.0).regularity()[:36]
        'density is not differentiable at n=0'
        """

    @abstractmethod
    def quadrature_points(self) -> NDArray[np.float64]:
        """Breakpoints from the model's scales, for panels of composite quadrature.

        Returns
        -------
        ndarray, shape (k,)
            Points (not necessarily sorted or distinct), in units: multiples of
            each component's ``sigma`` around its centre and of ``tau`` along an
            exponential tail; :mod:`crlb.information` integrates between them.

        Examples
        --------
        >>> from crlb.noise import Uniform
        >>> Uniform(-1.0, high=2.0).quadrature_points().tolist()
        [-1.0, 2.0]
        """

    def standardized(self) -> tuple[NoiseModel, int]:
        """This density in units of its own length scale, for scale-free numerics.

        Returns
        -------
        unit : NoiseModel
            The density of ``(n - c) / 2**e``, with ``c`` a location of the
            model and ``2**e`` its narrowest length scale (a power of two, so
            the rescaling is exact): its narrowest scale is in ``[0.5, 1)``.
        e : int
            The binary exponent of the unit. The Fisher information is
            ``g(p) = g(unit) * 4**-e`` (location invariance and
            :math:`g(p(\\cdot / s)/s) = g(p)/s^2`).

        Raises
        ------
        InvalidParameterError
            If a location or length of the model does not fit in the float
            range in these units (a mixture whose components lie more than
            ~1e308 of its narrowest scale apart).

        Notes
        -----
        This default (for models defined outside :mod:`crlb.noise`) does not
        rescale: it returns ``(self, 0)``.

        Examples
        --------
        >>> from crlb.noise import Gaussian
        >>> Gaussian(3e6, loc=1e9).standardized()
        (Gaussian(sigma=0.7152557373046875, loc=0.0), 22)
        """
        return self, 0

    @abstractmethod
    def to_scipy(self) -> Any:
        """The equal distribution of :mod:`scipy.stats`.

        Returns
        -------
        scipy.stats distribution
            A frozen classic distribution (``norm``, ``exponnorm``, ``expon``,
            ``uniform``) for the single densities; a ``scipy.stats.Mixture``
            for a :class:`~crlb.noise.Mixture` (see there).

        Raises
        ------
        NoScipyEquivalentError
            If the installed scipy has no equivalent (a mixture before scipy 1.15).

        Examples
        --------
        >>> from crlb.noise import ExGaussian
        >>> ExGaussian(2.0, tau=6.0, loc=1.0).to_scipy().kwds
        {'K': 3.0, 'loc': 1.0, 'scale': 2.0}
        """


#: Smallest positive normal float: the least length any model accepts (1/length is finite).
TINY = sys.float_info.min


def length(owner: str, name: str, value: Any) -> float:
    """A length parameter: a finite float of at least :data:`TINY` (so ``1/value`` is finite)."""
    x = real(f"{owner}: {name}", value, minimum=0.0)
    if x < TINY:
        raise InvalidParameterError(
            f"{owner}: {name} must be at least {TINY!r} (the smallest normal float), got {value!r}",
            param=name,
        )
    return x


class Scaled(NoiseModel):
    """The models of :mod:`crlb.noise`: they express themselves in units of their own scale."""

    @abstractmethod
    def _width(self) -> float:
        """The narrowest length scale of the density (sigma of a Gaussian part)."""

    @abstractmethod
    def _center(self) -> float:
        """A location of the density (that of its narrowest part)."""

    @abstractmethod
    def _affine(self, center: float, factor: float) -> NoiseModel:
        """The density of ``(n - center) * factor``."""

    def standardized(self) -> tuple[NoiseModel, int]:
        e = math.frexp(self._width())[1]
        try:
            return self._affine(self._center(), math.ldexp(1.0, -e)), e
        except InvalidParameterError:
            raise InvalidParameterError(
                f"{self!r}: its locations and lengths do not fit in the float range in units "
                f"of its narrowest scale {self._width()!r}"
            ) from None


def scipy_stats() -> Any:
    from scipy import stats  # not at import: scipy.stats takes a while to load

    return stats


def scipy_version() -> str:
    import scipy

    return scipy.__version__
