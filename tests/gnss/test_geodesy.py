"""Tests of crlb.gnss._geodesy: WGS 84 geodetic, ECEF, east-north-up, azimuth/elevation."""

from __future__ import annotations

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.gnss import (
    WGS84_A,
    WGS84_F,
    ecef_to_enu,
    enu_to_az_el,
    geodetic_to_ecef,
)


def test_geodetic_to_ecef_special_points_and_inverse():
    np.testing.assert_allclose(geodetic_to_ecef(0.0, 0.0, 10.0), [WGS84_A + 10.0, 0.0, 0.0])
    np.testing.assert_allclose(geodetic_to_ecef(0.0, 90.0), [0.0, WGS84_A, 0.0], atol=1e-9)
    b = WGS84_A * (1 - WGS84_F)
    np.testing.assert_allclose(geodetic_to_ecef(90.0, 0.0), [0.0, 0.0, b], atol=1e-9)
    # independent inverse: fixed-point iteration for the latitude
    rng = np.random.default_rng(3)
    lat, lon, h = rng.uniform(-89, 89, 50), rng.uniform(-180, 180, 50), rng.uniform(-1e3, 2e7, 50)
    x, y, z = np.moveaxis(geodetic_to_ecef(lat, lon, h), -1, 0)
    e2 = WGS84_F * (2 - WGS84_F)
    p = np.hypot(x, y)
    phi = np.arctan2(z, p * (1 - e2))
    for _ in range(50):
        nn = WGS84_A / np.sqrt(1 - e2 * np.sin(phi) ** 2)
        hh = p / np.cos(phi) - nn
        phi = np.arctan2(z, p * (1 - e2 * nn / (nn + hh)))
    np.testing.assert_allclose(np.degrees(phi), lat, atol=1e-9)  # 1e-9 deg = 0.1 mm
    np.testing.assert_allclose(np.degrees(np.arctan2(y, x)), lon, atol=1e-9)
    np.testing.assert_allclose(hh, h, atol=1e-4)  # 0.1 mm


def test_enu_at_0n_0e_is_dy_dz_dx():
    rng = np.random.default_rng(4)
    pts = rng.normal(0.0, 3e7, (20, 3))
    d = pts - [WGS84_A, 0.0, 0.0]
    np.testing.assert_allclose(ecef_to_enu(pts, 0.0, 0.0), d[:, [1, 2, 0]], atol=1e-8)


def test_enu_axes_are_the_geodetic_tangent_directions():
    """Independent route: east and north are the normalized derivatives of the geodetic map."""
    for lat, lon, h in [(37.0, -122.0, 10.0), (-60.0, 170.0, 0.0), (5.0, 45.0, 3000.0)]:
        step = 1e-5  # [deg]; central differences: direction error ~ (step rad)^2 ~ 3e-14
        east = geodetic_to_ecef(lat, lon + step, h) - geodetic_to_ecef(lat, lon - step, h)
        north = geodetic_to_ecef(lat + step, lon, h) - geodetic_to_ecef(lat - step, lon, h)
        east /= np.linalg.norm(east)
        north /= np.linalg.norm(north)
        up = np.cross(east, north)
        origin = geodetic_to_ecef(lat, lon, h)
        d = np.array([1e3, -2e6, 5e5])
        got = ecef_to_enu(origin + d, lat, lon, h)
        # FD direction error plus rounding of 6e6 m coordinates over a 1e-5 deg step
        # (~1e-16 * 6e6 / 1.1 m ~ 1e-9 relative) on a 2e6 m vector: 1e-2 m.
        np.testing.assert_allclose(got, [d @ east, d @ north, d @ up], atol=1e-2)


def test_az_el_zenith_and_due_east():
    _, el = enu_to_az_el(ecef_to_enu([WGS84_A + 2e7, 0.0, 0.0], 0.0, 0.0))
    assert el == pytest.approx(np.pi / 2, abs=1e-15)
    az, el = enu_to_az_el(ecef_to_enu([WGS84_A, 1e6, 0.0], 0.0, 0.0))
    assert np.degrees(az) == pytest.approx(90.0, abs=1e-12)
    assert np.degrees(el) == pytest.approx(0.0, abs=1e-12)
    az, _ = enu_to_az_el([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])
    np.testing.assert_allclose(np.degrees(az), [0.0, 180.0, 270.0])


@pytest.mark.parametrize(
    "lat, lon, height, pattern",
    [
        (100.0, 0.0, 0.0, r"lat must be in \[-90, 90\] \[deg\], got 100\.0"),
        (-90.5, 0.0, 0.0, r"lat must be in \[-90, 90\]"),
        ([0.0, 91.0], 0.0, 0.0, r"lat must be in \[-90, 90\]"),
        (np.nan, 0.0, 0.0, "lat must be finite"),
        (0.0, 360.0, 0.0, r"lon must be in \[-180, 360\)"),
        (0.0, -1e308, 0.0, r"lon must be in \[-180, 360\)"),
        (0.0, np.inf, 0.0, "lon must be finite"),
        (0.0, 0.0, np.nan, "height must be finite"),
        ("45", 0.0, 0.0, "lat must be a real number"),
        (True, 0.0, 0.0, "lat must be a real number"),
    ],
)
def test_impossible_receivers_are_refused(lat, lon, height, pattern):
    with pytest.raises(InvalidParameterError, match=pattern):
        geodetic_to_ecef(lat, lon, height)
    with pytest.raises(InvalidParameterError, match=pattern):
        ecef_to_enu([7e6, 0.0, 0.0], lat, lon, height)


def test_the_ends_of_the_ranges_are_accepted():
    for lat, lon in ((90.0, 0.0), (-90.0, -180.0), (0.0, 359.999), (45.0, -179.0)):
        assert np.all(np.isfinite(geodetic_to_ecef(lat, lon)))
    np.testing.assert_allclose(
        geodetic_to_ecef(0.0, 270.0), geodetic_to_ecef(0.0, -90.0), atol=1e-6
    )
