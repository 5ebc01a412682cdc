"""Tests of crlb.gnss._dop: dilution of precision."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from crlb.errors import InvalidParameterError, NotLocalizableError
from crlb.gnss import DOP, dop

from ._support import (
    TWO_PI,
)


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


def test_dop_is_a_result_object_with_read_only_arrays() -> None:
    az = np.radians([[0.0, 0.0, 120.0, 240.0], [10.0, 100.0, 190.0, 280.0]])
    el = np.radians([[90.0, 0.0, 0.0, 0.0], [20.0, 40.0, 60.0, 80.0]])
    d = dop(az, el)
    assert isinstance(d, DOP) and d == d and d != dop(az, el)  # identity equality
    assert isinstance(hash(d), int)
    with pytest.raises(ValueError, match="read-only"):
        d.hdop[0] = 0.0
    with pytest.raises(AttributeError):
        d.hdop = np.zeros(2)  # type: ignore[misc]
