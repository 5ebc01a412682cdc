"""Satellites as range anchors: constellations, orbits, look angles, visibility and DOP.

The paper's Section VI uses GPS satellites as anchors, "from their almanac
corresponding to the GPS time of week 568800 s (Saturday 14:00), viewed from
0 deg latitude, 0 deg longitude", each vehicle seeing the satellites above an
elevation mask drawn uniformly in [55, 85] deg. This module supplies every
step of that chain without any download:

1. a constellation: :func:`gps_nominal` (the 24-slot GPS reference
   constellation of the SPS Performance Standard), :func:`galileo_nominal`
   (the Galileo Walker 56 deg: 24/3/1 reference constellation), or a real
   almanac read by :func:`crlb.gnss.read_yuma`;
2. Earth-fixed satellite positions from the IS-GPS-200 almanac algorithm,
   :func:`positions`, vectorized over satellites and times;
3. the receiver geometry: :func:`geodetic_to_ecef`, :func:`ecef_to_enu`,
   :func:`enu_to_az_el`, and the shortcuts :func:`enu_positions`,
   :func:`azimuth_elevation`, :func:`visible`;
4. the classical dilution of precision, :func:`dop`, and the mean number of
   satellites seen under a uniformly random mask, :func:`mean_visible_count`.

Units: lengths in metres, times in seconds (GPS week and time of week),
latitude/longitude and masks in degrees (the user-facing convention of
geodesy), azimuth/elevation returned in radians (ready for trigonometry).
Azimuth is clockwise from north, in [0, 2 pi).

For the paper's 2-D road model, :func:`enu_positions` turns each satellite
into a 3-D anchor in the east-north-up frame of the road origin: a vehicle
estimated in the horizontal plane then gets the Jacobian row
``-cos(el) * (sin(az), cos(az))`` from that anchor, the rule of the static
core for 3-D anchors linked to 2-D agents.

Examples
--------
>>> gps = gps_nominal()
>>> gps.name, len(gps), int(gps.week[0])
('GPS nominal 24-slot', 24, 703)
>>> az, el = azimuth_elevation(gps, GPS_NOMINAL_WEEK, PAPER_TOW, 0.0, 0.0)
>>> int((el > 0).sum())  # satellites above the horizon of 0 N 0 E
9
>>> round(float(mean_visible_count(el, (55.0, 85.0))), 3)  # per vehicle per step
0.027
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb.errors import CrlbError, InvalidParameterError, NotLocalizableError

from ._almanac import SECONDS_PER_WEEK, Almanac

__all__ = [
    "DOP",
    "GPS_NOMINAL_WEEK",
    "MU",
    "OMEGA_E",
    "PAPER_TOW",
    "PAPER_WEEK",
    "WGS84_A",
    "WGS84_F",
    "WGS84_J2",
    "azimuth_elevation",
    "dop",
    "eccentric_anomaly",
    "ecef_to_enu",
    "enu_positions",
    "enu_to_az_el",
    "galileo_nominal",
    "geodetic_to_ecef",
    "gps_nominal",
    "gps_time",
    "greenwich_sidereal_angle",
    "mean_visible_count",
    "positions",
    "visible",
]

#: Earth's gravitational parameter of the GPS almanac algorithm [m^3/s^2] (IS-GPS-200).
MU = 3.986005e14
#: Earth rotation rate of the GPS almanac algorithm [rad/s] (IS-GPS-200, WGS 84).
OMEGA_E = 7.2921151467e-5
#: WGS 84 semi-major axis [m] and flattening (NIMA TR8350.2).
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
#: WGS 84 second zonal harmonic, J2 = -sqrt(5) * C20bar with C20bar = -0.484166774985e-3
#: (NIMA TR8350.2, 3rd ed.); used only for the nodal regression of the GPS reference slots.
WGS84_J2 = 1.082629989052e-3

#: The paper's epoch: GPS time of week 568800 s = Saturday 14:00 (Section VI).
PAPER_TOW = 568800.0
#: GPS week of the SPS PS Table 3-1 epoch (1993-07-01): the week of :func:`gps_nominal`.
GPS_NOMINAL_WEEK = 703
#: GPS week used with :data:`PAPER_TOW` for the nominal constellations in the paper's scenario
#: (September 2011, when the paper was written). The paper does not give the week; this one
#: gives 0.48 satellites per vehicle and step under the paper's [55, 85] deg mask, its "one
#: satellite over every two time instants" (week 703 gives 0.027, the weekly average is 0.44).
PAPER_WEEK = 1654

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

    Examples
    --------
    >>> float(gps_time(703, 345609.0)) == (4925 * 86400 + 9)
    True
    """
    return np.asarray(week, dtype=np.float64) * SECONDS_PER_WEEK + np.asarray(tow, float)


