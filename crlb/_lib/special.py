"""Numpy-only special functions for the noise models: ``erfcx``, ``log_ndtr``, ``expit``, ``logit``.

``import scipy.special`` costs a quarter of a second (scipy 1.17 loads its
array-API layer with it), more than the whole of ``crlb g`` may take (issue
13). The noise models need only these four functions, so they are here,
vectorized over numpy arrays, with the same values as :mod:`scipy.special` to
a few units in the last place:

* :func:`erfcx` -- ``exp(x^2) erfc(x)`` for every real ``x``: for ``x >= 0``
  degree-9 polynomials on ``[0, 1/16)`` and on 16 pieces of each binade up to
  64 (one table, ``crlb._lib.special_coeffs``, generated from mpmath by
  ``tools/gen_special_coeffs.py``; one gather and one Horner pass for the whole
  array) and a continued fraction beyond; for
  ``x < 0`` the reflection ``2 exp(x^2) - erfcx(-x)`` with ``x^2`` carried
  exactly as a sum of two floats (so the relative error does not grow like
  ``x^2 eps``); ``inf`` below ``x = -26.63``, where it exceeds the float range.
* :func:`log_ndtr` -- ``log Phi(x)`` of the standard normal distribution
  function: ``log(erfcx(-x/sqrt 2)/2) - x^2/2`` for ``x < 0`` (three negative
  terms, no cancellation) and ``log1p(-erfcx(x/sqrt 2) exp(-x^2/2)/2)`` for
  ``x >= 0`` (``exp`` again of an exact ``x^2``).
* :func:`expit` and :func:`logit` -- the logistic function and its inverse.

Accuracy (tests/lib/test_special.py, against mpmath at 40 digits on dense
grids of ``x`` in ``[-26.6, 1e300]`` and ``[-1e150, 37.5]``, and against
scipy): relative error at most 4.5e-16 (2 ulp) for ``erfcx`` and 6.7e-16
(3 ulp) for ``log_ndtr`` wherever the result is a normal float (scipy 1.17
errs up to 3.6e-15 and 2.4e-13 there); nan stays nan.

>>> import numpy as np
>>> from crlb._lib.special import erfcx, log_ndtr
>>> float(erfcx(0.0)), bool(log_ndtr(0.0) == -np.log(2.0))
(1.0, True)
>>> erfcx(np.array([-30.0, np.inf, np.nan])).tolist()
[inf, 0.0, nan]
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import special_coeffs as _c

__all__ = ["erfcx", "expit", "log_ndtr", "logit"]

_TABLE = np.array(_c.TABLE.split(), dtype=float).reshape(-1, _c.DEGREE + 1)  # a row a piece
_ZERO_ROW = len(_TABLE) - 1  # the piece [0, 2^FIRST_EXPONENT)
_TABLE_START = 2.0**_c.FIRST_EXPONENT
_TABLE_END = 2.0 ** (_c.LAST_EXPONENT + 1)
_INV_SQRT_PI = 1.0 / math.sqrt(math.pi)
_SQRT1_2 = math.sqrt(0.5)
_SPLITTER = 2.0**27 + 1.0  # Dekker's split of a double into two 26-bit halves
# erfcx(x) >= 2 exp(x^2) - 1 exceeds the largest float below this; exp(x^2) is finite above it.
_OVERFLOW = -26.64
# Beyond this exp(-x^2/2) is 0 in double (exp(-800)); below it x^2 and its split are finite.
_GAUSS_ZERO = 40.0


def _values(x: ArrayLike) -> tuple[NDArray[np.float64], tuple[int, ...]]:
    """``x`` as a flat float array and its shape."""
    a = np.asarray(x, dtype=float)
    return a.ravel(), a.shape


def _shaped(out: NDArray[np.float64], shape: tuple[int, ...]) -> NDArray[np.float64]:
    out = out.reshape(shape)
    return out[()] if out.ndim == 0 else out


def _square(x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``x * x`` and its rounding error: ``hi + lo == x^2`` exactly (Dekker, |x| < 1e150)."""
    hi = x * x
    c = _SPLITTER * x
    xh = c - (c - x)
    xl = x - xh
    lo = ((xh * xh - hi) + 2.0 * xh * xl) + xl * xl
    return hi, lo


