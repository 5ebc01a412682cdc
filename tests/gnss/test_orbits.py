"""Tests of crlb.gnss: orbits, nominal constellations, look angles, visibility, DOP."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from crlb.errors import InvalidParameterError, NotLocalizableError
from crlb.gnss import Almanac, read_yuma
from crlb.gnss._orbits import (
    GPS_NOMINAL_WEEK,
    MU,
    OMEGA_E,
    PAPER_TOW,
    WGS84_A,
    WGS84_F,
    azimuth_elevation,
    dop,
    eccentric_anomaly,
    ecef_to_enu,
    enu_positions,
    enu_to_az_el,
    galileo_nominal,
    geodetic_to_ecef,
    gps_nominal,
    gps_time,
    greenwich_sidereal_angle,
    mean_visible_count,
    positions,
    visible,
)

ALMANACS = Path("/work/shared/almanacs")
needs_files = pytest.mark.skipif(
    not ALMANACS.is_dir(), reason="sample almanacs /work/shared/almanacs not available"
)
TWO_PI = 2.0 * np.pi

# GPS SPS Performance Standard (2001) Table 3-1, copied from /work/shared/GNSS.md
# independently of the module's copy: plane RAAN and slot arguments of latitude [deg].
TABLE_3_1 = {
    "A": (272.847, (268.126, 161.786, 11.676, 41.806)),
    "B": (332.847, (80.956, 173.336, 309.976, 204.376)),
    "C": (32.847, (111.876, 11.796, 339.666, 241.556)),
    "D": (92.847, (135.226, 265.446, 35.156, 167.356)),
    "E": (152.847, (197.046, 302.596, 66.066, 333.686)),
    "F": (212.847, (238.886, 345.226, 105.206, 135.346)),
}
TABLE_RAAN = np.radians(np.repeat([v[0] for v in TABLE_3_1.values()], 4))
TABLE_U = np.radians(np.concatenate([v[1] for v in TABLE_3_1.values()]))


def wrap(x):
    """Angle(s) reduced to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(x), TWO_PI)


def rot_z(angle):
    """Rotation matrices about z (one per angle for an array)."""
    angle = np.asarray(angle, dtype=float)
    return Rotation.from_euler("z", angle[..., None] if angle.ndim else angle).as_matrix()


def synthetic(e, *, omega_dot=0.0, n=5, seed=0, toa=86400.0, week=2000) -> Almanac:
    rng = np.random.default_rng(seed)
    return Almanac(
        name="synthetic",
        prn=np.arange(1, n + 1),
        health=np.zeros(n, int),
        e=np.full(n, e),
        toa=np.full(n, toa),
        week=np.full(n, week),
        i=rng.uniform(0.1, 3.0, n),
        omega_dot=np.full(n, omega_dot),
        sqrt_a=rng.uniform(4000.0, 6000.0, n),
        omega0=rng.uniform(-np.pi, np.pi, n),
        omega=rng.uniform(-np.pi, np.pi, n),
        m0=rng.uniform(-np.pi, np.pi, n),
    )


def to_inertial(alm: Almanac, week, tow, t_ref):
    """ECEF positions rotated back by the Earth rotation accumulated since t_ref [s]."""
    p = positions(alm, week, tow)
    angle = OMEGA_E * (gps_time(week, tow) - t_ref)
    return np.einsum("...ij,...sj->...si", rot_z(np.atleast_1d(angle)), p.reshape(-1, len(alm), 3))


# --------------------------------------------------------------------------------- Kepler


def test_kepler_against_brentq():
    for e in (0.0, 0.01, 0.3, 0.7, 0.95):
        for m in np.linspace(-20.0, 20.0, 41):
            E = float(eccentric_anomaly(m, e))
            ref = brentq(lambda x, e=e, m=m: x - e * np.sin(x) - m, m - 1.0, m + 1.0, xtol=1e-15)
            # Newton stops at steps <= 1e-12 rad (quadratic convergence: error far smaller);
            # |M| <= 20 rad keeps the 2 pi reduction error at ~1e-14 rad.
            assert abs(E - ref) < 1e-11, (e, m)
    E = eccentric_anomaly(np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([0.1, 0.9]))
    assert E.shape == (2, 2)