def _utc_to_gps(when: _dt.datetime) -> float:
    utc = (when - _GPS_EPOCH).total_seconds()
    return utc + float(np.searchsorted(_LEAP_UTC, utc, side="right"))


def _gps_to_utc(t_gps: ArrayLike) -> NDArray[np.float64]:
    """UTC seconds since the GPS epoch (leap seconds removed) of a continuous GPS time."""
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
        UTC = GPS - leap seconds (|UT1 - UTC| < 0.9 s, i.e. < 0.004 deg).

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
    utc = _gps_to_utc(t_gps)
    j2000 = (_dt.datetime(2000, 1, 1, 12) - _GPS_EPOCH).total_seconds()
    tu = (utc - j2000) / (86400.0 * 36525.0)
    sec = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * tu + 0.093104 * tu**2
    sec = sec - 6.2e-6 * tu**3
    return np.mod(sec, 86400.0) * (2.0 * np.pi / 86400.0)


# ------------------------------------------------------------------ reference constellations


def _resolve_epoch(week: int | None, toa: float | None, default: tuple[int, float]):
    if week is None:
        if toa is not None:
            raise InvalidParameterError(f"toa={toa!r} given without week")
        return default
    if int(week) != week or week < 0:
        raise InvalidParameterError(f"week must be a non-negative integer, got {week!r}")
    toa = 0.0 if toa is None else float(toa)
    if not 0.0 <= toa < SECONDS_PER_WEEK:
        raise InvalidParameterError(f"toa must be in [0, 604800) s, got {toa!r}")
    return int(week), toa


def _slots_to_almanac(
    name: str,
    labels: list[str],
    raan_deg: NDArray,
    u_deg: NDArray,
    *,
    t_ref: float,
    gha_ref: float,
    a: float,
    i_deg: float,
    raan_rate: float,
    u_rate: float,
    week: int,
    toa: float,
) -> Almanac:
    """Almanac elements (e = 0, omega = 0) of slots given by inertial RAAN and u at t_ref."""
    t = float(gps_time(week, toa))
    dt = float(_gps_to_utc(t) - _gps_to_utc(t_ref))  # T - T0 in UTC (calendar) seconds
    raan = np.radians(raan_deg) + raan_rate * dt  # inertial RAAN at toa
    gha = gha_ref + float(greenwich_sidereal_angle(t) - greenwich_sidereal_angle(t_ref))
    n = len(labels)
    return Almanac(
        name=name,
        prn=np.arange(1, n + 1),
        health=np.zeros(n, dtype=int),
        e=np.zeros(n),
        toa=np.full(n, toa),
        week=np.full(n, week),
        i=np.full(n, np.radians(i_deg)),
        omega_dot=np.full(n, raan_rate),
        sqrt_a=np.full(n, np.sqrt(a)),
        omega0=np.mod(raan - gha + OMEGA_E * toa, 2.0 * np.pi),
        omega=np.zeros(n),
        m0=np.mod(np.radians(u_deg) + u_rate * dt, 2.0 * np.pi),
        labels=labels,
    )


