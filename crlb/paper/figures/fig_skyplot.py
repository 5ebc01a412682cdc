"""Fig. 6 of the paper: the sky seen from 0 deg latitude, 0 deg longitude at GPS TOW 568800 s.

Claim reproduced: the paper's Fig. 6 shows "satellite positions at different
elevation angles viewed from 0 deg Lat and 0 deg Lon at GPS time 568800s
(saturday 2pm)" for a 0 deg mask, with rings every 10 deg of elevation and the
outermost ring at the horizon.

The paper does not say which week. By default this script uses the embedded
nominal GPS constellation (:func:`crlb.gnss.gps_nominal`) in GPS week
:data:`crlb.gnss.PAPER_WEEK` (1654, September 2011), the week the road
scenario uses: there a vehicle sees 0.48 satellites per step under the paper's
mask, its "one satellite over every two time instants" (in the constellation's
own epoch week 703 it would see 0.027). Any other almanac and week can be
passed. The shaded band marks the paper's per-vehicle mask range
[55, 85] deg; in the full version, lines show each satellite's track over
+-2 h.

Run ``python figures/fig_skyplot.py OUT_DIR [--quick] [--galileo]``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from crlb.gnss import (
    PAPER_TOW,
    PAPER_WEEK,
    Almanac,
    azimuth_elevation,
    galileo_nominal,
    gps_nominal,
    read_yuma,
)

from ._common import figure_main, save_figure

MASK_RANGE_DEG = (55.0, 85.0)


def _plot_constellation(ax, almanac, week, tow, lat, lon, *, color, marker, tracks):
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


def main(
    out_dir: str | Path,
    quick: bool = False,
    almanac: Almanac | None = None,
    *,
    week: int | None = None,
    tow: float = PAPER_TOW,
    galileo: bool = False,
    lat: float = 0.0,
    lon: float = 0.0,
) -> list[Path]:
    """Draw the sky plot and write it as PNG and PDF.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        Small, fast version (no tracks, low resolution).
    almanac : Almanac, optional
        Constellation to plot; the nominal GPS constellation by default.
    week : int, optional
        GPS week (same convention as ``almanac.week``); by default PAPER_WEEK (1654) for
        the nominal constellation, else the almanac's first week.
    tow : float
        GPS time of week [s]; the paper's 568800 s by default.
    galileo : bool
        Overlay the nominal Galileo constellation at the same instant (needs a
        full GPS week number).
    lat, lon : float
        Receiver latitude and longitude [deg].

    Returns
    -------
    list of Path
        The PNG and PDF files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if almanac is None:
        week = PAPER_WEEK if week is None else week
        almanac = gps_nominal(week=week)
    elif week is None:
        week = int(almanac.week[0])
    fig = plt.figure(figsize=(4.5, 4.8) if quick else (6.5, 7.0))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    band = np.linspace(0.0, 2.0 * np.pi, 181)
    ax.fill_between(band, 90.0 - MASK_RANGE_DEG[1], 90.0 - MASK_RANGE_DEG[0], color="0.9",
                    zorder=0, label="paper's mask range 55-85 deg")  # fmt: skip
    tracks = not quick
    _plot_constellation(ax, almanac, week, tow, lat, lon, color="tab:blue", marker="o",
                        tracks=tracks)  # fmt: skip
    if galileo:
        gal = galileo_nominal(week=week, toa=tow % 604800.0)
        _plot_constellation(ax, gal, week, tow, lat, lon, color="tab:red", marker="^",
                            tracks=tracks)  # fmt: skip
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
    return save_figure(fig, out, "fig6_skyplot", draft=quick)


def _options(parser):
    """The sky plot's own command-line options, for :func:`figures._common.figure_main`."""
    parser.add_argument("--galileo", action="store_true", help="overlay nominal Galileo")
    parser.add_argument("--almanac", type=Path, help="YUMA file instead of nominal GPS")
    parser.add_argument("--week-rollover", type=int, default=None)
    parser.add_argument("--week", type=int, default=None)
    parser.add_argument("--tow", type=float, default=PAPER_TOW)

    def keywords(args):
        alm = read_yuma(args.almanac, week_rollover=args.week_rollover) if args.almanac else None
        return {"almanac": alm, "week": args.week, "tow": args.tow, "galileo": args.galileo}

    return keywords


if __name__ == "__main__":
    figure_main(main, options=_options)
