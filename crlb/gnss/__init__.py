"""Satellites as range anchors: almanacs, orbits, look angles, visibility and DOP.

The paper's Section VI uses GPS satellites as anchors, "from their almanac
corresponding to the GPS time of week 568800 s (Saturday 14:00), viewed from
0 deg latitude, 0 deg longitude", each vehicle seeing the satellites above an
elevation mask drawn uniformly in [55, 85] deg. This package supplies every
step of that chain without any download, one module per step:

======================  ====================================================
``_time``               GPS week and time of week, leap seconds, sidereal
                        angle: :func:`gps_time`, :func:`greenwich_sidereal_angle`
``_almanac``            :class:`Almanac` and YUMA files: :func:`read_yuma`,
                        :func:`format_yuma`, :func:`write_yuma`
``_constellations``     :func:`gps_nominal` (the 24-slot GPS reference
                        constellation of the SPS Performance Standard),
                        :func:`galileo_nominal` (Galileo Walker 56 deg:
                        24/3/1), the paper's epoch :data:`PAPER_TOW`
``_orbits``             IS-GPS-200 almanac algorithm: :func:`positions`,
                        :func:`eccentric_anomaly`
``_geodesy``            WGS 84: :func:`geodetic_to_ecef`,
                        :func:`ecef_to_enu`, :func:`enu_to_az_el`
``_visibility``         :func:`enu_positions`, :func:`azimuth_elevation`,
                        :func:`visible`, :func:`mean_visible_count`
``_dop``                :class:`DOP` and :func:`dop`
======================  ====================================================

Units: lengths in metres, times in seconds (GPS week and time of week),
latitude/longitude and masks in degrees (the user-facing convention of
geodesy), azimuth/elevation returned in radians (ready for trigonometry).
Azimuth is clockwise from north, in [0, 2 pi).

Examples
--------
>>> gps = gps_nominal()
>>> gps.name, len(gps), int(gps.week[0])
('GPS nominal 24-slot', 24, 703)
>>> az, el = azimuth_elevation(gps, GPS_NOMINAL_WEEK, PAPER_TOW, 0.0, 0.0)
>>> int((el > 0).sum())  # satellites above the horizon of 0 N 0 E
9
>>> round(float(mean_visible_count(el, (55.0, 85.0))), 3)  # per vehicle per step
0.027
"""

from crlb.errors import AlmanacFormatError

from ._almanac import Almanac, format_yuma, read_yuma, write_yuma
from ._constellations import (
    GPS_NOMINAL_WEEK,
    PAPER_TOW,
    PAPER_WEEK,
    WGS84_J2,
    galileo_nominal,
    gps_nominal,
)
from ._dop import DOP, dop
from ._geodesy import WGS84_A, WGS84_F, ecef_to_enu, enu_to_az_el, geodetic_to_ecef
from ._orbits import MU, OMEGA_E, eccentric_anomaly, positions
from ._time import SECONDS_PER_WEEK, gps_time, greenwich_sidereal_angle
from ._visibility import azimuth_elevation, enu_positions, mean_visible_count, visible

__all__ = [
    "DOP",
    "GPS_NOMINAL_WEEK",
    "MU",
    "OMEGA_E",
    "PAPER_TOW",
    "PAPER_WEEK",
    "SECONDS_PER_WEEK",
    "WGS84_A",
    "WGS84_F",
    "WGS84_J2",
    "Almanac",
    "AlmanacFormatError",
    "azimuth_elevation",
    "dop",
    "eccentric_anomaly",
    "ecef_to_enu",
    "enu_positions",
    "enu_to_az_el",
    "format_yuma",
    "galileo_nominal",
    "geodetic_to_ecef",
    "gps_nominal",
    "gps_time",
    "greenwich_sidereal_angle",
    "mean_visible_count",
    "positions",
    "read_yuma",
    "visible",
    "write_yuma",
]
