"""Tests of crlb.gnss._constellations: the nominal GPS and Galileo constellations."""

from __future__ import annotations

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.gnss import (
    MU,
    OMEGA_E,
    WGS84_A,
    WGS84_J2,
    Almanac,
    galileo_nominal,
    gps_nominal,
    gps_time,
    greenwich_sidereal_angle,
    positions,
    read_yuma,
)

from ._support import (
    ALMANACS,
    TABLE_RAAN,
    TABLE_U,
    needs_files,
    node_longitude_and_u,
    rot_z,
    wrap,
)


def test_nominal_gps_reproduces_table_3_1_in_inertial_space():
    """Independent route: undo the Earth rotation at the epoch, read RAAN and u back."""
    nominal = gps_nominal()
    # The node regression moves the plane during the 1 s baseline and tilts a two-point normal
    # by |OmegaDot| r sin(i) / v ~ 4e-5 rad; OmegaDot plays no role at the epoch itself, so
    # the check uses the same elements with OmegaDot = 0.
    fields = ("name", "prn", "health", "e", "toa", "week", "i", "sqrt_a", "omega0", "omega", "m0")
    gps = Almanac(**{f: getattr(nominal, f) for f in fields}, omega_dot=np.zeros(24))
    week, tow = 703, 345609.0  # the epoch T0
    gha0 = np.radians((18 + 36 / 60 + 14.4 / 3600) * 15)
    r0 = positions(gps, week, tow) @ rot_z(gha0).T
    r1 = positions(gps, week, tow + 1.0) @ rot_z(gha0 + OMEGA_E * 1.0).T
    h = np.cross(r0, r1)
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    raan = np.arctan2(h[:, 0], -h[:, 1])
    incl = np.arccos(h[:, 2])
    node = np.stack([np.cos(raan), np.sin(raan), np.zeros(24)], axis=-1)
    u = np.arctan2(np.sum(r0 * np.cross(h, node), -1), np.sum(r0 * node, -1))
    # Rounding only: ~1e-8 m position errors over the 3.9 km baseline give ~3e-12 rad.
    # 1e-9 rad is 17000x smaller than one unit (0.001 deg) of the table.
    tol = 1e-9
    assert np.max(np.abs(wrap(raan - TABLE_RAAN))) < tol
    assert np.max(np.abs(wrap(u - TABLE_U))) < tol
    assert np.max(np.abs(incl - np.radians(55.0))) < tol
    assert nominal.labels[::4] == ("A1", "B1", "C1", "D1", "E1", "F1")


@needs_files
def test_nominal_gps_matches_ed259_up_to_a_common_rotation():
    ed = read_yuma(ALMANACS / "gps_nominal_ed259_week1930.alm")
    ours = gps_nominal()
    lam_ed, u_ed = node_longitude_and_u(ed)
    lam, u = node_longitude_and_u(ours)
    # slots matched in table order (PRN k of ED-259 = slot k of A1..F4): ED-259 groups
    # PRNs 1-4, 5-8, ... in planes, as Table 3-1 does
    assert np.all(np.ptp(ed.omega0.reshape(6, 4), axis=1) == 0)
    d_lam, d_u = wrap(lam_ed - lam), wrap(u_ed - u)
    # ED-259 prints 11 significant digits (rounding <= 5e-10 rad on values up to 6.3 rad);
    # a per-slot error of one table unit (0.001 deg = 1.7e-5 rad) would exceed 1e-8 rad.
    assert np.ptp(wrap(d_lam - d_lam[0])) < 1e-8
    assert np.ptp(wrap(d_u - d_u[0])) < 1e-8
    # The common offsets are a rotation of the whole pattern: in ED-259 the node longitudes
    # at the week start are Table 3-1 RAAN - 84.762 deg and the phases u - 28.586 deg.
    np.testing.assert_allclose(np.degrees(wrap(ed.omega0 - TABLE_RAAN)), -84.762, atol=1e-6)
    np.testing.assert_allclose(np.degrees(wrap(ed.m0 - TABLE_U)), -28.586, atol=1e-6)
    # same inclination (11-digit print) and the same orbit size: ED-259 uses A = 26,559.8 km,
    # the Keplerian axis whose mean motion is the repeat-ground-track rate 2 (OmegaE -
    # OmegaDot) with its OmegaDot (26,559.794 km, printed to 0.1 km); the table has 26,559.7.
    np.testing.assert_allclose(ed.i, np.radians(55.0), atol=1e-10)
    rate = 2 * (OMEGA_E - ed.omega_dot[0])
    assert abs(ed.semi_major_axis[0] - (MU / rate**2) ** (1 / 3)) < 50.0
    assert abs(ed.semi_major_axis[0] - ours.semi_major_axis[0]) < 150.0


