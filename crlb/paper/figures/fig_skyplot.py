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

from crlb.gnss import PAPER_TOW, Almanac, read_yuma
from crlb.plotting import plot_sky

from ._common import figure_main, save_figure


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
    """Draw the sky plot (:func:`crlb.plotting.plot_sky`) and write it as PNG and PDF.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        Small, fast version (no tracks, low resolution).
    almanac : Almanac, optional
        Constellation to plot; the nominal GPS constellation by default.
    week : int, optional
        GPS week (same convention as ``almanac.week``); by default
        :data:`crlb.gnss.PAPER_WEEK` (1654) for the nominal constellation, else
        the almanac's first week.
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
    fig = plot_sky(
        almanac, week=week, tow=tow, galileo=galileo, lat=lat, lon=lon, tracks=not quick,
        figsize=(4.5, 4.8) if quick else (6.5, 7.0),
    )  # fmt: skip
    return save_figure(fig, out_dir, "fig6_skyplot", draft=quick)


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
