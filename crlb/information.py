"""The Fisher information scalar g(p) of a noise density (Theorem 1).

The separation principle (Theorem 1 of the paper) factors the Fisher matrix of a
network with i.i.d. measurement noise of density :math:`p` as
:math:`F = g(p) F_G`, where :math:`F_G` depends only on the geometry and

.. math::

    g(p) = E\\left[\\left(\\partial_n \\ln p(n)\\right)^2\\right]
         = \\int \\frac{p'(n)^2}{p(n)}\\, dn \\quad [1/\\mathrm{unit}^2].

:func:`fisher_information` returns :math:`g` of any regular model of
:mod:`crlb.noise`; :func:`los_nlos_information` returns it (and
:math:`dg/d\\alpha`) along a whole curve of LOS fractions :math:`\\alpha`, which
is what Fig. 5 of the paper plots.

>>> from crlb.noise import Gaussian, ExGaussian, los_nlos
>>> from crlb.information import fisher_information, los_nlos_information
>>> fisher_information(Gaussian(2.0))        # closed form 1/sigma^2
0.25
>>> g = fisher_information(los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=3.0)))
>>> round(g, 10)   # below alpha / sigma^2 = 0.5: the LOS labels are unknown
0.4580028914
>>> curve = los_nlos_information([0.0, 0.5, 1.0], Gaussian(1.0), ExGaussian(1.0, tau=3.0))
>>> bool(abs(curve[1] - g) < 1e-12 * g), float(curve[2])
(True, 1.0)

Quadrature: the integrand :math:`p\\,s^2` (:math:`s` the score) is evaluated
as ``exp(logpdf + 2 log|score|)``, so nothing underflows to ``0 * inf``, on
composite 20-point Gauss-Legendre panels whose breakpoints come from the
model's scales (``NoiseModel.quadrature_points``: multiples of each
component's ``sigma`` around its centre and of ``tau`` along an exponential
tail). This reaches 1e-8 relative accuracy (tested against mpmath) for
:math:`\\sigma \\in [10^{-3}, 10^3]`, :math:`\\tau/\\sigma \\in [0.01, 100]` and
every :math:`\\alpha \\in [0, 1]`.

Scale: :math:`g` is computed for the model in units of its narrowest length
scale (``NoiseModel.standardized``: a power of two, so the rescaling is exact)
and multiplied by :math:`4^{-e}` at the end. Nothing overflows on the way for
any ``sigma`` and ``tau / sigma`` the models accept; a :math:`g` outside the
normal float range ``[2.2e-308, 1.8e308]`` (:math:`1/\\sigma^2` for
:math:`\\sigma` above about 6.7e153 or below 7.5e-155) is refused with
:class:`~crlb.errors.InvalidParameterError` rather than rounded to 0 or inf.
"""

from __future__ import annotations

import functools
import math
import sys

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb.noise import Gaussian, Mixture, NoiseModel

from .errors import CrlbError, InvalidParameterError, IrregularDensityError

__all__ = ["fisher_information", "los_nlos_information"]

# 20-point Gauss-Legendre panels integrate polynomials of degree 39 exactly; on
# panels no wider than the local scale of the density (half a sigma near a
# Gaussian centre) the error of an analytic integrand is far below 1e-12.
_GL_ORDER = 20
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_GL_ORDER)