# GPS SPS Performance Standard, 4th ed. (2001), Table 3-1 "Reference Orbit Parameters":
# epoch 1 July 1993 00:00:00 UTC, Greenwich hour angle at epoch 18h 36m 14.4s,
# e = 0, i = 55 deg, A = 26,559.7 km. RAAN of each plane and argument of latitude
# of its four slots at epoch [deg]. (The 2008 and 2020 editions keep this slot geometry.)
_GPS_SPS_2001_TABLE_3_1 = {
    "A": (272.847, (268.126, 161.786, 11.676, 41.806)),
    "B": (332.847, (80.956, 173.336, 309.976, 204.376)),
    "C": (32.847, (111.876, 11.796, 339.666, 241.556)),
    "D": (92.847, (135.226, 265.446, 35.156, 167.356)),
    "E": (152.847, (197.046, 302.596, 66.066, 333.686)),
    "F": (212.847, (238.886, 345.226, 105.206, 135.346)),
}
_GPS_A = 26_559.7e3  # [m]
_GPS_I_DEG = 55.0
_GPS_GHA0 = np.radians((18.0 + 36.0 / 60.0 + 14.4 / 3600.0) * 15.0)  # 279.06 deg
_GPS_T0 = _utc_to_gps(_dt.datetime(1993, 7, 1))  # GPS week 703, TOW 345609 s (GPS-UTC = 9 s)
# Secular J2 nodal regression of the reference orbit [rad/s]:
# dOmega/dt = -(3/2) n J2 (R/a)^2 cos i for e = 0 (-0.03879 deg/day).
_GPS_RAAN_RATE = (
    -1.5 * np.sqrt(MU / _GPS_A**3) * WGS84_J2 * (WGS84_A / _GPS_A) ** 2
    * np.cos(np.radians(_GPS_I_DEG))
)  # fmt: skip
# Repeating ground track: two revolutions per turn of the Earth relative to the orbit plane.
_GPS_U_RATE = 2.0 * (OMEGA_E - _GPS_RAAN_RATE)


def gps_nominal(week: int | None = None, toa: float | None = None) -> Almanac:
    """The nominal 24-slot GPS constellation of the SPS Performance Standard (2001).

    Parameters
    ----------
    week, toa : int and float, optional
        GPS week and time of applicability [s] of the returned elements. By
        default the Table 3-1 epoch itself: week 703, toa 345609 s
        (1993-07-01 00:00:00 UTC = 00:00:09 GPS). With ``week`` alone, toa = 0.

    Returns
    -------
    Almanac
        24 circular orbits (e = 0, omega = 0, i = 55 deg, A = 26,559.7 km),
        PRNs 1..24 in the order A1..A4, B1..B4, ..., F1..F4 (placeholders: the
        standard assigns slots, not PRNs); ``labels`` hold the slot names.

    Notes
    -----
    Table 3-1 gives, at the epoch T0, each plane's right ascension of the
    ascending node alpha (inertial, measured from the equinox) and each slot's
    argument of latitude u, and the Greenwich hour angle theta(T0) =
    18h36m14.4s = 279.06 deg. The IS-GPS-200 almanac algorithm rotates the node
    with the Earth:

    .. math:: \\Omega(t) = \\Omega_0 + (\\dot\\Omega - \\Omega_E)\\,t_k - \\Omega_E\\,t_{oa},
              \\qquad t_k = t - t_{oa}.

    The Earth-fixed longitude of the node is
    :math:`\\lambda(t) = \\alpha(t) - \\theta(t)` with
    :math:`\\alpha(t) = \\alpha(t_{oa}) + \\dot\\Omega t_k` and
    :math:`\\theta(t) = \\theta(t_{oa}) + \\Omega_E t_k`, so
    :math:`\\Omega(t) = \\lambda(t)` for all t if and only if

    .. math:: \\Omega_0 = \\alpha(t_{oa}) - \\theta(t_{oa}) + \\Omega_E\\,t_{oa},

    i.e. Omega_0 is the RAAN measured from the Greenwich meridian at the start
    of the week, :math:`\\theta(t_{oa}) - \\Omega_E t_{oa}`. With e = 0 and
    omega = 0 the argument of latitude equals the mean anomaly, so
    :math:`M_0 = u(t_{oa})`. At the epoch (toa = TOW of T0 = 345609 s):
    :math:`\\Omega_0 = \\alpha - 279.06^\\circ + \\Omega_E \\cdot 345609` s.

    For another epoch T the reference slots are moved along analytically
    (not by a decades-long two-body propagation, whose along-track phase would
    be meaningless): alpha grows at the secular J2 nodal rate
    :math:`\\dot\\Omega = -\\tfrac32 n J_2 (R/a)^2 \\cos i` = -0.0388 deg/day,
    u at the repeating-ground-track rate :math:`2(\\Omega_E - \\dot\\Omega)`
    (both over T - T0 counted in UTC seconds, as for Galileo),
    and theta by the IAU 1982 sidereal time elapsed
    (:func:`greenwich_sidereal_angle`). The elements carry
    ``omega_dot`` = that J2 rate; the broadcast almanacs in the test data
    have OmegaDot 1.012 +- 0.013 times the J2 rate of their own (a, i).
    Propagating the elements away from toa with A = 26,559.7 km drifts from
    the reference slot by (n(A) - 2(Omega_E - OmegaDot)) = 0.0067 deg/day.

    References: GPS SPS Performance Standard, 4th ed., 2001, Table 3-1;
    IS-GPS-200, Table 20-IV (almanac form).

    Examples
    --------
    >>> gps = gps_nominal()
    >>> gps.labels[:4], int(gps.week[0]), float(gps.toa[0])
    (('A1', 'A2', 'A3', 'A4'), 703, 345609.0)
    >>> round(float(np.degrees(gps.i[0])), 6), round(float(gps.semi_major_axis[0]) / 1e3, 1)
    (55.0, 26559.7)
    """
    week, toa = _resolve_epoch(week, toa, (GPS_NOMINAL_WEEK, _GPS_T0 - GPS_NOMINAL_WEEK * 604800))
    labels, raan, u = [], [], []
    for plane, (raan_deg, slots) in _GPS_SPS_2001_TABLE_3_1.items():
        for k, u_deg in enumerate(slots, 1):
            labels.append(f"{plane}{k}")
            raan.append(raan_deg)
            u.append(u_deg)
    return _slots_to_almanac(
        "GPS nominal 24-slot",
        labels,
        np.array(raan),
        np.array(u),
        t_ref=_GPS_T0,
        gha_ref=float(_GPS_GHA0),
        a=_GPS_A,
        i_deg=_GPS_I_DEG,
        raan_rate=float(_GPS_RAAN_RATE),
        u_rate=float(_GPS_U_RATE),
        week=week,
        toa=toa,
    )


