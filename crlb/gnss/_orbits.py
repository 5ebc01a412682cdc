"""Satellite positions from almanac elements: Kepler's equation and IS-GPS-200.

:func:`positions` evaluates the IS-GPS-200 almanac algorithm for every
satellite of an :class:`~crlb.gnss.Almanac` at every requested time in one
vectorized pass; :func:`eccentric_anomaly` solves Kepler's equation for it.
Positions are Earth-fixed (ECEF, WGS 84) in metres.

Examples
--------
>>> from crlb.gnss import gps_nominal
>>> positions(gps_nominal(), 703, [0.0, 60.0, 120.0]).shape   # (times, satellites, xyz)
(3, 24, 3)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.quote import quote
from crlb._lib.validate import real_array
from crlb.errors import CrlbError, InvalidParameterError

from ._almanac import Almanac
from ._time import SECONDS_PER_WEEK

__all__ = ["MU", "OMEGA_E", "eccentric_anomaly", "positions"]

#: Earth's gravitational parameter of the GPS almanac algorithm [m^3/s^2] (IS-GPS-200).
MU = 3.986005e14
#: Earth rotation rate of the GPS almanac algorithm [rad/s] (IS-GPS-200, WGS 84).
OMEGA_E = 7.2921151467e-5


def eccentric_anomaly(mean_anomaly: ArrayLike, e: ArrayLike, tol: float = 1e-12) -> NDArray:
    """Solve Kepler's equation M = E - e sin E by vectorized Newton iterations.

    Parameters
    ----------
    mean_anomaly : array_like
        Mean anomaly M [rad], any real value.
    e : array_like
        Eccentricity in [0, 1), broadcast against ``mean_anomaly``.
    tol : float
        Stop when every Newton step is below ``tol`` [rad].

    Returns
    -------
    ndarray
        Eccentric anomaly E [rad], with E - M in [-pi, pi] (same revolution as M).

    Raises
    ------
    CrlbError
        If Newton's method has not converged after 50 iterations (not observed
        for e < 1 with the starting value below).

    Notes
    -----
    Newton's step :math:`\\Delta E = (E - e\\sin E - M)/(1 - e\\cos E)`, from
    :math:`E_0 = M + 0.85\\,e\\,\\mathrm{sign}(\\sin M)` (Danby 1987), with M
    first reduced to [-pi, pi).

    Examples
    --------
    >>> E = eccentric_anomaly(1.0, 0.5)
    >>> round(float(E - 0.5 * np.sin(E)), 12)
    1.0
    """
    m = np.asarray(mean_anomaly, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    turns = np.round(m / (2.0 * np.pi))
    mr = m - 2.0 * np.pi * turns  # in [-pi, pi]
    mr, e = np.broadcast_arrays(mr, e)
    E = mr + 0.85 * e * np.sign(np.sin(mr))
    for _ in range(50):
        step = (E - e * np.sin(E) - mr) / (1.0 - e * np.cos(E))
        E = E - step
        if np.all(np.abs(step) <= tol):
            return E + 2.0 * np.pi * turns
    raise CrlbError(f"Kepler's equation did not converge (max step {np.abs(step).max():.3g} rad)")


def _times(almanac: Almanac, week: ArrayLike, tow: ArrayLike) -> NDArray:
    """Time since toa, t_k [s], of shape broadcast(week, tow).shape + (n_sat,)."""
    w = real_array("week", week)
    if np.any(w != np.round(w)) or np.any(np.abs(w) > 2.0**53):
        raise InvalidParameterError(f"week must hold integers, got {quote(week)}", param="week")
    week = w.astype(np.int64)
    tow = real_array("tow", tow, unit="s")
    dweek = week[..., None] - almanac.week
    if np.any(np.abs(dweek) > 512):
        k = np.unravel_index(np.argmax(np.abs(dweek)), dweek.shape)
        raise InvalidParameterError(
            f"week={int(week[k[:-1]])} is {int(dweek[k])} weeks from the week "
            f"{int(almanac.week[k[-1]])} of PRN {int(almanac.prn[k[-1]])} in {almanac.name!r}: "
            "an almanac is meaningless that far away; are full and modulo-1024 week numbers "
            "mixed? (see read_yuma(..., week_rollover=...)); to move a nominal constellation, "
            "call gps_nominal(week=...) or galileo_nominal(week=...)"
        )
    tk = dweek * SECONDS_PER_WEEK + (tow[..., None] - almanac.toa)
    if np.any(np.abs(tk) > _MAX_WEEKS * SECONDS_PER_WEEK):
        raise InvalidParameterError(
            f"tow={quote(tow.tolist())} puts the time more than {_MAX_WEEKS} weeks from the "
            f"almanac's epoch (week {int(almanac.week[0])}): give a time of week in "
            "[0, 604800) s, and the week in week",
            param="tow",
        )
    return tk


#: Largest time from an almanac's epoch [weeks]: 512 weeks apart plus a week of tow and toa.
_MAX_WEEKS = 513


def positions(almanac: Almanac, week: ArrayLike, tow: ArrayLike) -> NDArray[np.float64]:
    """Earth-fixed (ECEF, WGS 84) satellite positions from almanac elements.

    Parameters
    ----------
    almanac : Almanac
        The constellation.
    week : int or array_like of int
        GPS week, in the same convention (full or modulo 1024) as ``almanac.week``.
    tow : float or array_like
        GPS time of week [s]; broadcast against ``week``. Values outside
        [0, 604800) are allowed and count from the start of ``week``.

    Returns
    -------
    ndarray, shape ``broadcast(week, tow).shape + (n_sat, 3)``
        ECEF positions [m]: ``(n_sat, 3)`` for scalar times, ``(n_times, n_sat, 3)``
        for a 1-D array of times.

    Raises
    ------
    InvalidParameterError
        If a week is not an integer, a time is not finite, or the requested
        week is more than 512 weeks from an almanac week (mixed week conventions).

    Notes
    -----
    IS-GPS-200 Table 20-IV in almanac form, with :math:`t_k` from full week and
    time-of-week differences (no +-302400 s wrap):

    .. math::
        A = \\sqrt{A}^2,\\; n = \\sqrt{\\mu/A^3},\\; M = M_0 + n t_k,\\;
        M = E - e\\sin E,\\; \\nu = \\operatorname{atan2}(\\sqrt{1-e^2}\\sin E, \\cos E - e),

        u = \\nu + \\omega,\\; r = A(1 - e\\cos E),\\;
        \\Omega = \\Omega_0 + (\\dot\\Omega - \\Omega_E) t_k - \\Omega_E t_{oa},

        X = x'\\cos\\Omega - y'\\cos i\\sin\\Omega,\\;
        Y = x'\\sin\\Omega + y'\\cos i\\cos\\Omega,\\; Z = y'\\sin i,

    with :math:`(x', y') = r(\\cos u, \\sin u)`, mu = 3.986005e14 m^3/s^2 and
    Omega_E = 7.2921151467e-5 rad/s.

    Examples
    --------
    >>> from crlb.gnss import gps_nominal
    >>> gps = gps_nominal()
    >>> p = positions(gps, 703, [568800.0, 568801.0])
    >>> p.shape
    (2, 24, 3)
    >>> bool(np.allclose(np.linalg.norm(p, axis=-1), 26_559.7e3))
    True
    """
    tk = _times(almanac, week, tow)
    a = almanac.semi_major_axis
    e = almanac.e
    n = np.sqrt(MU / a**3)
    E = eccentric_anomaly(almanac.m0 + n * tk, e)
    nu = np.arctan2(np.sqrt(1.0 - e**2) * np.sin(E), np.cos(E) - e)
    u = nu + almanac.omega
    r = a * (1.0 - e * np.cos(E))
    node = almanac.omega0 + (almanac.omega_dot - OMEGA_E) * tk - OMEGA_E * almanac.toa
    x, y = r * np.cos(u), r * np.sin(u)
    ci, si = np.cos(almanac.i), np.sin(almanac.i)
    cn, sn = np.cos(node), np.sin(node)
    return np.stack((x * cn - y * ci * sn, x * sn + y * ci * cn, y * si), axis=-1)