# ----------------------------------------------------------------------------- positions


def test_circular_orbit_closed_form():
    """For e = 0 the position is R_z(Omega) R_x(i) (A cos u, A sin u, 0)."""
    alm = synthetic(0.0, omega_dot=-8e-9, n=7)
    week, tow = 2000, np.array([0.0, 86400.0, 500000.0, 604799.0, 700000.0])
    tk = (tow[:, None] - alm.toa) + (week - alm.week) * 604800.0
    a = alm.semi_major_axis
    u = alm.m0 + alm.omega + np.sqrt(MU / a**3) * tk
    node = alm.omega0 + (alm.omega_dot - OMEGA_E) * tk - OMEGA_E * alm.toa
    got = positions(alm, week, tow)
    for t in range(len(tow)):
        for s in range(len(alm)):
            rot = Rotation.from_euler("ZX", [node[t, s], alm.i[s]]).as_matrix()
            ref = rot @ (a[s] * np.array([np.cos(u[t, s]), np.sin(u[t, s]), 0.0]))
            # float64 rounding of ~3e7 m coordinates is ~1e-8 m; 1e-6 m leaves margin for the
            # different operation order of the two routes.
            np.testing.assert_allclose(got[t, s], ref, rtol=0, atol=1e-6)


@pytest.mark.parametrize("e", [0.01, 0.3, 0.8])
def test_radius_and_vis_viva(e):
    """|r| = A (1 - e cos E) with E from brentq; inertial speed obeys v^2 = mu (2/r - 1/A)."""
    alm = synthetic(e, n=6, seed=1)
    week, tow = 2000, np.linspace(0.0, 604000.0, 9)
    p = positions(alm, week, tow)
    a = alm.semi_major_axis
    n = np.sqrt(MU / a**3)
    m = alm.m0 + n * (tow[:, None] - alm.toa)
    E = np.vectorize(lambda mm, ee: brentq(lambda x: x - ee * np.sin(x) - mm, mm - 1, mm + 1,
                                           xtol=1e-15))(m, alm.e)  # fmt: skip
    # radius: rounding only (|r| ~ 3e7 m, eps 2.2e-16 -> 7e-9 m); 1e-6 m margin
    np.testing.assert_allclose(np.linalg.norm(p, axis=-1), a * (1 - e * np.cos(E)), atol=1e-6)
    h = 0.25  # [s] central-difference step
    t_ref = float(gps_time(week, 0.0))
    plus = to_inertial(alm, week, tow + h, t_ref)
    minus = to_inertial(alm, week, tow - h, t_ref)
    v2 = np.sum(((plus - minus) / (2 * h)) ** 2, axis=-1)
    r = np.linalg.norm(p, axis=-1)
    expected = MU * (2.0 / r - 1.0 / a)
    # Central differences underestimate a speed turning at angular rate w by (w h)^2 / 6,
    # i.e. v^2 by (w h)^2 / 3; the fastest rate is at perigee, w = n (1+e)^2 / (1-e^2)^1.5.
    # Factor 3 for the radial terms; rounding (3e7 m * 1e-16 / 0.5 s) is negligible.
    w = n * (1 + e) ** 2 / (1 - e**2) ** 1.5
    # Rounding: M = M0 + n t_k reaches |M| ~ 100 rad, so each position carries ~A eps |M|;
    # differenced over 2h and relative to v, twice that for v^2 (factor 2 margin).
    rounding = 2 * 2 * (a * 2.2e-16 * np.max(np.abs(m)) / (2 * h)) / np.sqrt(MU / a)
    assert np.all(np.abs(v2 / expected - 1.0) < 3 * (w * h) ** 2 / 3 + rounding)