@needs_files
@pytest.mark.parametrize("name", ["gps_yuma_2020-01-01.alm", "gps_yuma_week1011.alm"])
def test_j2_nodal_rate_against_broadcast_almanacs(name):
    """The J2 secular rate used for the nominal slots explains the broadcast OmegaDot."""
    alm = read_yuma(ALMANACS / name).healthy()
    a = alm.semi_major_axis
    j2 = -1.5 * np.sqrt(MU / a**3) * WGS84_J2 * (WGS84_A / a) ** 2 * np.cos(alm.i)
    j2 = j2 / (1 - alm.e**2) ** 2
    ratio = alm.omega_dot / j2
    # Sun and Moon add about 1 % to the nodal regression of GPS orbits; the broadcast
    # values are fits over a few days and scatter by ~2 %.
    assert abs(ratio.mean() - 1.0) < 0.03
    assert np.all(np.abs(ratio - 1.0) < 0.1)


def test_reepoched_nominal_gps_agrees_with_propagation():
    """Moving the slots analytically agrees with Kepler propagation over half a day."""
    base = gps_nominal()
    toa = 400000.0
    moved = gps_nominal(week=703, toa=toa)
    dt_ = toa - base.toa[0]
    p0, p1 = positions(base, 703, toa), positions(moved, 703, toa)
    a = base.semi_major_axis[0]
    # Kepler runs at n(A) while the reference slot runs at 2 (OmegaE - OmegaDot); the IAU
    # sidereal rate exceeds OmegaE by 7.1e-12 rad/s (precession). Bound plus 1 m.
    n = np.sqrt(MU / a**3)
    bound = a * dt_ * (abs(n - 2 * (OMEGA_E - base.omega_dot[0])) + 7.1e-12) + 1.0
    dist = np.linalg.norm(p0 - p1, axis=-1)
    assert np.all(dist < bound) and bound < 3000.0
    with pytest.raises(InvalidParameterError, match=r"toa=.* given without week"):
        gps_nominal(toa=3.0)
    with pytest.raises(InvalidParameterError, match="toa must be in"):
        gps_nominal(week=703, toa=-1.0)
    with pytest.raises(InvalidParameterError, match="week must be a non-negative integer"):
        galileo_nominal(week=1.5)


def test_galileo_walker_structure():
    gal = galileo_nominal()
    assert gal.week[0] == 1576 and gal.toa[0] == 15.0  # 2010-03-21 00:00 UTC, GPS-UTC 15 s
    lam, u = node_longitude_and_u(gal)
    lam, u = lam.reshape(3, 8), u.reshape(3, 8)
    # planes 120 deg apart, slots 45 deg apart, +15 deg phase from one plane to the next
    np.testing.assert_allclose(np.degrees(wrap(lam[1:, 0] - lam[:-1, 0])), 120.0, atol=1e-9)
    assert np.all(np.ptp(lam, axis=1) < 1e-12)
    np.testing.assert_allclose(np.degrees(wrap(np.diff(u, axis=1))), 45.0, atol=1e-9)
    np.testing.assert_allclose(np.degrees(wrap(u[1:, 0] - u[:-1, 0])), 15.0, atol=1e-9)
    np.testing.assert_allclose(gal.i, np.radians(56.0), rtol=0, atol=1e-15)
    np.testing.assert_allclose(gal.semi_major_axis, 29_600.318e3, rtol=1e-15)


