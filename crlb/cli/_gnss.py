"""Satellites on the command line: ``sky`` (look angles, DOP, visibility) and ``skyplot``.

Both take the receiver and almanac flags of :func:`_add_sky_flags`; the
library (:mod:`crlb.gnss`, and the Fig. 6 script for ``skyplot``) is imported
inside each ``run_*``.
"""

from __future__ import annotations

import argparse

import numpy as np

from ._common import emit

__all__ = ["add_sky", "add_skyplot", "run_sky", "run_skyplot"]


def _add_sky_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--almanac", metavar="FILE", help="YUMA almanac (default: nominal 24-slot GPS)")
    p.add_argument(
        "--week-rollover",
        type=int,
        metavar="N",
        help="add N x 1024 to the almanac's printed (modulo 1024) weeks",
    )
    p.add_argument(
        "--week", type=int, help="GPS week (default: the almanac's; 1654 for the nominal GPS)"
    )
    p.add_argument(
        "--tow", type=float, default=568800.0, help="GPS time of week [s] (paper: 568800)"
    )
    p.add_argument(
        "--lat", type=float, default=0.0, help="receiver latitude [deg], in [-90, 90] (default 0)"
    )
    p.add_argument(
        "--lon",
        type=float,
        default=0.0,
        help="receiver longitude [deg], in [-180, 360) (default 0)",
    )


def _check_receiver(args: argparse.Namespace) -> None:
    """Refuse an impossible receiver or time before any work (the library checks them too)."""
    from crlb._lib.validate import degrees, real
    from crlb.errors import InvalidParameterError

    degrees("--lat", args.lat, -90.0, 90.0)
    degrees("--lon", args.lon, -180.0, 360.0, high_open=True)
    real("--tow", args.tow, unit="s")
    if args.week is not None and not 0 <= args.week <= 65535:
        raise InvalidParameterError(
            f"--week must be a GPS week in [0, 65535], got {args.week}", param="--week"
        )
    if getattr(args, "mask_range", None) is not None:
        from crlb._lib.validate import mask_range

        mask_range("--mask-range", args.mask_range)


def _almanac_and_week(args: argparse.Namespace):
    from crlb.gnss import PAPER_WEEK, gps_nominal, read_yuma

    _check_receiver(args)
    if args.almanac:
        alm = read_yuma(args.almanac, week_rollover=args.week_rollover)
        week = args.week if args.week is not None else int(alm.week[0])
    else:
        week = args.week if args.week is not None else PAPER_WEEK
        alm = gps_nominal(week=week)
    return alm, week


def add_sky(p: argparse.ArgumentParser) -> None:
    _add_sky_flags(p)
    p.add_argument(
        "--mask-range",
        type=float,
        nargs=2,
        default=[55.0, 85.0],
        metavar=("LO", "HI"),
        help="elevation mask drawn uniformly in [LO, HI] deg, -90 <= LO <= HI <= 90 "
        "(paper: 55 85; LO = HI: a fixed mask)",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run_sky(args: argparse.Namespace) -> None:
    from crlb.gnss import azimuth_elevation, dop, mean_visible_count

    alm, week = _almanac_and_week(args)
    az, el = azimuth_elevation(alm, week, args.tow, args.lat, args.lon)
    up = (el > 0) & (alm.health == 0)
    rows = [
        {"prn": int(p), "azimuth_deg": float(np.degrees(a)), "elevation_deg": float(np.degrees(e))}
        for p, a, e, u in zip(alm.prn, az, el, up)
        if u
    ]
    d = dop(az[up], el[up])
    mean_vis = float(
        mean_visible_count(np.where(alm.health == 0, el, np.nan), tuple(args.mask_range))
    )
    dops = {k: float(getattr(d, k)) for k in ("gdop", "pdop", "hdop", "vdop", "tdop")}
    lines = [f"{alm.name}, GPS week {week}, TOW {args.tow:g} s, from {args.lat:g} N {args.lon:g} E"]
    lines.append(f"{'PRN':>4} {'az [deg]':>9} {'el [deg]':>9}")
    lines += [f"{r['prn']:4d} {r['azimuth_deg']:9.2f} {r['elevation_deg']:9.2f}" for r in rows]
    lines.append(", ".join(f"{k.upper()} {v:.3f}" for k, v in dops.items()))
    lo, hi = args.mask_range
    lines.append(
        f"mean satellites seen per vehicle, mask uniform in [{lo:g}, {hi:g}] deg: {mean_vis:.3f}"
    )
    payload = {
        "almanac": alm.name,
        "week": week,
        "tow": args.tow,
        "visible": rows,
        "dop": dops,
        "mean_visible_with_mask": mean_vis,
    }
    emit(args, payload, "\n".join(lines))


def add_skyplot(p: argparse.ArgumentParser) -> None:
    p.add_argument("out_dir", help="output directory")
    _add_sky_flags(p)
    p.add_argument(
        "--galileo", action="store_true", help="overlay the nominal Galileo constellation"
    )
    p.add_argument("--quick", action="store_true", help="fast, low-resolution version")


def run_skyplot(args: argparse.Namespace) -> None:
    from crlb._lib.outputs import output_directory
    from crlb.paper.figures.fig_skyplot import main as skyplot

    output_directory(args.out_dir, param="OUT_DIR")
    alm, week = _almanac_and_week(args)
    paths = skyplot(
        args.out_dir,
        quick=args.quick,
        almanac=alm,
        week=week,
        tow=args.tow,
        galileo=args.galileo,
        lat=args.lat,
        lon=args.lon,
    )
    print("\n".join(str(p) for p in paths))