# Galileo reference constellation, Walker 56 deg: 24/3/1 (Galileo OS Service Definition
# Document, Issue 1.0, 2016, reference constellation definition; restated on the GSC
# "orbital and technical parameters" page at epoch 2016-11-21, plane A RAAN 317.632 deg,
# slot A01 u 180.153 deg, which these numbers reproduce to 0.001 deg):
#   RAAN_k = 25 deg + 120 deg (k_plane - 1) + dRAAN/dt (T - T0)
#   u_k    = 338.333 deg + 45 deg (k_slot - 1) + 15 deg (k_plane - 1) + du/dt (T - T0)
# with T0 = 2010-03-21 00:00:00 UTC, dRAAN/dt = -0.02764398 deg/day,
# du/dt = 613.72253566 deg/day, A = 29,600.318 km, i = 56 deg, e = 0.
_GAL_T0 = _utc_to_gps(_dt.datetime(2010, 3, 21))  # GPS week 1576, TOW 15 s (GPS-UTC = 15 s)
_GAL_RAAN0_DEG = 25.0
_GAL_U0_DEG = 338.333
_GAL_RAAN_RATE = np.radians(-0.02764398) / 86400.0  # [rad/s]
_GAL_U_RATE = np.radians(613.72253566) / 86400.0  # [rad/s]
_GAL_A = 29_600.318e3  # [m]
_GAL_I_DEG = 56.0


