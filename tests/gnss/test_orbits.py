"""Tests of crlb.gnss._orbits: Kepler's equation and IS-GPS-200 satellite positions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from crlb.errors import InvalidParameterError
from crlb.gnss import (
    MU,
    OMEGA_E,
    eccentric_anomaly,
    gps_nominal,
    gps_time,
    positions,
    read_yuma,
)

from ._support import (
    ALMANACS,
    needs_files,
    synthetic,
    to_inertial,
)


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
