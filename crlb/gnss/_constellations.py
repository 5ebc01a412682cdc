"""Nominal GNSS constellations: the GPS 24-slot and Galileo Walker reference orbits.

:func:`gps_nominal` (the 24-slot reference constellation of the GPS SPS
Performance Standard) and :func:`galileo_nominal` (the Galileo Walker 56 deg:
24/3/1 reference constellation) return an :class:`~crlb.gnss.Almanac` at any
epoch, with the constants they are built from; nothing is downloaded. The
epochs of the paper's scenario (:data:`PAPER_TOW`, :data:`PAPER_WEEK`) are
here too.

Examples
--------
>>> gps = gps_nominal()
>>> gps.name, len(gps), int(gps.week[0])
('GPS nominal 24-slot', 24, 703)
"""

from __future__ import annotations

import datetime as _dt

import numpy as np
from numpy.typing import NDArray

from crlb._lib.quote import quote
from crlb._lib.validate import is_real, real
from crlb.errors import InvalidParameterError

from ._almanac import Almanac
from ._geodesy import WGS84_A
from ._orbits import MU, OMEGA_E
from ._time import SECONDS_PER_WEEK, gps_time, gps_to_utc, greenwich_sidereal_angle, utc_to_gps

__all__ = [
    "GPS_NOMINAL_WEEK",
    "PAPER_TOW",
    "PAPER_WEEK",
    "WGS84_J2",
    "galileo_nominal",
    "gps_nominal",
]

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


def _resolve_epoch(
    week: int | None, toa: float | None, default: tuple[int, float]
) -> tuple[int, float]:
    if week is None:
        if toa is not None:
            raise InvalidParameterError(f"toa={toa!r} given without week")
        return default
    if not (is_real(week) and float(week).is_integer() and 0 <= week <= 65535):
        raise InvalidParameterError(
            f"week must be a non-negative integer (at most 65535), got {quote(week)}", param="week"
        )
    toa = 0.0 if toa is None else real("toa", toa, unit="s")
    if not 0.0 <= toa < SECONDS_PER_WEEK:
        raise InvalidParameterError(f"toa must be in [0, 604800) s, got {toa!r}", param="toa")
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
    dt = float(gps_to_utc(t) - gps_to_utc(t_ref))  # T - T0 in UTC (calendar) seconds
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
_GPS_T0 = utc_to_gps(_dt.datetime(1993, 7, 1))  # GPS week 703, TOW 345609 s (GPS-UTC = 9 s)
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

    Raises
    ------
    InvalidParameterError
        If ``toa`` is given without ``week``, ``week`` is not a non-negative
        integer, or ``toa`` is outside [0, 604800) s.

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
_GAL_T0 = utc_to_gps(_dt.datetime(2010, 3, 21))  # GPS week 1576, TOW 15 s (GPS-UTC = 15 s)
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

    Raises
    ------
    InvalidParameterError
        If ``toa`` is given without ``week``, ``week`` is not a non-negative
        integer, or ``toa`` is outside [0, 604800) s.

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