def galileo_nominal(week: int | None = None, toa: float | None = None) -> Almanac:
    """The nominal Galileo constellation: Walker 56 deg: 24/3/1.

    Parameters
    ----------
    week, toa : int and float, optional
        GPS week and time of applicability [s] of the returned elements. By
        default the reference epoch T0 = 2010-03-21 00:00:00 UTC (GPS week
        1576, toa 15 s). With ``week`` alone, toa = 0.

    Returns
    -------
    Almanac
        24 circular orbits (A = 29,600.318 km, i = 56 deg): three planes 120
        deg apart in RAAN, eight slots 45 deg apart in argument of latitude,
        phase step 15 deg = 360 * 1 / 24 from one plane to the next. PRNs 1..24
        in slot order A01..A08, B01..B08, C01..C08 (placeholders; ``labels``
        hold the slot names).

    Notes
    -----
    The reference constellation is defined in the Galileo OS Service
    Definition Document by linear laws in time (see the comment above this
    function in the source): at time T the inertial RAAN of plane k is
    25 deg + 120 deg (k - 1) - 0.02764398 deg/day (T - T0) and the argument of
    latitude of slot j of plane k is 338.333 deg + 45 deg (j - 1) + 15 deg
    (k - 1) + 613.72253566 deg/day (T - T0). Omega_0 and M_0 follow as in
    :func:`gps_nominal`, with the Greenwich angle from the IAU 1982 sidereal
    time (:func:`greenwich_sidereal_angle`). T - T0 is counted in UTC
    (calendar) days, leap seconds excluded: that is how the GSC restatement at
    2016-11-21 reads (slot A01 at 180.153 deg; 180.1524 deg with calendar days,
    180.1666 deg if the two leap seconds of 2012 and 2015 were counted).

    Examples
    --------
    >>> gal = galileo_nominal(week=1930)
    >>> gal.labels[:2], round(float(np.degrees(gal.omega0[0])), 2)
    (('A01', 'A02'), 215.73)
    """
    week, toa = _resolve_epoch(week, toa, (1576, _GAL_T0 - 1576 * 604800))
    planes = np.repeat(np.arange(3), 8)
    slots = np.tile(np.arange(8), 3)
    return _slots_to_almanac(
        "Galileo nominal Walker 56:24/3/1",
        [f"{'ABC'[p]}{s + 1:02d}" for p, s in zip(planes, slots, strict=True)],
        _GAL_RAAN0_DEG + 120.0 * planes,
        _GAL_U0_DEG + 45.0 * slots + 15.0 * planes,
        t_ref=_GAL_T0,
        gha_ref=float(greenwich_sidereal_angle(_GAL_T0)),
        a=_GAL_A,
        i_deg=_GAL_I_DEG,
        raan_rate=float(_GAL_RAAN_RATE),
        u_rate=float(_GAL_U_RATE),
        week=week,
        toa=toa,
    )


# ------------------------------------------------------------------------------- orbits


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
    week = np.asarray(week)
    tow = np.asarray(tow, dtype=np.float64)
    if week.dtype.kind not in "iu":
        w = np.asarray(week, dtype=np.float64)
        if not np.all(np.isfinite(w)) or np.any(w != np.round(w)):
            raise InvalidParameterError(f"week must hold integers, got {week!r}")
        week = w.astype(np.int64)
    if not np.all(np.isfinite(tow)):
        raise InvalidParameterError(f"tow must be finite, got {tow!r}")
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
    return dweek * SECONDS_PER_WEEK + (tow[..., None] - almanac.toa)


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


# ---------------------------------------------------------------------- receiver geometry


def geodetic_to_ecef(lat: ArrayLike, lon: ArrayLike, height: ArrayLike = 0.0) -> NDArray:
    """WGS 84 geodetic coordinates to ECEF.

    Parameters
    ----------
    lat, lon : array_like
        Geodetic latitude and longitude [deg].
    height : array_like
        Height above the ellipsoid [m].

    Returns
    -------
    ndarray, shape ``broadcast(lat, lon, height).shape + (3,)``
        ECEF position [m].

    Notes
    -----
    :math:`N = a/\\sqrt{1 - e^2\\sin^2\\varphi}`,
    :math:`(X, Y, Z) = ((N+h)\\cos\\varphi\\cos\\lambda, (N+h)\\cos\\varphi\\sin\\lambda,
    (N(1-e^2)+h)\\sin\\varphi)` with :math:`e^2 = f(2-f)`.

    Examples
    --------
    >>> geodetic_to_ecef(0.0, 0.0).tolist()
    [6378137.0, 0.0, 0.0]
    """
    phi = np.radians(np.asarray(lat, dtype=np.float64))
    lam = np.radians(np.asarray(lon, dtype=np.float64))
    h = np.asarray(height, dtype=np.float64)
    e2 = WGS84_F * (2.0 - WGS84_F)
    n = WGS84_A / np.sqrt(1.0 - e2 * np.sin(phi) ** 2)
    return np.stack(
        np.broadcast_arrays(
            (n + h) * np.cos(phi) * np.cos(lam),
            (n + h) * np.cos(phi) * np.sin(lam),
            (n * (1.0 - e2) + h) * np.sin(phi),
        ),
        axis=-1,
    )


