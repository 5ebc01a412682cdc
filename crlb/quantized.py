r"""Fisher information of quantized RSS and of proximity (Patwari and Hero, 2003).

Log-normal shadowing: the power received over a link of length ``d`` is, in dB,

.. math::

    P = \mu(d) + \sigma_{dB} n, \qquad \mu(d) = P_0 - 10 n_p \log_{10} d,
    \qquad n \sim N(0, 1).

A quantized-RSS link observes only the level ``k`` of ``P`` among increasing
thresholds :math:`\tau_1 < \dots < \tau_{K-1}` [dB] (level ``k`` is
:math:`\tau_{k-1} \le P < \tau_k`, with :math:`\tau_0 = -\infty`,
:math:`\tau_K = +\infty`); a proximity link is the case ``K = 2``: the pair
detects each other when ``P`` exceeds one threshold. With
:math:`b_k = (\tau_k - \mu) / \sigma_{dB}`, level ``k`` has probability
:math:`P_k = \Phi(b_k) - \Phi(b_{k-1})` and the Fisher information of the level
about :math:`\mu` is

.. math::

    I(\mu) = \sum_{k=1}^{K} \frac{(\varphi(b_{k-1}) - \varphi(b_k))^2}{\sigma_{dB}^2 P_k}
    \quad [1/\mathrm{dB}^2],

at most :math:`1/\sigma_{dB}^2`, the information of the unquantized reading.
The link's information on the positions is :math:`I(\mu(d))\, \nabla\mu \nabla\mu^T`
with the RSS gradient :math:`\nabla\mu = -10 n_p / \ln 10 \cdot \mathrm{diff} / d^2`.

**No separation into g times geometry.** For the links of
:mod:`crlb.measurements` with additive noise, ``F = g F_G`` (Theorem 1): ``g``
does not depend on where the nodes are. Here ``I`` depends on the distance
through the quantizer (a link far beyond its threshold almost never fires and
carries almost nothing), so no noise model applies to these links: the noise
argument of :func:`crlb.fisher_matrix` is not used for them, and scaling a
network changes their information in a way no ``g`` reproduces.

Numerics: each level is computed in log space from
``log_ndtr`` (``log Phi``, numpy-only, equal to :func:`scipy.special.log_ndtr`
to a few ulp), on the side of the distribution where its
probability is not a difference of two numbers near 1; a level whose
probability underflows contributes 0 (never ``nan``), and so does a level
that cannot occur (both bounds infinite, the padding of
:func:`quantized_information`'s threshold arrays). Relative accuracy is near
1e-13 for levels wider than 1e-3 sigma (tested against mpmath).

Examples
--------
One threshold at the mean: the binary observation keeps ``2 / pi`` of the
information of the reading (``phi(0)^2 / (Phi(0) Phi(0)) = 2/pi``).

>>> import numpy as np
>>> from crlb.quantized import quantized_information
>>> i = quantized_information([-60.0], [4.0], [[-60.0]])
>>> bool(np.isclose(i[0] * 16.0, 2.0 / np.pi, rtol=1e-14))
True
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._lib.special import log_ndtr
from .errors import InvalidParameterError

__all__ = ["level_probabilities", "quantized_information"]

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)


def _standardized_bounds(
    mu: ArrayLike, sigma_db: ArrayLike, thresholds: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(lo, hi, sigma)``: the standardized bounds of every level, shape (L, K), and sigma (L,).

    NaN thresholds (the padding of rows with fewer thresholds) become ``+inf``:
    their levels are empty.
    """
    mu = np.atleast_1d(np.asarray(mu, dtype=float))
    sigma = np.broadcast_to(np.asarray(sigma_db, dtype=float), mu.shape)
    tau = np.asarray(thresholds, dtype=float)
    if tau.ndim != 2 or tau.shape[0] != mu.shape[0] or tau.shape[1] < 1:
        raise InvalidParameterError(
            f"thresholds must have shape (L, K - 1) with K - 1 >= 1 for L = {mu.shape[0]} "
            f"links, got shape {tau.shape}",
            param="thresholds",
        )
    bad = ~((sigma > 0) & np.isfinite(sigma))
    if bad.any():
        raise InvalidParameterError(
            f"sigma_db must be positive and finite [dB], got {float(sigma[bad][0])!r}",
            param="sigma_db",
        )
    _check_rows(tau)
    tau = np.where(np.isnan(tau), np.inf, tau)
    with np.errstate(over="ignore"):
        b = (tau - mu[:, None]) / sigma[:, None]
    inf = np.full((mu.shape[0], 1), np.inf)
    return np.concatenate([-inf, b], axis=1), np.concatenate([b, inf], axis=1), sigma