def _quadrature(
    model: NoiseModel, original: NoiseModel | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Nodes and weights of composite Gauss-Legendre over the model's breakpoints.

    ``model`` is the standardized form of ``original`` (named in the error).
    """
    edges = np.unique(model.quadrature_points())
    if not np.all(np.isfinite(edges)):
        raise InvalidParameterError(
            f"the scales of {original or model!r} span more than the float range (a "
            "breakpoint of its quadrature overflows in units of its narrowest scale)",
            param="sigma",
        )
    mid = 0.5 * edges[1:] + 0.5 * edges[:-1]  # (a + b) / 2, exactly, without overflow
    half = 0.5 * edges[1:] - 0.5 * edges[:-1]
    nodes = (mid[:, None] + half[:, None] * _GL_X).ravel()
    weights = (half[:, None] * _GL_W).ravel()
    return nodes, weights


def _require_model(name: str, value: object) -> NoiseModel:
    if not isinstance(value, NoiseModel):
        raise InvalidParameterError(f"{name} must be a crlb.noise model, got {value!r}")
    return value


def _require_regular(name: str, model: NoiseModel) -> None:
    reason = model.regularity()
    if reason is not None:
        raise IrregularDensityError(
            f"{name} {model!r} violates the assumptions of Theorem 1: {reason}"
        )


def _p_score2(logp: NDArray[np.float64], score: NDArray[np.float64]) -> NDArray[np.float64]:
    """``p * score**2`` as ``exp(log p + 2 log|score|)`` (0 where the score is 0)."""
    with np.errstate(divide="ignore"):
        return np.exp(logp + 2.0 * np.log(np.abs(score)))


def _weighted(weight: NDArray[np.float64], value: NDArray[np.float64]) -> NDArray[np.float64]:
    """``weight * value``, 0 where the weight is 0 (a score there may be inf or nan)."""
    return weight * np.where(weight > 0.0, value, 0.0)


def _checked(value: NDArray[np.float64] | float, what: str) -> NDArray[np.float64] | float:
    if not np.all(np.isfinite(value)):
        raise CrlbError(f"quadrature of {what} did not give a finite value: {value!r}")
    return value


# g * 4**-e is a normal float iff the binary exponent of the result lies here
# (frexp convention, mantissa in [0.5, 1)).
_MIN_EXP, _MAX_EXP = sys.float_info.min_exp, sys.float_info.max_exp


def _to_units(
    g_unit: NDArray[np.float64] | float, e: int, what: str, *, underflow: bool = False
) -> NDArray[np.float64]:
    """``g_unit * 4**-e`` (exact), refusing a result outside the normal float range.

    With ``underflow`` (for ``dg``, known only to ~1e-13 g anyway) a result
    below the smallest normal float rounds towards 0 instead of being refused.
    """
    g_unit = np.asarray(g_unit, dtype=float)
    mant, exp = np.frexp(g_unit)
    exp = exp - 2 * e
    outside = exp > _MAX_EXP if underflow else (exp > _MAX_EXP) | (exp < _MIN_EXP)
    bad = (g_unit != 0) & outside
    if bad.any():
        i = int(np.flatnonzero(bad.ravel())[0])
        log10 = (math.log2(abs(float(mant.ravel()[i]))) + float(exp.ravel()[i])) * math.log10(2)
        side = "above the largest" if exp.ravel()[i] > _MAX_EXP else "below the smallest normal"
        raise InvalidParameterError(
            f"{what} is about 1e{log10:.0f} 1/unit^2, {side} float: outside the float range "
            f"[{sys.float_info.min:.3g}, {sys.float_info.max:.3g}] 1/unit^2 (for a Gaussian, "
            "sigma in [7.5e-155, 6.7e153]); express the lengths in another unit",
            param="sigma",
        )
    return np.ldexp(mant, exp)


def fisher_information(noise: NoiseModel) -> float:
    """Fisher information :math:`g(p)` of a location noise density (Theorem 1).

    Parameters
    ----------
    noise : NoiseModel
        A regular model from :mod:`crlb.noise` (hashable: results are cached).

    Returns
    -------
    float
        :math:`g(p) = E[(\\partial_n \\ln p(n))^2]`, in 1/unit^2 (1/m^2 for ranges
        in m).

    Raises
    ------
    IrregularDensityError
        If the density violates the assumptions of Theorem 1 (an
        :class:`~crlb.noise.Exponential`, a :class:`~crlb.noise.Uniform`, or a
        mixture with such a component of positive weight); the message names the
        violated condition and the model.
    InvalidParameterError
        If ``noise`` is not a noise model.

    Notes
    -----
    A :class:`~crlb.noise.Gaussian` (and a mixture whose only component of
    positive weight is one) gives the closed form :math:`1/\\sigma^2`. Otherwise

    .. math:: g(p) = \\int_{-\\infty}^{\\infty} e^{\\ln p(n) + 2 \\ln|s(n)|}\\, dn,
       \\qquad s = \\partial_n \\ln p,

    by composite Gauss-Legendre quadrature (see the module docstring); for the
    mixture :math:`\\alpha p_{LOS} + (1-\\alpha) p_{NLOS}` this is the paper's
    :math:`\\int (\\alpha p'_{LOS} + (1-\\alpha) p'_{NLOS})^2 /
    (\\alpha p_{LOS} + (1-\\alpha) p_{NLOS})\\, dn`.

    The paper says the assumption of Theorem 1 "holds for ... uniform
    distribution"; it does not (see :class:`~crlb.noise.Uniform`): the uniform
    density jumps at both ends of its support, the score is 0 inside it, and the
    location family has infinite Fisher information, so the CRLB does not apply.

    Examples
    --------
    >>> from crlb.noise import ExGaussian, Exponential
    >>> round(fisher_information(ExGaussian(1.0, tau=1.0)), 10)
    0.5882157523
    >>> fisher_information(Exponential(1.0))
    Traceback (most recent call last):
    ...
    crlb.errors.IrregularDensityError: noise Exponential(tau=1.0, loc=0.0) violates ...
    """
    _require_model("noise", noise)
    try:
        hash(noise)
    except TypeError:
        return _fisher_information(noise)
    return _fisher_information_cached(noise)


@functools.lru_cache(maxsize=4096)
def _fisher_information_cached(noise: NoiseModel) -> float:
    return _fisher_information(noise)


def _fisher_information(noise: NoiseModel) -> float:
    _require_regular("noise", noise)
    if isinstance(noise, Mixture) and len(noise.active()) == 1:
        return fisher_information(noise.active()[0][1])
    unit, e = noise.standardized()
    if isinstance(unit, Gaussian):
        g = 1.0 / unit.sigma**2
    else:
        nodes, weights = _quadrature(unit, noise)
        integrand = _p_score2(np.asarray(unit.logpdf(nodes)), np.asarray(unit.score(nodes)))
        g = _checked(math.fsum(weights * integrand), f"g for {noise!r}")
    return float(_to_units(g, e, f"g of {noise!r}"))


def _alpha_array(alpha: ArrayLike) -> NDArray[np.float64]:
    try:  # numbers only: not "0.5", not True (numpy would convert both)
        a = np.asarray(alpha)
        if a.dtype.kind == "O":
            a = np.asarray(alpha, dtype=float)
    except (TypeError, ValueError):
        a = np.asarray("")  # refused just below
    if a.dtype.kind not in "iuf":
        raise InvalidParameterError(
            f"alpha must be numbers in [0, 1], got {alpha!r:.80}", param="alpha"
        )
    a = a.astype(float)
    bad = ~(np.isfinite(a) & (a >= 0.0) & (a <= 1.0))
    if bad.any():
        i = np.argwhere(bad)[0]
        where = f"alpha[{', '.join(str(int(k)) for k in i)}]" if a.ndim else "alpha"
        raise InvalidParameterError(f"{where} must be in [0, 1], got {float(a[tuple(i)])!r}")
    return a


def los_nlos_information(
    alpha: ArrayLike, los: NoiseModel, nlos: NoiseModel, *, derivative: bool = False
) -> NDArray[np.float64] | tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:math:`g` of ``alpha * los + (1 - alpha) * nlos`` along an array of ``alpha``.

    Parameters
    ----------
    alpha : array_like
        LOS fractions, each in [0, 1]; any shape.
    los, nlos : NoiseModel
        LOS and NLOS densities (regular wherever their weight is positive).
    derivative : bool, default False
        Also return :math:`dg/d\\alpha`.

    Returns
    -------
    g : ndarray
        Fisher information at each ``alpha``, in 1/unit^2, shaped like ``alpha``.
    dg : ndarray
        Only if ``derivative``: :math:`dg/d\\alpha`, in 1/unit^2.

    Raises
    ------
    InvalidParameterError
        If an ``alpha`` is not a finite number in [0, 1] or a model is not a noise
        model.
    IrregularDensityError
        If ``los`` (with some ``alpha > 0``) or ``nlos`` (with some ``alpha < 1``)
        violates the assumptions of Theorem 1.

    Notes
    -----
    With :math:`p = \\alpha p_L + (1-\\alpha) p_N` and :math:`s = p'/p`,

    .. math::

        g(\\alpha) = \\int p\\, s^2\\, dn, \\qquad
        \\frac{dg}{d\\alpha} = \\int \\left[2 s (p_L' - p_N') - s^2 (p_L - p_N)
        \\right] dn,

    differentiating the paper's mixture formula under the integral. The
    component log-densities and scores are evaluated once on shared quadrature
    nodes and combined per ``alpha`` by broadcasting: the score of the mixture is
    :math:`s = r_L s_L + r_N s_N` with responsibilities :math:`r` from log space,
    and :math:`p_L' = p_L s_L`. At ``alpha`` exactly 0 or 1 the value is
    :func:`fisher_information` of the remaining component (the closed form for a
    Gaussian). :math:`g` is convex in :math:`\\alpha` (Fisher information is
    convex in the density), so :math:`dg/d\\alpha` is non-decreasing.

    Examples
    --------
    >>> from crlb.noise import Gaussian, ExGaussian
    >>> g, dg = los_nlos_information(
    ...     [0.0, 1.0], Gaussian(1.0), ExGaussian(1.0, tau=3.0), derivative=True)
    >>> bool(dg[0] < dg[1])
    True
    """
    a = _alpha_array(alpha)
    _require_model("los", los)
    _require_model("nlos", nlos)
    if np.any(a > 0.0):
        _require_regular("los", los)
    if np.any(a < 1.0):
        _require_regular("nlos", nlos)
    flat = a.ravel()
    ends = {1.0: los, 0.0: nlos}
    pair = Mixture((los, nlos), weights=(0.5, 0.5))
    unit, e = pair.standardized()
    what = f"g(alpha) of alpha {los!r} + (1 - alpha) {nlos!r}"
    los, nlos = unit.components  # the same pair in units of 2**e (scale-free)
    nodes, weights = _quadrature(unit, pair)
    log_l, log_n = np.asarray(los.logpdf(nodes)), np.asarray(nlos.logpdf(nodes))
    s_l, s_n = np.asarray(los.score(nodes)), np.asarray(nlos.score(nodes))
    with np.errstate(divide="ignore"):  # log(0) = -inf at alpha = 0 or 1: weight 0
        term_l = np.log(flat)[:, None] + log_l
        term_n = np.log1p(-flat)[:, None] + log_n
    logp = np.logaddexp(term_l, term_n)
    shift = np.where(np.isfinite(logp), logp, 0.0)  # p = 0 at a node: both terms weigh 0
    s = _weighted(np.exp(term_l - shift), s_l) + _weighted(np.exp(term_n - shift), s_n)
    g = _p_score2(logp, s) @ weights
    inner = (flat > 0.0) & (flat < 1.0)
    g[inner] = _to_units(_checked(g[inner], "g(alpha)"), e, what)
    for value, model in ends.items():  # one component alone: its own g, in its own scale
        if np.any(flat == value):
            g[flat == value] = fisher_information(model)
    g = g.reshape(a.shape)
    if not derivative:
        return g[()] if g.ndim == 0 else g
    p_l, p_n = np.exp(log_l), np.exp(log_n)
    s2 = s * s
    integrand = _weighted(p_l, 2.0 * s * s_l - s2) - _weighted(p_n, 2.0 * s * s_n - s2)
    dg = _checked(integrand @ weights, "dg/dalpha")
    dg = _to_units(dg, e, "dg/dalpha", underflow=True).reshape(a.shape)
    if g.ndim == 0:
        return g[()], dg[()]
    return g, dg