def ecef_to_enu(
    points: ArrayLike, lat: float, lon: float, height: float = 0.0
) -> NDArray[np.float64]:
    """ECEF points to east-north-up coordinates relative to a receiver.

    Parameters
    ----------
    points : array_like, shape (..., 3)
        ECEF positions [m].
    lat, lon : float
        Receiver geodetic latitude and longitude [deg].
    height : float
        Receiver height above the ellipsoid [m].

    Returns
    -------
    ndarray, shape (..., 3)
        (east, north, up) [m] of ``points - receiver``.

    Notes
    -----
    With d = point - receiver: east = -sin(lon) dx + cos(lon) dy;
    north = -sin(lat) cos(lon) dx - sin(lat) sin(lon) dy + cos(lat) dz;
    up = cos(lat) cos(lon) dx + cos(lat) sin(lon) dy + sin(lat) dz.
    At 0 N 0 E, (east, north, up) = (dy, dz, dx).

    Examples
    --------
    >>> ecef_to_enu([6378137.0 + 10.0, 2.0, 3.0], 0.0, 0.0).tolist()
    [2.0, 3.0, 10.0]
    """
    d = np.asarray(points, dtype=np.float64) - geodetic_to_ecef(lat, lon, height)
    phi, lam = np.radians(lat), np.radians(lon)
    sp, cp, sl, cl = np.sin(phi), np.cos(phi), np.sin(lam), np.cos(lam)
    rot = np.array([[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]])
    return d @ rot.T


def enu_to_az_el(enu: ArrayLike) -> tuple[NDArray, NDArray]:
    """Azimuth and elevation [rad] of east-north-up vectors.

    Parameters
    ----------
    enu : array_like, shape (..., 3)
        Line-of-sight vectors (east, north, up) [any length unit].

    Returns
    -------
    az : ndarray, shape (...)
        Azimuth, clockwise from north, in [0, 2 pi).
    el : ndarray, shape (...)
        Elevation above the local horizontal plane, in [-pi/2, pi/2].

    Examples
    --------
    >>> az, el = enu_to_az_el([1.0, 0.0, 0.0])  # due east on the horizon
    >>> float(np.degrees(az)), float(np.degrees(el))
    (90.0, 0.0)
    """
    v = np.asarray(enu, dtype=np.float64)
    east, north, up = v[..., 0], v[..., 1], v[..., 2]
    az = np.mod(np.arctan2(east, north), 2.0 * np.pi)
    return az, np.arctan2(up, np.hypot(east, north))


def enu_positions(
    almanac: Almanac,
    week: ArrayLike,
    tow: ArrayLike,
    lat: float,
    lon: float,
    height: float = 0.0,
) -> NDArray[np.float64]:
    """Satellites as 3-D anchors in the east-north-up frame of a local origin.

    Parameters
    ----------
    almanac : Almanac
        The constellation.
    week, tow : array_like
        GPS week and time of week [s] (see :func:`positions`).
    lat, lon : float
        Geodetic latitude and longitude of the origin (e.g. of the road) [deg].
    height : float
        Height of the origin above the ellipsoid [m].

    Returns
    -------
    ndarray, shape ``broadcast(week, tow).shape + (n_sat, 3)``
        (east, north, up) [m]. A vehicle at horizontal position p near the
        origin has range gradient
        ``-(s[:2] - p) / |s - p| ~ -cos(el) (sin az, cos az)`` with respect to
        p, the 2-D Jacobian row of the satellite.

    Examples
    --------
    >>> enu = enu_positions(gps_nominal(), 703, PAPER_TOW, 0.0, 0.0)
    >>> enu.shape
    (24, 3)
    """
    return ecef_to_enu(positions(almanac, week, tow), lat, lon, height)


