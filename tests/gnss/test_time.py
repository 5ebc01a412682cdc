"""Tests of crlb.gnss._time: GPS time, leap seconds, the Greenwich sidereal angle."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest

from crlb.gnss import (
    GPS_NOMINAL_WEEK,
    gps_nominal,
    gps_time,
    greenwich_sidereal_angle,
)
from crlb.gnss._time import SECONDS_PER_WEEK, gps_to_utc, utc_to_gps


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


@pytest.mark.parametrize(
    ("when", "leap"),
    [
        (dt.datetime(1980, 1, 6), 0),
        (dt.datetime(1981, 6, 30, 23, 59, 59), 0),
        (dt.datetime(1981, 7, 1), 1),
        (dt.datetime(1993, 7, 1), 9),  # the SPS Table 3-1 epoch
        (dt.datetime(2010, 3, 21), 15),  # the Galileo reference epoch
        (dt.datetime(2016, 12, 31, 23, 59, 59), 17),
        (dt.datetime(2017, 1, 1), 18),
        (dt.datetime(2030, 1, 1), 18),
    ],
)
def test_gps_minus_utc_follows_the_leap_second_table(when: dt.datetime, leap: int) -> None:
    """GPS - UTC from IERS Bulletin C: the offset steps by 1 s at each listed date."""
    utc = (when - dt.datetime(1980, 1, 6)).total_seconds()
    t = utc_to_gps(when)
    assert t - utc == leap
    assert float(gps_to_utc(t)) == utc  # the inverse, exact in whole seconds


def test_gps_time_of_week_and_week_broadcast() -> None:
    t = gps_time(np.array([[703], [704]]), np.array([0.0, 1.5]))
    assert t.shape == (2, 2)
    assert t[1, 1] - t[0, 0] == SECONDS_PER_WEEK + 1.5