@needs_files
def test_radius_of_real_almanac():
    alm = read_yuma(ALMANACS / "gps_yuma_2020-01-01.alm", week_rollover=2)
    tow = np.array([0.0, 503808.0, 600000.0])
    p = positions(alm, 2086, tow)
    tk = tow[:, None] - alm.toa
    m = alm.m0 + np.sqrt(MU / alm.semi_major_axis**3) * tk
    E = np.vectorize(lambda mm, ee: brentq(lambda x: x - ee * np.sin(x) - mm, mm - 1, mm + 1,
                                           xtol=1e-15))(m, alm.e)  # fmt: skip
    r = alm.semi_major_axis * (1 - alm.e * np.cos(E))
    np.testing.assert_allclose(np.linalg.norm(p, axis=-1), r, atol=1e-6)  # rounding only


def test_positions_vectorized_over_times_equals_scalar_calls():
    alm = gps_nominal()
    tows = np.array([0.0, 1000.0, 568800.0])
    batch = positions(alm, 703, tows)
    assert batch.shape == (3, 24, 3)
    for k, t in enumerate(tows):
        np.testing.assert_array_equal(batch[k], positions(alm, 703, t))
    weeks = positions(alm, np.array([[703], [704]]), tows)
    assert weeks.shape == (2, 3, 24, 3)
    np.testing.assert_array_equal(weeks[1, 0], positions(alm, 704, 0.0))


def test_time_is_continuous_across_weeks_no_302400_wrap():
    """toa = 0 evaluated late in the week must not be pulled back by a week."""
    alm = synthetic(0.05, toa=0.0)
    late = positions(alm, 2000, 568800.0)
    np.testing.assert_allclose(late, positions(alm, 2001, 568800.0 - 604800.0), atol=1e-6)
    wrapped = positions(alm, 1999, 568800.0)  # what the +-302400 s wrap would compute
    assert np.min(np.linalg.norm(late - wrapped, axis=-1)) > 1e5


def test_week_convention_mismatch_is_rejected():
    alm = synthetic(0.0, week=38)
    with pytest.raises(InvalidParameterError, match=r"week=2086 is 2048 weeks .*modulo-1024"):
        positions(alm, 2086, 0.0)
    with pytest.raises(InvalidParameterError, match="week must hold integers"):
        positions(alm, 38.5, 0.0)
    with pytest.raises(InvalidParameterError, match="tow must be finite"):
        positions(alm, 38, np.inf)


# ------------------------------------------------------------------ nominal GPS constellation


def test_sps_epoch_and_greenwich_angle():
    # 1993-07-01 00:00 UTC is GPS week 703, Thursday, TOW 4 days + 9 leap seconds.
    gps = gps_nominal()
    assert gps.week[0] == GPS_NOMINAL_WEEK == 703 and gps.toa[0] == 4 * 86400 + 9
    # Table 3-1's GHA 18h36m14.4s against the IAU 1982 sidereal time at that instant: the
    # table value is 1.1 s of time larger (UT1-UTC was about -0.1 s; the table's exact time
    # scale is not stated), so 2 s of time bounds it.
    gmst = greenwich_sidereal_angle(gps_time(703, 345609.0))
    assert abs(np.degrees(gmst) * 240.0 - (18 * 3600 + 36 * 60 + 14.4)) < 2.0


def test_gmst_against_vallado_example():
    # Vallado, Fundamentals of Astrodynamics, Example 3-5: 1992-08-20 12:14 UT1 ->
    # GMST = 152.578787810 deg. GPS - UTC was 8 s; the function takes UT1 = UTC.
    t = (dt.datetime(1992, 8, 20, 12, 14) - dt.datetime(1980, 1, 6)).total_seconds() + 8
    assert abs(np.degrees(greenwich_sidereal_angle(t)) - 152.578787810) < 1e-6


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