def azimuth_elevation(
    almanac: Almanac,
    week: ArrayLike,
    tow: ArrayLike,
    lat: float,
    lon: float,
    height: float = 0.0,
) -> tuple[NDArray, NDArray]:
    """Azimuth and elevation [rad] of every satellite seen from a receiver.

    Parameters are those of :func:`enu_positions`; returns ``(az, el)`` of
    shape ``broadcast(week, tow).shape + (n_sat,)`` (see :func:`enu_to_az_el`).

    Examples
    --------
    >>> az, el = azimuth_elevation(gps_nominal(), 703, PAPER_TOW, 0.0, 0.0)
    >>> az.shape, bool(np.all((el >= -np.pi / 2) & (el <= np.pi / 2)))
    ((24,), True)
    """
    return enu_to_az_el(enu_positions(almanac, week, tow, lat, lon, height))


def visible(
    almanac: Almanac,
    week: ArrayLike,
    tow: ArrayLike,
    lat: float,
    lon: float,
    mask_deg: ArrayLike,
    height: float = 0.0,
    *,
    healthy_only: bool = True,
) -> NDArray[np.bool_]:
    """Which satellites are above an elevation mask.

    Parameters
    ----------
    almanac, week, tow, lat, lon, height
        As in :func:`enu_positions`.
    mask_deg : array_like
        Elevation mask [deg], broadcast against the elevations of shape
        ``broadcast(week, tow).shape + (n_sat,)`` (e.g. shape ``(n_vehicles, 1)``
        for one mask per vehicle).
    healthy_only : bool
        Count only satellites whose health word is 0.

    Returns
    -------
    ndarray of bool
        ``el > mask`` (and healthy).

    Examples
    --------
    >>> vis = visible(gps_nominal(), 703, PAPER_TOW, 0.0, 0.0, [[0.0], [55.0]])
    >>> vis.sum(axis=-1).tolist()
    [9, 1]
    """
    mask = np.radians(np.asarray(mask_deg, dtype=np.float64))
    if np.any(~np.isfinite(mask)):
        raise InvalidParameterError(f"mask_deg must be finite, got {mask_deg!r}")
    _, el = azimuth_elevation(almanac, week, tow, lat, lon, height)
    out = el > mask
    if healthy_only:
        out = out & (almanac.health == 0)
    return out


def mean_visible_count(el: ArrayLike, mask_range_deg: tuple[float, float]) -> NDArray:
    """Expected number of satellites above a mask drawn uniformly in a range.

    Parameters
    ----------
    el : array_like, shape (..., n_sat)
        Elevations [rad] (NaN counts as never visible).
    mask_range_deg : (float, float)
        Bounds (low, high) [deg] of the uniform mask, low < high.

    Returns
    -------
    ndarray, shape (...)
        :math:`\\sum_s P(\\text{mask} < el_s) = \\sum_s
        \\operatorname{clip}((el_s - lo)/(hi - lo), 0, 1)`, the mean number of
        satellites a vehicle sees at one time step when its mask is redrawn at
        every step (the paper uses [55, 85] deg).

    Examples
    --------
    >>> float(mean_visible_count(np.radians([60.0, 85.0, 10.0]), (55.0, 85.0)))
    1.1666666666666665
    """
    lo, hi = (float(v) for v in mask_range_deg)
    if not lo < hi:
        raise InvalidParameterError(f"mask_range_deg must satisfy low < high, got {(lo, hi)}")
    p = np.clip((np.degrees(np.asarray(el, dtype=np.float64)) - lo) / (hi - lo), 0.0, 1.0)
    return np.nansum(p, axis=-1)


# ---------------------------------------------------------------------------------- DOP


@dataclass(frozen=True)
class DOP:
    """Dilution of precision (dimensionless; multiply by the range sigma for metres).

    Attributes
    ----------
    gdop, pdop, hdop, vdop, tdop : float or ndarray
        Geometric, position, horizontal, vertical and time DOP. Without a
        clock unknown, ``tdop`` is 0 and ``gdop`` equals ``pdop``.
    """

    gdop: float | NDArray
    pdop: float | NDArray
    hdop: float | NDArray
    vdop: float | NDArray
    tdop: float | NDArray