def _check_rows(tau: NDArray[np.float64]) -> None:
    """Each row: finite, strictly increasing thresholds, then only NaN padding (at least one)."""
    pad = np.isnan(tau)
    with np.errstate(invalid="ignore"):
        up = (np.diff(tau, axis=1) > 0) | pad[:, 1:]
    ok = ~pad[:, 0] & ~np.isinf(tau).any(axis=1) & (~pad[:, :-1] | pad[:, 1:]).all(axis=1)
    bad = np.flatnonzero(~(ok & up.all(axis=1)))
    if bad.size:
        r = int(bad[0])
        raise InvalidParameterError(
            "thresholds must be finite and strictly increasing along each row, at least one per "
            f"row (NaN only as padding at the end) [dB], got row {r}: {tau[r].tolist()}",
            param="thresholds",
        )


def _log_levels(
    lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """``(log P_k, log |phi(lo) - phi(hi)|, nonempty)`` for standardized bounds ``lo <= hi``.

    A level is mirrored to the lower half (``lo + hi <= 0``; both quantities are
    symmetric), where ``P = Phi(hi) (1 - Phi(lo) / Phi(hi))`` and
    ``phi(hi) - phi(lo) = -phi(hi) expm1((hi - lo)(hi + lo) / 2)`` have no
    cancellation beyond that of the level's own width.
    """
    nonempty = hi > lo
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        flip = lo + hi > 0
        lo, hi = np.where(flip, -hi, lo), np.where(flip, -lo, hi)
        log_hi = log_ndtr(hi)
        log_p = log_hi + np.log(-np.expm1(log_ndtr(lo) - log_hi))
        log_p[log_hi == -np.inf] = -np.inf  # Phi(hi) underflows even in log space
        log_dphi = -0.5 * hi * hi - _LOG_SQRT_2PI + np.log(-np.expm1(0.5 * (hi - lo) * (hi + lo)))
    return log_p, log_dphi, nonempty


def level_probabilities(
    mu: ArrayLike, sigma_db: ArrayLike, thresholds: ArrayLike
) -> NDArray[np.float64]:
    """Probability of each level of the quantized RSS, shape (L, K).

    Parameters
    ----------
    mu : array_like, shape (L,)
        Mean received power of each link [dB].
    sigma_db : array_like, shape (L,) or scalar
        Shadowing standard deviation [dB], positive.
    thresholds : array_like, shape (L, K - 1)
        Increasing thresholds of each link [dB]; NaN pads a row with fewer
        thresholds (its extra levels get probability 0).

    Returns
    -------
    ndarray, shape (L, K)
        ``P[l, k]``: the probability that link ``l`` reports level ``k``
        (``tau_{k-1} <= P < tau_k``); rows sum to 1.

    Raises
    ------
    InvalidParameterError
        ``thresholds`` is not a 2-D array with one row per link, a row is
        not strictly increasing (or starts with padding, or holds an
        infinity), or a ``sigma_db`` is not positive and finite.

    Examples
    --------
    >>> level_probabilities([0.0], 1.0, [[-1.0, 1.0]]).round(4)
    array([[0.1587, 0.6827, 0.1587]])
    """
    lo, hi, _ = _standardized_bounds(mu, sigma_db, thresholds)
    log_p, _, nonempty = _log_levels(lo, hi)
    with np.errstate(under="ignore"):
        return np.where(nonempty, np.exp(np.where(nonempty, log_p, 0.0)), 0.0)


def quantized_information(
    mu: ArrayLike, sigma_db: ArrayLike, thresholds: ArrayLike
) -> NDArray[np.float64]:
    r"""Fisher information of the quantized RSS level about its mean ``mu``, per link.

    Parameters
    ----------
    mu : array_like, shape (L,)
        Mean received power of each link [dB].
    sigma_db : array_like, shape (L,) or scalar
        Shadowing standard deviation [dB], positive.
    thresholds : array_like, shape (L, K - 1)
        Increasing thresholds of each link [dB], at least one; NaN pads a row
        with fewer thresholds.

    Returns
    -------
    ndarray, shape (L,)
        :math:`I = \sum_k (\varphi(b_{k-1}) - \varphi(b_k))^2 / (\sigma_{dB}^2 P_k)`
        [1/dB^2] (module notes), in ``[0, 1/sigma_db^2]``. A level whose
        probability underflows contributes 0; an information below the
        smallest normal float (2.2e-308) is 0.

    Raises
    ------
    InvalidParameterError
        As :func:`level_probabilities`.

    Examples
    --------
    Many thin levels keep almost all the information ``1/sigma^2`` of the reading:

    >>> import numpy as np
    >>> tau = np.linspace(-6.0, 6.0, 121)[None, :]  # levels 0.1 sigma wide
    >>> float(quantized_information([0.0], 1.0, tau)[0].round(5))
    0.99917
    """
    lo, hi, sigma = _standardized_bounds(mu, sigma_db, thresholds)
    log_p, log_dphi, nonempty = _log_levels(lo, hi)
    used = nonempty & (log_p > -np.inf)  # an underflowed level carries nothing
    with np.errstate(under="ignore", over="ignore", invalid="ignore"):
        terms = np.where(used, np.exp(np.where(used, 2.0 * log_dphi - log_p, -np.inf)), 0.0)
        info = terms.sum(axis=1) / (sigma * sigma)
    return np.where(info >= np.finfo(float).tiny, info, 0.0)