def node_longitude_and_u(alm: Almanac):
    """Earth-fixed node longitude and argument of latitude at each satellite's toa."""
    return alm.omega0 - OMEGA_E * alm.toa, alm.m0 + alm.omega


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
    from crlb.gnss._orbits import WGS84_J2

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


# -------------------------------------------------------------------------------- Galileo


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


# ---------------------------------------------------------------------- receiver geometry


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


def test_satellite_overhead_of_0n_0e_from_an_almanac():
    # equatorial circular orbit with the satellite over longitude 0 at toa
    alm = Almanac(
        name="over",
        prn=[1],
        health=[0],
        e=[0.0],
        toa=[0.0],
        week=[2000],
        i=[0.0],
        omega_dot=[0.0],
        sqrt_a=[5153.6],
        omega0=[0.0],
        omega=[0.0],
        m0=[0.0],
    )
    _, el = azimuth_elevation(alm, 2000, 0.0, 0.0, 0.0)
    assert np.degrees(el[0]) == pytest.approx(90.0, abs=1e-9)


def test_enu_anchor_gives_the_paper_jacobian_row():
    """Range from a horizontal position p to the 3-D anchor s: gradient -cos(el)(sin az, cos az)."""
    s = enu_positions(gps_nominal(), 703, PAPER_TOW, 0.0, 0.0)
    az, el = enu_to_az_el(s)
    step = 0.5  # [m]; central differences of the range, error ~ step^2 / range ~ 1e-8
    rng_ = lambda p: np.linalg.norm(s - [p[0], p[1], 0.0], axis=-1)  # noqa: E731
    grad = np.stack([(rng_([step, 0]) - rng_([-step, 0])) / (2 * step),
                     (rng_([0, step]) - rng_([0, -step])) / (2 * step)], axis=-1)  # fmt: skip
    ref = -np.cos(el)[:, None] * np.stack([np.sin(az), np.cos(az)], axis=-1)
    np.testing.assert_allclose(grad, ref, atol=1e-7)


def test_visible_masks_and_health():
    gps = gps_nominal()
    _, el = azimuth_elevation(gps, 703, PAPER_TOW, 0.0, 0.0)
    vis = visible(gps, 703, PAPER_TOW, 0.0, 0.0, 0.0)
    np.testing.assert_array_equal(vis, el > 0)
    masks = np.array([[0.0], [30.0], [90.0]])
    assert visible(gps, 703, PAPER_TOW, 0.0, 0.0, masks).shape == (3, 24)
    sick = Almanac(**{f: getattr(gps, f) for f in ("name", "prn", "e", "toa", "week", "i",
                   "omega_dot", "sqrt_a", "omega0", "omega", "m0")}, health=[1] * 24)  # fmt: skip
    assert not visible(sick, 703, PAPER_TOW, 0.0, 0.0, 0.0).any()
    assert visible(sick, 703, PAPER_TOW, 0.0, 0.0, 0.0, healthy_only=False).sum() == vis.sum()
    with pytest.raises(InvalidParameterError, match="mask_deg must be finite"):
        visible(gps, 703, PAPER_TOW, 0.0, 0.0, np.nan)


# ---------------------------------------------------------------------------------- DOP