def test_galileo_reference_restated_at_2016_11_21():
    """GSC 'orbital and technical parameters' (epoch 2016-11-21 00:00 UTC, GPS-UTC = 17 s):
    plane A RAAN 317.632 deg, slot A01 argument of latitude 180.153 deg."""
    week, tow = 1924, 86400.0 + 17.0  # Monday 2016-11-21
    gal = galileo_nominal(week=week, toa=tow)
    lam, u = node_longitude_and_u(gal)
    raan = lam[0] + greenwich_sidereal_angle(gps_time(week, tow))
    # the page rounds to 0.001 deg; the linear laws from the 2010 epoch over calendar days
    # give 317.6316 and 180.1524 deg. Counting the 2 leap seconds would give u = 180.1666
    # deg (1 s moves u by 0.007 deg) and fail.
    assert abs(np.degrees(wrap(raan - np.radians(317.632)))) < 0.001
    assert abs(np.degrees(wrap(u[0] - np.radians(180.153)))) < 0.002


@needs_files
def test_galileo_matches_ed259_file():
    ed = read_yuma(ALMANACS / "galileo_nominal_ed259_week1930.alm")
    lam_ed, u_ed = node_longitude_and_u(ed)
    # the file's own Walker structure
    lam_p, u_p = lam_ed.reshape(3, 8), u_ed.reshape(3, 8)
    np.testing.assert_allclose(np.degrees(wrap(lam_p[1:, 0] - lam_p[:-1, 0])), 120.0, atol=1e-6)
    np.testing.assert_allclose(np.degrees(wrap(np.diff(u_p, axis=1))), 45.0, atol=1e-6)
    np.testing.assert_allclose(np.degrees(wrap(u_p[1:, 0] - u_p[:-1, 0])), 15.0, atol=1e-6)
    np.testing.assert_allclose(ed.i, np.radians(56.0), atol=1e-10)
    # ED-259's A (29,599.801 km) is the Keplerian axis of the reference along-track rate
    # 613.72253566 deg/day (29,599.803 km); the reference A is 29,600.318 km.
    rate = np.radians(613.72253566) / 86400
    assert abs(ed.semi_major_axis[0] - (MU / rate**2) ** (1 / 3)) < 10.0
    assert abs(ed.semi_major_axis[0] - 29_600.318e3) < 1000.0
    # ED-259's OmegaDot is the reference -0.02764398 deg/day to 1.1e-5 (its own rounding)
    np.testing.assert_allclose(ed.omega_dot, np.radians(-0.02764398) / 86400, rtol=2e-5)
    # our reference laws evaluated at the file's epoch (week 1930, toa 0)
    ours = galileo_nominal(week=1930, toa=0.0)
    lam, u = node_longitude_and_u(ours)
    # Measured: 0.0027 deg in node longitude (UT1 - UTC was ~0.6 s then: 0.0025 deg of
    # sidereal angle) and 0.0044 deg in phase (0.6 s of motion; ED-259 rounds to 0.001 deg).
    # 0.01 deg bounds both while a slot mix-up (>= 15 deg), GPS time taken for UTC at the
    # week start (18 s: 0.075 deg of sidereal angle) or counting the leap seconds since
    # 2010 (2 s: 0.014 deg of phase) fails.
    assert np.max(np.abs(np.degrees(wrap(lam - lam_ed)))) < 0.01
    assert np.max(np.abs(np.degrees(wrap(u - u_ed)))) < 0.01


def test_reepoched_galileo_agrees_with_propagation():
    base = galileo_nominal()
    toa = 15.0 + 43200.0
    moved = galileo_nominal(week=1576, toa=toa)
    a = base.semi_major_axis[0]
    n = np.sqrt(MU / a**3)
    bound = a * 43200.0 * (abs(n - np.radians(613.72253566) / 86400) + 7.1e-12) + 1.0
    dist = np.linalg.norm(positions(base, 1576, toa) - positions(moved, 1576, toa), axis=-1)
    assert np.all(dist < bound) and bound < 5000.0
