"""Checks of parameters (numbers, counts, fractions, 2-D positions) shared by every module.

Each function returns the value as a plain Python number, or raises
:class:`~crlb.errors.InvalidParameterError` with a message that names the
parameter, the domain it must lie in (with the unit, where one is given) and
the value received:

>>> from crlb._lib.validate import fraction, integer, positive, real
>>> real("sigma", 2)
2.0
>>> real("speed", -1.0, unit="m/s", minimum=0.0, strict=False)
Traceback (most recent call last):
...
crlb.errors.InvalidParameterError: speed must be >= 0 [m/s], got -1.0
>>> positive("radius", float("inf"), unit="m")
Traceback (most recent call last):
...
crlb.errors.InvalidParameterError: radius must be a positive finite number [m], got inf
>>> integer("n_agents", 0, minimum=1)
Traceback (most recent call last):
...
crlb.errors.InvalidParameterError: n_agents must be an integer >= 1, got 0
>>> fraction("rtol", 1.0, interval="[0, 1)")
Traceback (most recent call last):
...
crlb.errors.InvalidParameterError: rtol must be in [0, 1), got 1.0

The error's :attr:`~crlb.errors.CrlbError.param` is the parameter's name:
``name`` itself, or its last part when ``name`` reads ``"Owner: parameter"``
(``"Gaussian: sigma"`` gives ``param="sigma"``), so a caller that knows where
the value came from can name the key without reading the message:

>>> try:
...     real("Gaussian: sigma", -1.0, minimum=0.0)
... except InvalidParameterError as exc:
...     print(exc.param)
sigma

A number is any :class:`numbers.Real` (Python and numpy ints and floats)
except a boolean: ``True`` is an int to Python, but never a radius. Strings
are not numbers either, even when :func:`float` would parse them.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crlb.errors import InvalidParameterError

from .quote import quote

__all__ = [
    "degrees",
    "fraction",
    "integer",
    "is_real",
    "mask_range",
    "positions_2d",
    "positive",
    "real",
    "real_array",
]


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def _error(name: str, message: str) -> InvalidParameterError:
    """The error for parameter ``name``; its ``param`` drops an ``"Owner: "`` prefix."""
    return InvalidParameterError(message, param=name.rpartition(": ")[2])


def is_real(value: Any) -> bool:
    """Whether ``value`` is a real number to crlb: a :class:`numbers.Real` but not a bool.

    Examples
    --------
    >>> is_real(np.float32(1.5)), is_real(True), is_real("1.5")
    (True, False, False)
    """
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _number(name: str, value: Any, unit: str) -> float:
    """``value`` as a float if it is a real number (not a bool), else raise."""
    if not is_real(value):
        raise _error(name, f"{name} must be a real number{_unit(unit)}, got {value!r}")
    return float(value)


def real(
    name: str,
    value: Any,
    *,
    unit: str = "",
    minimum: float | None = None,
    strict: bool = True,
    allow_inf: bool = False,
) -> float:
    """``value`` as a float: a real number, finite unless ``allow_inf``, above ``minimum``.

    Parameters
    ----------
    name : str
        What the message calls the parameter (``"sigma"``, ``"Gaussian: sigma"``).
    value : object
        The value received.
    unit : str, optional
        Unit shown in the message (``"m"`` gives ``[m]``); none by default.
    minimum : float, optional
        Lower bound; no bound if None.
    strict : bool, optional
        ``value > minimum`` if True (default), ``value >= minimum`` if False.
    allow_inf : bool, optional
        Accept ``+inf`` (and ``-inf`` when there is no ``minimum``); NaN is
        never accepted.

    Returns
    -------
    float

    Raises
    ------
    InvalidParameterError
        ``value`` is not a real number (a bool or a string is not), is NaN,
        is infinite without ``allow_inf``, or is not above ``minimum``.

    Examples
    --------
    >>> real("prior_sigma", float("inf"), unit="m", minimum=0.0, allow_inf=True)
    inf
    >>> real("Gaussian: sigma", 0.0, minimum=0.0)
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: Gaussian: sigma must be > 0, got 0.0
    """
    x = _number(name, value, unit)
    u = _unit(unit)
    if math.isnan(x) or (math.isinf(x) and not allow_inf):
        if not allow_inf:
            raise _error(name, f"{name} must be finite{u}, got {value!r}")
        if minimum is None:
            raise _error(name, f"{name} must not be NaN{u}, got {value!r}")
    if minimum is not None and not (x > minimum if strict else x >= minimum):
        rel = ">" if strict else ">="
        inf = " (inf allowed)" if allow_inf else ""
        raise _error(name, f"{name} must be {rel} {minimum:g}{inf}{u}, got {value!r}")
    return x


def positive(name: str, value: Any, *, unit: str = "", allow_inf: bool = False) -> float:
    """``value`` as a float > 0, finite unless ``allow_inf``.

    Accepts what ``real(name, value, unit=unit, minimum=0, allow_inf=allow_inf)``
    accepts; only the message differs: "must be a positive finite number"
    (the wording of the lengths, areas and Fisher informations of design,
    placement, scaling, network and montecarlo) rather than "must be > 0"
    (that of the noise and scenario parameters).

    Raises
    ------
    InvalidParameterError
        ``value`` is not a real number, is NaN, is not > 0, or is infinite
        without ``allow_inf``.

    Examples
    --------
    >>> positive("size", 2)
    2.0
    >>> positive("radius", -1, allow_inf=True)
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: radius must be a positive number (inf allowed), got -1
    """
    x = _number(name, value, unit)
    if not x > 0 or (math.isinf(x) and not allow_inf):  # `not x > 0` also catches NaN
        what = "a positive number (inf allowed)" if allow_inf else "a positive finite number"
        raise _error(name, f"{name} must be {what}{_unit(unit)}, got {value!r}")
    return x


def integer(name: str, value: Any, *, minimum: int | None = None) -> int:
    """``value`` as an int: an integer (Python or numpy, not a bool), at least ``minimum``.

    Floats are refused even when integral (``3.0``): counts and seeds are ints.

    Raises
    ------
    InvalidParameterError
        ``value`` is not an integer, or is below ``minimum``.

    Examples
    --------
    >>> integer("seed", np.int64(7), minimum=0)
    7
    >>> integer("budget", 2.0)
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: budget must be an integer, got 2.0
    """
    ok = isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
    if not ok or (minimum is not None and value < minimum):
        at_least = "" if minimum is None else f" >= {minimum}"
        raise _error(name, f"{name} must be an integer{at_least}, got {value!r}")
    return int(value)


_INTERVALS = ("[0, 1]", "[0, 1)", "(0, 1]", "(0, 1)")


def fraction(name: str, value: Any, *, interval: str = "[0, 1]") -> float:
    """``value`` as a float in the unit interval, closed or open at either end.

    Parameters
    ----------
    name : str
        What the message calls the parameter.
    value : object
        The value received.
    interval : {"[0, 1]", "[0, 1)", "(0, 1]", "(0, 1)"}, optional
        The interval, in the usual notation (a bracket includes the end, a
        parenthesis excludes it); closed by default.

    Raises
    ------
    InvalidParameterError
        ``value`` is not a real number, is not finite, or is outside the interval.

    Examples
    --------
    >>> fraction("alpha", 1)
    1.0
    >>> fraction("confidence", 1.0, interval="(0, 1)")
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: confidence must be in (0, 1), got 1.0
    """
    if interval not in _INTERVALS:  # a programming error in crlb, not a user's
        raise ValueError(f"interval must be one of {_INTERVALS}, got {interval!r}")
    x = real(name, value)
    low_ok = x >= 0.0 if interval[0] == "[" else x > 0.0
    high_ok = x <= 1.0 if interval[-1] == "]" else x < 1.0
    if not (low_ok and high_ok):
        raise _error(name, f"{name} must be in {interval}, got {value!r}")
    return x


def positions_2d(name: str, value: Any) -> NDArray[np.float64]:
    """``value`` as an ``(n, 2)`` float array of finite 2-D positions [m].

    None and empty inputs give an array of shape ``(0, 2)``.

    Raises
    ------
    InvalidParameterError
        ``value`` does not hold numbers only (a bool or a numeric string is
        not a number), is not of shape ``(n, 2)``, or has a non-finite row
        (the message names the first one).

    Examples
    --------
    >>> positions_2d("anchors", [(0, 0), (1, 2)]).tolist()
    [[0.0, 0.0], [1.0, 2.0]]
    >>> positions_2d("anchors", None).shape
    (0, 2)
    >>> positions_2d("anchors", [[0.0, float("nan")]])
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: anchors[0] is not finite: [0.0, nan]
    """
    if value is None:
        return np.zeros((0, 2))
    if isinstance(value, (list, tuple)) and len(value) == 0:
        return np.zeros((0, 2))
    P = _numeric_array(value)
    if P is None:
        raise _error(name, f"{name} must be an (n, 2) array of positions [m]")
    if P.size == 0:
        return np.zeros((0, 2))
    if P.ndim != 2 or P.shape[1] != 2:
        raise _error(
            name, f"{name} must be an (n, 2) array of 2-D positions [m], got shape {P.shape}"
        )
    bad = np.flatnonzero(~np.isfinite(P).all(axis=1))
    if bad.size:
        raise _error(name, f"{name}[{bad[0]}] is not finite: {P[bad[0]].tolist()}")
    return P


def _numeric_array(value: Any) -> NDArray[np.float64] | None:
    """``value`` as a float array if it holds numbers only, else None.

    numpy converts ``[True, 1.5]`` to ``[1.0, 1.5]`` and ``["1.5"]`` with
    ``dtype=float`` to ``[1.5]``: the kinds are checked first, and a list's
    entries are checked for booleans hidden among numbers.
    """
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return None
    if arr.dtype.kind not in "iuf":
        return None
    if not isinstance(value, np.ndarray) and arr.size:
        flat = np.asarray(value, dtype=object).ravel()
        if any(isinstance(x, (bool, np.bool_)) for x in flat):
            return None
    return arr.astype(np.float64)


def real_array(name: str, value: Any, *, unit: str = "") -> NDArray[np.float64]:
    """``value`` as a float array of finite numbers (numeric dtypes only: no bools, no strings).

    Raises
    ------
    InvalidParameterError
        ``value`` does not convert to a numeric array (``"1.5"`` and ``True``
        are not numbers), or an entry is not finite.

    Examples
    --------
    >>> real_array("height", [0, 2.5]).tolist()
    [0.0, 2.5]
    >>> real_array("lat", "45")
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: lat must be a real number or an array of them, got '45'
    """
    arr = np.asarray(float(value)) if is_real(value) else _numeric_array(value)
    if arr is None:
        raise _error(
            name,
            f"{name} must be a real number or an array of them{_unit(unit)}, got {quote(value)}",
        )
    if not np.all(np.isfinite(arr)):
        raise _error(name, f"{name} must be finite{_unit(unit)}, got {quote(value)}")
    return arr


def degrees(
    name: str, value: Any, low: float, high: float, *, high_open: bool = False
) -> NDArray[np.float64]:
    """``value`` as a float array of angles [deg] in ``[low, high]`` (open at ``high`` if asked).

    The domains of crlb: latitude ``[-90, 90]``, longitude ``[-180, 360)``
    (both conventions of east longitude), elevation ``[-90, 90]``.

    Raises
    ------
    InvalidParameterError
        Not finite numbers (see :func:`real_array`), or outside the interval.

    Examples
    --------
    >>> float(degrees("lat", 45, -90.0, 90.0))
    45.0
    >>> degrees("lat", 100.0, -90.0, 90.0)
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: lat must be in [-90, 90] [deg], got 100.0
    """
    arr = real_array(name, value, unit="deg")
    inside = (arr >= low) & ((arr < high) if high_open else (arr <= high))
    if not np.all(inside):
        bound = ")" if high_open else "]"
        raise _error(name, f"{name} must be in [{low:g}, {high:g}{bound} [deg], got {quote(value)}")
    return arr


def mask_range(name: str, value: Any) -> tuple[float, float]:
    """An elevation-mask range ``(low, high)`` [deg]: ``-90 <= low <= high <= 90``.

    Raises
    ------
    InvalidParameterError
        Not two finite numbers, outside [-90, 90], or ``low > high``.

    Examples
    --------
    >>> mask_range("mask_deg", [55, 85])
    (55.0, 85.0)
    >>> mask_range("mask_deg", (-100, 200))
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: mask_deg must be in [-90, 90] [deg], got (-100, 200)
    """
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != 2:
        raise _error(name, f"{name} must be two angles (low, high) [deg], got {quote(value)}")
    lo, hi = (float(v) for v in degrees(name, value, -90.0, 90.0).reshape(2))
    if lo > hi:
        raise _error(name, f"{name} must satisfy low <= high [deg], got {quote(value)}")
    return lo, hi
