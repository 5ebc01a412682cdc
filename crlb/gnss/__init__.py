"""Satellites as anchors: almanacs, orbits, look angles, visibility and DOP.

Embedded nominal GPS and Galileo constellations (:func:`gps_nominal`,
:func:`galileo_nominal`), YUMA almanac files (:func:`read_yuma`,
:func:`write_yuma`), satellite positions by the IS-GPS-200 almanac algorithm
(:func:`positions`), azimuth/elevation and visibility from a receiver, and the
dilution of precision (:func:`dop`). Nothing is downloaded.
"""

from ._almanac import (
    SECONDS_PER_WEEK,
    Almanac,
    AlmanacFormatError,
    format_yuma,
    read_yuma,
    write_yuma,
)
from ._orbits import (
    DOP,
    GPS_NOMINAL_WEEK,
    MU,
    OMEGA_E,
    PAPER_TOW,
    PAPER_WEEK,
    WGS84_A,
    WGS84_F,
    WGS84_J2,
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