def test_dop_zenith_plus_three_on_the_horizon():
    # G^T G = [[1.5,0,0,0],[0,1.5,0,0],[0,0,1,-1],[0,0,-1,4]]: HDOP^2 = 2/1.5 = 4/3; the
    # (up, clock) block [[1,-1],[-1,4]] has inverse [[4,1],[1,1]]/3: VDOP^2 = 4/3,
    # TDOP^2 = 1/3, PDOP^2 = 8/3, GDOP^2 = 3.
    d = dop(np.radians([0.0, 0.0, 120.0, 240.0]), np.radians([90.0, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose([d.hdop**2, d.vdop**2, d.tdop**2, d.pdop**2, d.gdop**2],
                               [4 / 3, 4 / 3, 1 / 3, 8 / 3, 3.0], rtol=1e-13)  # fmt: skip
    assert isinstance(d.gdop, float)


@pytest.mark.parametrize(("n", "el_deg"), [(3, 30.0), (5, 45.0), (8, 70.0)])
def test_dop_without_clock_ring_of_satellites(n, el_deg):
    # n satellites evenly spread in azimuth at one elevation: G^T G = diag(n c^2/2, n c^2/2,
    # n s^2), so HDOP^2 = 4 / (n c^2) and VDOP^2 = 1 / (n s^2).
    el = np.radians(el_deg)
    d = dop(np.linspace(0, TWO_PI, n, endpoint=False) + 0.3, np.full(n, el), clock=False)
    np.testing.assert_allclose(d.hdop**2, 4 / (n * np.cos(el) ** 2), rtol=1e-12)
    np.testing.assert_allclose(d.vdop**2, 1 / (n * np.sin(el) ** 2), rtol=1e-12)
    assert d.tdop == 0.0 and d.gdop == d.pdop


geometry = st.integers(4, 12).flatmap(
    lambda n: st.tuples(
        st.lists(st.floats(0.0, TWO_PI), min_size=n, max_size=n),
        st.lists(st.floats(np.radians(5.0), np.radians(90.0)), min_size=n, max_size=n),
    )
)


@settings(max_examples=80, deadline=None)
@given(geometry, st.floats(-np.pi, np.pi))
def test_dop_identities_dense_inverse_and_azimuth_invariance(azel, shift):
    az, el = (np.array(v) for v in azel)
    g = np.column_stack([-np.cos(el) * np.sin(az), -np.cos(el) * np.cos(az), -np.sin(el),
                         np.ones_like(az)])  # fmt: skip
    s = np.linalg.svd(g, compute_uv=False)
    if s[-1] * 1e6 <= s[0]:
        with pytest.raises(NotLocalizableError):
            dop(az, el)
        return
    d = dop(az, el)
    q = np.diag(np.linalg.inv(g.T @ g))  # dense route, fine for a test
    # both routes lose about cond(G)^2 * eps in relative accuracy
    rtol = 1e-12 * (s[0] / s[-1]) ** 2
    np.testing.assert_allclose([d.hdop**2, d.vdop**2, d.tdop**2], [q[0] + q[1], q[2], q[3]],
                               rtol=rtol)  # fmt: skip
    np.testing.assert_allclose(d.hdop**2 + d.vdop**2, d.pdop**2, rtol=1e-12)
    np.testing.assert_allclose(d.pdop**2 + d.tdop**2, d.gdop**2, rtol=1e-12)
    r = dop(np.mod(az + shift, TWO_PI), el)
    np.testing.assert_allclose([r.gdop, r.pdop, r.hdop, r.vdop, r.tdop],
                               [d.gdop, d.pdop, d.hdop, d.vdop, d.tdop], rtol=rtol)  # fmt: skip


def test_dop_batches():
    az = np.radians([[0.0, 0.0, 120.0, 240.0], [10.0, 100.0, 190.0, 280.0]])
    el = np.radians([[90.0, 0.0, 0.0, 0.0], [20.0, 40.0, 60.0, 80.0]])
    d = dop(az, el)
    assert d.gdop.shape == (2,)
    assert d.gdop[0] == pytest.approx(np.sqrt(3.0), rel=1e-13)
    assert d.gdop[1] == pytest.approx(dop(az[1], el[1]).gdop, rel=1e-13)


def test_dop_undefined_raises():
    with pytest.raises(NotLocalizableError, match="at least 4 satellites with a clock"):
        dop(np.zeros(3), np.ones(3))
    with pytest.raises(NotLocalizableError, match="at least 3 satellites, got 2"):
        dop(np.zeros(2), np.ones(2), clock=False)
    # all satellites at one elevation: the up and clock columns are proportional
    ring = np.radians([0.0, 90.0, 180.0, 270.0, 45.0])
    with pytest.raises(NotLocalizableError, match="singular satellite geometry"):
        dop(ring, np.full(5, 0.5))
    with pytest.raises(NotLocalizableError, match=r"geometry \(1,\)"):
        dop(np.stack([ring[:4] + 0.1, ring[:4]]), np.array([[0.1, 0.5, 0.9, 1.3], [0.5] * 4]))
    with pytest.raises(InvalidParameterError, match="same shape"):
        dop(np.zeros(4), np.zeros(5))


# ------------------------------------------------------------------ visibility statistics


def monte_carlo_count(alm, week, tows, draws, rng):
    """Mean number of satellites seen per vehicle per step, masks U[55, 85] deg per draw."""
    masks = rng.uniform(55.0, 85.0, (draws, len(tows), 1))
    counts = visible(alm, week, tows, 0.0, 0.0, masks).sum(axis=-1)
    return counts.mean(), counts.std(ddof=1) / np.sqrt(counts.size)


def visibility_cases():
    cases = [("nominal", gps_nominal(), GPS_NOMINAL_WEEK)]
    if ALMANACS.is_dir():
        real = read_yuma(ALMANACS / "gps_yuma_2020-01-01.alm", week_rollover=2)
        cases.append(("2020-01-01", real, 2086))
        cases.append(("week 1011", read_yuma(ALMANACS / "gps_yuma_week1011.alm"), 1011))
    return cases


# Mean number of visible satellites per vehicle per 100 ms step around TOW 568800 s with a
# U[55, 85] deg mask (the paper says about 0.5). Pinned as regression values; the Monte Carlo
# test below checks the closed form independently.
MEASURED = {"nominal": 0.0275, "2020-01-01": 0.662, "week 1011": 0.940}


@pytest.mark.parametrize(("label", "alm", "week"), visibility_cases())
def test_visibility_statistic_matches_monte_carlo(label, alm, week):
    tows = PAPER_TOW + 0.1 * np.arange(-50, 50)  # 10 s of 100 ms steps around the epoch
    _, el = azimuth_elevation(alm.healthy(), week, tows, 0.0, 0.0)
    expected = mean_visible_count(el, (55.0, 85.0)).mean()
    mean, se = monte_carlo_count(alm, week, tows, 400, np.random.default_rng(11))
    assert abs(mean - expected) < 4 * se + 1e-12  # 4 standard errors: false alarm 6e-5
    assert expected == pytest.approx(MEASURED[label], abs=1e-3)


def test_visibility_over_a_day_is_near_the_paper_value():
    """Averaged over a day the nominal constellation gives about 0.44 visible per step."""
    tows = np.arange(0.0, 86400.0, 120.0) + 5 * 86400.0
    _, el = azimuth_elevation(gps_nominal(), 703, tows, 0.0, 0.0)
    daily = mean_visible_count(el, (55.0, 85.0))
    assert 0.35 < daily.mean() < 0.55 and daily.max() > 1.0 and daily.min() == 0.0


def test_mean_visible_count_closed_form_and_errors():
    el = np.radians([[54.0, 55.0, 70.0, 85.0, 89.0], [np.nan, 60.0, 10.0, 10.0, 10.0]])
    np.testing.assert_allclose(mean_visible_count(el, (55.0, 85.0)), [0 + 0 + 0.5 + 1 + 1, 1 / 6])
    with pytest.raises(InvalidParameterError, match="low < high"):
        mean_visible_count(el, (85.0, 55.0))


# -------------------------------------------------------------------------------- figure


def load_figure_module():
    from crlb.paper.figures import fig_skyplot

    return fig_skyplot


@pytest.mark.parametrize("galileo", [False, True])
def test_skyplot_quick_writes_png_and_pdf(tmp_path, galileo):
    paths = load_figure_module().main(tmp_path, quick=True, galileo=galileo)
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert all(p.is_file() and p.stat().st_size > 1000 for p in paths)
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert paths[1].read_bytes()[:5] == b"%PDF-"
