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

__all__ = ["fraction", "integer", "is_real", "positions_2d", "positive", "real"]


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
        ``value`` is not numeric, not of shape ``(n, 2)``, or has a
        non-finite row (the message names the first one).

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
    try:
        P = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise _error(name, f"{name} must be an (n, 2) array of positions [m]") from None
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
