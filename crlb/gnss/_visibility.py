"""What a receiver sees: satellites as local anchors, look angles, visibility.

The paper's Section VI views the constellation from 0 deg latitude, 0 deg
longitude and lets each vehicle see the satellites above an elevation mask
drawn uniformly in [55, 85] deg. :func:`enu_positions` turns each satellite
into a 3-D anchor in the east-north-up frame of the road origin: a vehicle
estimated in the horizontal plane then gets the Jacobian row
``-cos(el) * (sin(az), cos(az))`` from that anchor, the rule of the static
core for 3-D anchors linked to 2-D agents. :func:`mean_visible_count` is the
expected number seen under a uniformly random mask.

Examples
--------
>>> from crlb.gnss import GPS_NOMINAL_WEEK, PAPER_TOW, gps_nominal
>>> az, el = azimuth_elevation(gps_nominal(), GPS_NOMINAL_WEEK, PAPER_TOW, 0.0, 0.0)
>>> int((el > 0).sum()), round(float(mean_visible_count(el, (55.0, 85.0))), 3)
(9, 0.027)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import degrees, mask_range

from ._almanac import Almanac
from ._geodesy import ecef_to_enu, enu_to_az_el
from ._orbits import positions

__all__ = ["azimuth_elevation", "enu_positions", "mean_visible_count", "visible"]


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

    Raises
    ------
    InvalidParameterError
        If a week is not an integer, a time is not finite, or a week is more
        than 512 weeks from the almanac's (see :func:`~crlb.gnss.positions`).

    Examples
    --------
    >>> from crlb.gnss import PAPER_TOW, gps_nominal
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

    Parameters
    ----------
    almanac : Almanac
        The constellation.
    week, tow : array_like
        GPS week and time of week [s] (see :func:`~crlb.gnss.positions`).
    lat, lon : float
        Geodetic latitude and longitude of the receiver [deg].
    height : float
        Height of the receiver above the ellipsoid [m].

    Returns
    -------
    az, el : ndarray, shape ``broadcast(week, tow).shape + (n_sat,)``
        Azimuth (clockwise from north, in [0, 2 pi)) and elevation [rad]
        (see :func:`~crlb.gnss.enu_to_az_el`).

    Raises
    ------
    InvalidParameterError
        If a week is not an integer, a time is not finite, or a week is more
        than 512 weeks from the almanac's (see :func:`~crlb.gnss.positions`).

    Examples
    --------
    >>> from crlb.gnss import PAPER_TOW, gps_nominal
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

    Raises
    ------
    InvalidParameterError
        If a mask is not a finite elevation in [-90, 90] deg, or for the
        receiver and the times as in :func:`azimuth_elevation`.

    Examples
    --------
    >>> from crlb.gnss import PAPER_TOW, gps_nominal
    >>> vis = visible(gps_nominal(), 703, PAPER_TOW, 0.0, 0.0, [[0.0], [55.0]])
    >>> vis.sum(axis=-1).tolist()
    [9, 1]
    """
    mask = np.radians(degrees("mask_deg", mask_deg, -90.0, 90.0))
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
        Bounds (low, high) [deg] of the uniform mask, ``-90 <= low <= high
        <= 90``; ``low == high`` is a fixed mask.

    Returns
    -------
    ndarray, shape (...)
        :math:`\\sum_s P(\\text{mask} < el_s) = \\sum_s
        \\operatorname{clip}((el_s - lo)/(hi - lo), 0, 1)`, the mean number of
        satellites a vehicle sees at one time step when its mask is redrawn at
        every step (the paper uses [55, 85] deg). For a fixed mask, the
        number of satellites above it.

    Raises
    ------
    InvalidParameterError
        If the mask range is not two finite elevations with
        ``-90 <= low <= high <= 90`` [deg].

    Examples
    --------
    >>> float(mean_visible_count(np.radians([60.0, 85.0, 10.0]), (55.0, 85.0)))
    1.1666666666666665
    >>> float(mean_visible_count(np.radians([60.0, 85.0, 10.0]), (55.0, 55.0)))
    2.0
    """
    lo, hi = mask_range("mask_range_deg", mask_range_deg)
    if lo == hi:
        return np.sum(np.degrees(np.asarray(el, dtype=np.float64)) > lo, axis=-1).astype(float)
    p = np.clip((np.degrees(np.asarray(el, dtype=np.float64)) - lo) / (hi - lo), 0.0, 1.0)
    return np.nansum(p, axis=-1)
