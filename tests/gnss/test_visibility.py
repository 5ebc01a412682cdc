"""Tests of crlb.gnss._visibility: satellites as local anchors, look angles, visibility."""

from __future__ import annotations

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.gnss import (
    GPS_NOMINAL_WEEK,
    PAPER_TOW,
    Almanac,
    azimuth_elevation,
    enu_positions,
    enu_to_az_el,
    gps_nominal,
    mean_visible_count,
    read_yuma,
    visible,
)

from ._support import (
    ALMANACS,
)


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
    with pytest.raises(InvalidParameterError, match="low <= high"):
        mean_visible_count(el, (85.0, 55.0))


@pytest.mark.parametrize(
    "mask_range, pattern",
    [
        ((-100.0, 200.0), r"mask_range_deg must be in \[-90, 90\] \[deg\]"),
        ((85.0, 55.0), "mask_range_deg must satisfy low <= high"),
        ((np.nan, 55.0), "mask_range_deg must be finite"),
        ((55.0,), r"mask_range_deg must be two angles \(low, high\)"),
        ("55,85", r"mask_range_deg must be two angles"),
    ],
)
def test_impossible_mask_ranges_are_refused(mask_range, pattern):
    with pytest.raises(InvalidParameterError, match=pattern):
        mean_visible_count(np.radians([60.0]), mask_range)


def test_a_fixed_mask_counts_the_satellites_above_it():
    el = np.radians([[54.0, 55.0, 70.0, 85.0, 89.0], [np.nan, 60.0, 10.0, 10.0, 10.0]])
    np.testing.assert_array_equal(mean_visible_count(el, (55.0, 55.0)), [3.0, 1.0])
    # the limit of narrowing ranges: [55, 55 + d] -> the count above 55 (55.0 itself not seen)
    np.testing.assert_allclose(mean_visible_count(el, (55.0, 55.0 + 1e-9)), [3.0, 1.0])


def test_masks_beyond_the_zenith_are_refused():
    gps = gps_nominal()
    for mask in (91.0, -90.5, [[0.0], [100.0]]):
        with pytest.raises(InvalidParameterError, match=r"mask_deg must be in \[-90, 90\]"):
            visible(gps, 703, PAPER_TOW, 0.0, 0.0, mask)


def test_receivers_and_times_out_of_range_are_refused():
    gps = gps_nominal()
    with pytest.raises(InvalidParameterError, match=r"lat must be in \[-90, 90\]"):
        azimuth_elevation(gps, 703, PAPER_TOW, 100.0, 0.0)
    with pytest.raises(InvalidParameterError, match="more than 513 weeks from the almanac"):
        azimuth_elevation(gps, 703, 1e300, 0.0, 0.0)
    with pytest.raises(InvalidParameterError, match="tow must be a real number"):
        azimuth_elevation(gps, 703, "568800", 0.0, 0.0)