def dop(az: ArrayLike, el: ArrayLike, *, clock: bool = True, max_cond: float = 1e6) -> DOP:
    """Dilution of precision of a satellite geometry.

    Parameters
    ----------
    az, el : array_like, shape (..., n_sat)
        Azimuth and elevation [rad] of the satellites used; leading axes are
        independent geometries.
    clock : bool
        Include the receiver clock bias as a fourth unknown (the usual GDOP).
    max_cond : float
        Geometries whose matrix G has condition number above this are treated
        as singular (DOP above about ``max_cond / sqrt(n_sat)``).

    Returns
    -------
    DOP
        Floats for a single geometry, arrays of shape ``(...)`` otherwise.

    Raises
    ------
    NotLocalizableError
        If fewer than 4 satellites (3 without ``clock``) are given, or a
        geometry is singular (e.g. all satellites on one cone about an axis):
        the DOP is then undefined (infinite), and no number is returned.
    InvalidParameterError
        If ``az`` and ``el`` do not have the same shape.

    Notes
    -----
    Rows of the geometry matrix (east, north, up, clock):
    :math:`g_s = [-\\cos el_s \\sin az_s, -\\cos el_s \\cos az_s, -\\sin el_s, 1]`.
    With :math:`Q = (G^T G)^{-1}`, obtained from the SVD of G (no explicit
    inverse): HDOP^2 = Q_EE + Q_NN, VDOP^2 = Q_UU, PDOP^2 = HDOP^2 + VDOP^2,
    TDOP^2 = Q_TT and GDOP^2 = PDOP^2 + TDOP^2.

    Examples
    --------
    One satellite at the zenith and three on the horizon 120 deg apart:

    >>> d = dop(np.radians([0.0, 0.0, 120.0, 240.0]), np.radians([90.0, 0.0, 0.0, 0.0]))
    >>> round(d.gdop**2, 12), round(d.hdop**2, 12), round(d.tdop**2, 12)
    (3.0, 1.333333333333, 0.333333333333)
    """
    az = np.asarray(az, dtype=np.float64)
    el = np.asarray(el, dtype=np.float64)
    if az.shape != el.shape or az.ndim == 0:
        raise InvalidParameterError(
            f"az and el must be arrays of the same shape (..., n_sat), got {az.shape} and "
            f"{el.shape}"
        )
    need = 4 if clock else 3
    if az.shape[-1] < need:
        raise NotLocalizableError(
            ["receiver"],
            f"DOP needs at least {need} satellites{' with a clock unknown' if clock else ''}, "
            f"got {az.shape[-1]}",
        )
    cols = [-np.cos(el) * np.sin(az), -np.cos(el) * np.cos(az), -np.sin(el)]
    if clock:
        cols.append(np.ones_like(az))
    g = np.stack(cols, axis=-1)
    _, s, vt = np.linalg.svd(g, full_matrices=False)
    bad = s[..., -1] * max_cond <= s[..., 0]
    if np.any(bad):
        where = (
            ["receiver"]
            if az.ndim == 1
            else [f"geometry {tuple(int(i) for i in k)}" for k in np.argwhere(bad)]
        )
        raise NotLocalizableError(
            where,
            f"singular satellite geometry (condition number of G above {max_cond:g}): "
            "DOP undefined",
        )
    q_diag = np.sum((vt / s[..., :, None]) ** 2, axis=-2)  # diag(V S^-2 V^T)
    hdop2 = q_diag[..., 0] + q_diag[..., 1]
    vdop2 = q_diag[..., 2]
    tdop2 = q_diag[..., 3] if clock else np.zeros_like(vdop2)
    vals = [np.sqrt(hdop2 + vdop2 + tdop2), np.sqrt(hdop2 + vdop2), np.sqrt(hdop2),
            np.sqrt(vdop2), np.sqrt(tdop2)]  # fmt: skip
    if az.ndim == 1:
        vals = [float(v) for v in vals]
    return DOP(*vals)
