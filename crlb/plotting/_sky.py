"""The sky plot (the paper's Fig. 6): satellites by azimuth and elevation seen from a receiver.

:func:`plot_sky` draws a constellation of :mod:`crlb.gnss` (and optionally the
nominal Galileo one) on a polar plot with rings every 10 deg of elevation, the
horizon outermost, and the paper's per-vehicle mask range shaded. It returns a
:class:`matplotlib.figure.Figure` (no pyplot, no backend chosen); ``crlb
skyplot`` and :mod:`crlb.paper.figures.fig_skyplot` save it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from crlb.gnss import PAPER_TOW, PAPER_WEEK, azimuth_elevation, galileo_nominal, gps_nominal

from ._save import _finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from crlb.gnss import Almanac

__all__ = ["MASK_RANGE_DEG", "plot_sky"]

#: The paper's per-vehicle elevation mask range [deg], shaded on the sky plot.
MASK_RANGE_DEG = (55.0, 85.0)


def _constellation(ax: Any, almanac: Almanac, week: int, tow: float, lat: float, lon: float,
                   *, color: str, marker: str, tracks: bool) -> int:  # fmt: skip
    """Draw the healthy satellites above the horizon (and their +-2 h tracks); their number."""
    az, el = azimuth_elevation(almanac, week, tow, lat, lon)
    up = (el > 0) & (almanac.health == 0)
    if tracks:
        times = tow + np.arange(-120.0, 121.0, 2.0) * 60.0
        taz, tel = azimuth_elevation(almanac, week, times, lat, lon)
        for k in np.flatnonzero(up):
            r = np.where(tel[:, k] > 0, 90.0 - np.degrees(tel[:, k]), np.nan)
            ax.plot(taz[:, k], r, color=color, lw=0.6, alpha=0.5)
    ax.scatter(az[up], 90.0 - np.degrees(el[up]), s=40, color=color, marker=marker,
               label=f"{almanac.name} ({int(up.sum())} above horizon)", zorder=3)  # fmt: skip
    for k in np.flatnonzero(up):
        ax.annotate(almanac.labels[k], (az[k], 90.0 - np.degrees(el[k])),
                    textcoords="offset points", xytext=(5, 4), fontsize=7, color=color)  # fmt: skip
    return int(up.sum())


def plot_sky(
    almanac: Almanac | None = None,
    path: str | Path | None = None,
    *,
    week: int | None = None,
    tow: float = PAPER_TOW,
    galileo: bool = False,
    lat: float = 0.0,
    lon: float = 0.0,
    tracks: bool = True,
    figsize: tuple[float, float] = (6.5, 7.0),
) -> Figure:
    """The sky seen from (``lat``, ``lon``) at GPS time (``week``, ``tow``) for a 0 deg mask.

    Parameters
    ----------
    almanac : Almanac, optional
        Constellation to draw; the nominal GPS constellation
        (:func:`crlb.gnss.gps_nominal`) by default.
    path : str or Path, optional
        Also write the figure there (format from the suffix, see
        :func:`crlb.plotting.save_figure`).
    week : int, optional
        GPS week (same convention as ``almanac.week``); by default
        :data:`crlb.gnss.PAPER_WEEK` (1654) for the nominal constellation,
        else the almanac's first week.
    tow : float
        GPS time of week [s]; the paper's 568800 s by default.
    galileo : bool
        Overlay the nominal Galileo constellation at the same instant (needs a
        full GPS week number).
    lat, lon : float
        Receiver latitude and longitude [deg].
    tracks : bool
        Draw each satellite's track over +-2 h.
    figsize : (float, float)
        Figure size [inch].

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_sky(tracks=False)
    >>> fig.axes[0].name
    'polar'
    """
    from matplotlib.figure import Figure

    if almanac is None:
        week = PAPER_WEEK if week is None else week
        almanac = gps_nominal(week=week)
    elif week is None:
        week = int(almanac.week[0])
    fig = Figure(figsize=figsize)
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    band = np.linspace(0.0, 2.0 * np.pi, 181)
    lo, hi = MASK_RANGE_DEG
    ax.fill_between(band, 90.0 - hi, 90.0 - lo, color="0.9", zorder=0,
                    label=f"paper's mask range {lo:g}-{hi:g} deg")  # fmt: skip
    _constellation(ax, almanac, week, tow, lat, lon, color="tab:blue", marker="o", tracks=tracks)
    if galileo:
        gal = galileo_nominal(week=week, toa=tow % 604800.0)
        _constellation(ax, gal, week, tow, lat, lon, color="tab:red", marker="^", tracks=tracks)
    ax.set_rlim(0.0, 90.0)
    ax.set_rticks(np.arange(0.0, 91.0, 10.0))
    ax.set_yticklabels([f"{90 - r:d}°" for r in range(0, 91, 10)], fontsize=7)
    ax.set_xticks(np.radians(np.arange(0, 360, 45)))
    ax.set_xticklabels(["N", "NE", "E", "SE", "S", "SW", "W", "NW"])
    ax.set_title(
        f"Sky at {lat:g}° N {lon:g}° E, GPS week {week}, TOW {tow:g} s (mask 0°)", fontsize=9
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), fontsize=7, frameon=False)
    fig.tight_layout()
    return _finish(fig, path)
