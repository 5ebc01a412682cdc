"""Receiver geometry on the WGS 84 ellipsoid: geodetic to ECEF to east-north-up to az/el.

Latitude and longitude are geodetic, in degrees (the user-facing convention of
geodesy): latitude in [-90, 90], longitude in [-180, 360) (east longitude in
either convention); anything else, or a non-finite value, is an
:class:`~crlb.errors.InvalidParameterError`. Heights above the ellipsoid and
coordinates are in metres; azimuth
(clockwise from north, in [0, 2 pi)) and elevation are returned in radians,
ready for trigonometry.

Examples
--------
>>> enu = ecef_to_enu(geodetic_to_ecef(0.0, 1e-3, 100.0), 0.0, 0.0)  # 111 m east, 100 m up
>>> [round(float(v), 1) for v in enu]
[111.3, 0.0, 100.0]
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import degrees, real_array

__all__ = ["WGS84_A", "WGS84_F", "ecef_to_enu", "enu_to_az_el", "geodetic_to_ecef"]

#: WGS 84 semi-major axis [m] and flattening (NIMA TR8350.2).
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563


def _geodetic(lat: ArrayLike, lon: ArrayLike, height: ArrayLike) -> tuple[NDArray, ...]:
    """Checked latitude, longitude [deg] and height [m] as float arrays."""
    return (
        degrees("lat", lat, -90.0, 90.0),
        degrees("lon", lon, -180.0, 360.0, high_open=True),
        real_array("height", height, unit="m"),
    )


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

    Raises
    ------
    InvalidParameterError
        A latitude outside [-90, 90], a longitude outside [-180, 360), or a
        value that is not a finite number.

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
    lat, lon, h = _geodetic(lat, lon, height)
    phi, lam = np.radians(lat), np.radians(lon)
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

    Raises
    ------
    InvalidParameterError
        For the receiver as in :func:`geodetic_to_ecef`.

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
    lat, lon, height = _geodetic(lat, lon, height)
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
