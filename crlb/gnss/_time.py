"""GPS time: weeks and times of week, leap seconds, and the Greenwich sidereal angle.

GPS time counts SI seconds from 1980-01-06 00:00:00 UTC without leap seconds,
so GPS - UTC grows by one at each leap second (18 s since 2017-01-01). A time
is given as a GPS week and a time of week [s]; :func:`gps_time` makes it one
continuous number, the form the orbit and sidereal-angle formulas use.
:func:`utc_to_gps` and :func:`gps_to_utc` convert with the table of leap
seconds (package-internal: :mod:`crlb.gnss` does not export them).

Examples
--------
>>> import datetime
>>> utc_to_gps(datetime.datetime(2017, 1, 1)) - float(gps_time(1930, 0.0))  # GPS - UTC
18.0
"""

from __future__ import annotations

import datetime as _dt

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "SECONDS_PER_WEEK",
    "gps_time",
    "gps_to_utc",
    "greenwich_sidereal_angle",
    "utc_to_gps",
]

#: Length of a GPS week [s].
SECONDS_PER_WEEK = 604800.0

_GPS_EPOCH = _dt.datetime(1980, 1, 6)
# GPS - UTC [s] from each date on (IERS Bulletin C; no leap second since 2017-01-01).
_LEAP_DATES = (
    (1981, 7, 1), (1982, 7, 1), (1983, 7, 1), (1985, 7, 1), (1988, 1, 1), (1990, 1, 1),
    (1991, 1, 1), (1992, 7, 1), (1993, 7, 1), (1994, 7, 1), (1996, 1, 1), (1997, 7, 1),
    (1999, 1, 1), (2006, 1, 1), (2009, 1, 1), (2012, 7, 1), (2015, 7, 1), (2017, 1, 1),
)  # fmt: skip
# UTC and GPS seconds since the GPS epoch at which GPS - UTC becomes 1, 2, ..., 18.
_LEAP_UTC = np.array([(_dt.datetime(*d) - _GPS_EPOCH).total_seconds() for d in _LEAP_DATES])
_LEAP_STEPS = _LEAP_UTC + np.arange(1, len(_LEAP_DATES) + 1)


def gps_time(week: ArrayLike, tow: ArrayLike) -> NDArray[np.float64]:
    """Continuous GPS time [s since 1980-01-06 00:00:00 GPS] of a week and time of week.

    Parameters
    ----------
    week : array_like
        GPS week (full, not modulo 1024).
    tow : array_like
        Time of week [s], broadcast against ``week``; any real value.

    Returns
    -------
    ndarray
        ``week * 604800 + tow`` [s], shaped ``broadcast(week, tow)``.

    Examples
    --------
    >>> float(gps_time(703, 345609.0)) == (4925 * 86400 + 9)
    True
    """
    return np.asarray(week, dtype=np.float64) * SECONDS_PER_WEEK + np.asarray(tow, float)


def utc_to_gps(when: _dt.datetime) -> float:
    """Continuous GPS time [s] of a UTC date and time (leap seconds added).

    Examples
    --------
    >>> utc_to_gps(_dt.datetime(1993, 7, 1)) - 703 * SECONDS_PER_WEEK  # TOW of the SPS epoch
    345609.0
    """
    utc = (when - _GPS_EPOCH).total_seconds()
    return utc + float(np.searchsorted(_LEAP_UTC, utc, side="right"))


def gps_to_utc(t_gps: ArrayLike) -> NDArray[np.float64]:
    """UTC seconds since the GPS epoch (leap seconds removed) of a continuous GPS time.

    Examples
    --------
    >>> t = utc_to_gps(_dt.datetime(2020, 1, 1))
    >>> float(gps_to_utc(t)) - t
    -18.0
    """
    t = np.asarray(t_gps, dtype=np.float64)
    return t - np.searchsorted(_LEAP_STEPS, t, side="right")


def greenwich_sidereal_angle(t_gps: ArrayLike) -> NDArray[np.float64]:
    """Greenwich mean sidereal angle [rad, in [0, 2 pi)] at a continuous GPS time.

    Parameters
    ----------
    t_gps : array_like
        Seconds since the GPS epoch (:func:`gps_time`).

    Returns
    -------
    ndarray
        GMST of the IAU 1982 model (Aoki et al. 1982) with UT1 taken equal to
        UTC = GPS - leap seconds (``|UT1 - UTC| < 0.9 s``, i.e. < 0.004 deg).

    Notes
    -----
    .. math:: \\theta = 67310.54841 + (876600 \\cdot 3600 + 8640184.812866)\\,T
              + 0.093104\\,T^2 - 6.2\\times 10^{-6}\\,T^3 \\;\\text{[s of time]},

    with T the UT1 Julian centuries from J2000.0 (Vallado, *Fundamentals of
    Astrodynamics*, eq. 3-47).

    Examples
    --------
    >>> t0 = gps_time(703, 4 * 86400 + 9)  # 1993-07-01 00:00 UTC
    >>> round(float(np.degrees(greenwich_sidereal_angle(t0))) / 15 * 3600, 1)  # s of time
    66973.3
    """
    utc = gps_to_utc(t_gps)
    j2000 = (_dt.datetime(2000, 1, 1, 12) - _GPS_EPOCH).total_seconds()
    tu = (utc - j2000) / (86400.0 * 36525.0)
    sec = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * tu + 0.093104 * tu**2
    sec = sec - 6.2e-6 * tu**3
    return np.mod(sec, 86400.0) * (2.0 * np.pi / 86400.0)