def _erfcx_nonneg(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """erfcx of ``x >= 0`` (or nan), elementwise."""
    if x.size == 0 or x.max() < _TABLE_END:  # the common case (nan compares False)
        return _erfcx_table(x)
    out = np.empty_like(x)
    far = x >= _TABLE_END
    nan = np.isnan(x)
    near = ~(far | nan)
    out[near] = _erfcx_table(x[near])
    out[nan] = np.nan
    # continued fraction (4 levels: relative truncation 3e-18 at x = 64); inf -> 0
    xf = x[far]
    with np.errstate(divide="ignore"):
        out[far] = _INV_SQRT_PI / (xf + 0.5 / (xf + 1.0 / (xf + 1.5 / (xf + 2.0 / xf))))
    return out


def _erfcx_table(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """erfcx on ``[0, 2^(LAST_EXPONENT + 1))`` from the tabulated pieces."""
    # piece j of binade [2^(e-1), 2^e): x = m 2^e with m in [1/2, 1), s = (2m - 1) SPLIT in
    # [0, SPLIT) (-SPLIT at x = 0); every step from x to t is exact
    m, e = np.frexp(x)
    s = m * (2.0 * _c.SPLIT)
    s -= _c.SPLIT
    j = s.astype(np.intp)
    t = s - j
    t *= 2.0
    t -= 1.0
    row = e * _c.SPLIT
    row += j
    row -= (_c.FIRST_EXPONENT + 1) * _c.SPLIT
    small = x < _TABLE_START
    if small.any():  # the last row: [0, 2^FIRST_EXPONENT) in t = x / 2^FIRST_EXPONENT
        np.copyto(t, x / _TABLE_START, where=small)
        np.copyto(row, _ZERO_ROW, where=small)
    coeffs = _TABLE.take(row, axis=0)  # (n, degree + 1): one gather, then Horner in t
    p = coeffs[:, -1].copy()
    for i in range(coeffs.shape[1] - 2, -1, -1):
        p *= t
        p += coeffs[:, i]
    return p


def _reflect(x: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float64]:
    """erfcx of ``x < 0`` from ``r = erfcx(-x)``: ``2 exp(x^2) - r`` (at least 1)."""
    xf = np.maximum(x, _OVERFLOW)  # below, inf (set at the end): keeps exp(x^2) finite
    hi, lo = _square(xf)
    big = np.exp(hi)  # exp(x^2) = big (1 + lo) to double precision (|lo| <= ulp(hi)/2)
    with np.errstate(over="ignore"):  # 2 big overflows for x in [-26.64, -26.63)
        out = 2.0 * (big + (big * lo - 0.5 * r))
    out[x < _OVERFLOW] = np.inf
    return out


def erfcx(x: ArrayLike) -> NDArray[np.float64]:
    """Scaled complementary error function ``exp(x**2) * erfc(x)``, elementwise.

    Parameters
    ----------
    x : array_like of float
        Any real values (``+-inf`` and nan included).

    Returns
    -------
    ndarray or float
        ``erfcx(x)``, of the shape of ``x`` (a numpy float for a scalar):
        ``inf`` for ``x < -26.63`` (beyond the float range), ``0`` at ``+inf``,
        about ``1 / (sqrt(pi) x)`` for large ``x``; nan for nan.

    Examples
    --------
    >>> from crlb._lib.special import erfcx
    >>> round(float(erfcx(1.0)), 15)
    0.427583576155807
    """
    x, shape = _values(x)
    out = _erfcx_nonneg(np.abs(x))
    neg = x < 0.0
    if neg.any():
        out[neg] = _reflect(x[neg], out[neg])
    return _shaped(out, shape)


def log_ndtr(x: ArrayLike) -> NDArray[np.float64]:
    """Logarithm of the standard normal distribution function, ``log Phi(x)``, elementwise.

    Parameters
    ----------
    x : array_like of float
        Any real values (``+-inf`` and nan included).

    Returns
    -------
    ndarray or float
        ``log Phi(x)``, of the shape of ``x``: about ``-x**2 / 2`` for large
        negative ``x`` (``-inf`` at ``-inf``), ``-Phi(-x)`` for large positive
        ``x`` (``-0.0`` from ``x = 38.5``, where it underflows); nan for nan.

    Examples
    --------
    >>> from crlb._lib.special import log_ndtr
    >>> round(float(log_ndtr(-10.0)), 10)
    -53.2312851505
    """
    x, shape = _values(x)
    r = _erfcx_nonneg(_SQRT1_2 * np.abs(x))  # erfcx(|x| / sqrt 2), both branches
    neg = x < 0.0
    if not neg.any():
        return _shaped(_log_ndtr_nonneg(x, r), shape)
    out = np.empty_like(x)
    xn = x[neg]
    with np.errstate(divide="ignore", over="ignore"):  # x = -inf: log 0 - inf = -inf
        # log(erfcx(-x/sqrt 2) / 2) - x^2/2: three negative terms, no cancellation
        out[neg] = np.log(0.5 * r[neg]) - (0.5 * xn) * xn
    pos = ~neg
    out[pos] = _log_ndtr_nonneg(x[pos], r[pos])
    return _shaped(out, shape)


def _log_ndtr_nonneg(x: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float64]:
    """log Phi of ``x >= 0`` (or nan) from ``r = erfcx(x / sqrt 2)``: ``log1p(-Phi(-x))``."""
    # Phi(-x) = r exp(-x^2/2) / 2 with exp of the exact x^2 = hi + lo; from x = 40 exp
    # underflows to 0 (and x^2 stays finite)
    hi, lo = _square(np.minimum(x, _GAUSS_ZERO))
    q = np.exp(-0.5 * hi)
    q *= 1.0 - 0.5 * lo
    q *= r
    q *= 0.5
    return np.log1p(-q)


def expit(x: ArrayLike) -> NDArray[np.float64]:
    """The logistic function ``1 / (1 + exp(-x))``, elementwise, without overflow.

    Parameters
    ----------
    x : array_like of float
        Any real values.

    Returns
    -------
    ndarray or float
        Values in ``[0, 1]``, of the shape of ``x``.

    Examples
    --------
    >>> from crlb._lib.special import expit
    >>> float(expit(0.0)), float(expit(-800.0))
    (0.5, 0.0)
    """
    x, shape = _values(x)
    e = np.exp(-np.abs(x))  # in (0, 1]: never overflows
    out = np.where(x >= 0.0, 1.0 / (1.0 + e), e / (1.0 + e))
    return _shaped(out, shape)


def logit(p: ArrayLike) -> NDArray[np.float64]:
    """The log-odds ``log(p / (1 - p))``, elementwise: the inverse of :func:`expit`.

    Parameters
    ----------
    p : array_like of float
        Probabilities in ``[0, 1]`` (``-inf`` at 0, ``inf`` at 1, nan outside).

    Returns
    -------
    ndarray or float
        The log-odds, of the shape of ``p``.

    Examples
    --------
    >>> from crlb._lib.special import logit
    >>> float(logit(0.5)), round(float(logit(0.75)), 15)
    (0.0, 1.09861228866811)
    """
    p, shape = _values(p)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.log(p) - np.log1p(-p)
    return _shaped(out, shape)
