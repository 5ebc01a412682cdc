"""The ``crlb`` command line: a thin layer that parses arguments and calls the library.

Every command that prints results accepts ``--json`` for machine-readable
output on stdout. Errors in the input print one line on stderr and exit with
status 1 (2 for usage errors, as argparse does).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

import numpy as np

from crlb import __version__
from crlb._lib.jsonio import json_ready
from crlb.errors import CrlbError

__all__ = ["main"]

_COMMANDS: dict[str, Callable[[argparse.ArgumentParser], None]] = {}


def command(name: str, help: str):
    """Register ``add_<name>(parser)``; the parser's ``func`` default runs it."""

    def register(add: Callable[[argparse.ArgumentParser], None]):
        _COMMANDS[name] = (add, help)
        return add

    return register


def _add_noise_flags(p: argparse.ArgumentParser, *, alpha_many: bool = False) -> None:
    g = p.add_argument_group("noise model (LOS Gaussian / NLOS ex-Gaussian mixture)")
    g.add_argument(
        "--alpha",
        type=float,
        nargs="+" if alpha_many else None,
        default=[0.5] if alpha_many else 0.5,
        help="fraction of LOS measurements, in [0, 1] (default 0.5)",
    )
    g.add_argument("--sigma", type=float, default=1.0, help="LOS noise std [m] (default 1)")
    g.add_argument(
        "--tau",
        type=float,
        default=5.0,
        help="mean NLOS excess delay of the ex-Gaussian [m] (default 5)",
    )
    g.add_argument(
        "--nlos",
        choices=["exgaussian", "gaussian"],
        default="exgaussian",
        help="NLOS density: ex-Gaussian (paper), or a Gaussian of equal mean and variance",
    )


def _components(args: argparse.Namespace):
    """LOS and NLOS models from the flags (the Gaussian NLOS matches the ex-Gaussian's moments)."""
    from crlb.noise import ExGaussian, Gaussian

    los = Gaussian(args.sigma)
    nlos = ExGaussian(args.sigma, tau=args.tau)
    if args.nlos == "gaussian":
        nlos = Gaussian(float(np.sqrt(nlos.var)), loc=nlos.mean)
    return los, nlos


def _mixture(alpha: float, args: argparse.Namespace):
    from crlb.noise import los_nlos

    return los_nlos(alpha, *_components(args))


def _emit(args: argparse.Namespace, payload: dict, text: str) -> None:
    if getattr(args, "json", False):
        json.dump(payload, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")


@command("g", "Fisher information g(p) of a LOS/NLOS noise mixture (Theorem 1)")
def add_g(p: argparse.ArgumentParser) -> None:
    _add_noise_flags(p, alpha_many=True)
    p.add_argument("--derivative", action="store_true", help="also print dg/dalpha (Fig. 5(b))")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_g)


def run_g(args: argparse.Namespace) -> None:
    from crlb.information import los_nlos_information

    los, nlos = _components(args)
    g, dg = los_nlos_information(np.asarray(args.alpha, dtype=float), los, nlos, derivative=True)
    rows = []
    for a, gi, di in zip(args.alpha, g.tolist(), dg.tolist()):
        approx = args.sigma**2 / a if a > 0 else float("inf")
        row = {"alpha": a, "g": gi, "inv_g": 1.0 / gi, "sigma2_over_alpha": approx}
        if args.derivative:
            row["dg_dalpha"] = di
        rows.append(row)
    lines = [
        f"LOS N(0, {args.sigma:g}^2), NLOS {args.nlos} "
        f"(sigma={args.sigma:g}, tau={args.tau:g}) [m]",
        f"{'alpha':>7} {'g [1/m^2]':>12} {'1/g [m^2]':>12} {'sigma^2/alpha':>14}"
        + (f" {'dg/dalpha':>12}" if args.derivative else ""),
    ]
    lines += [
        f"{r['alpha']:7.3f} {r['g']:12.6g} {r['inv_g']:12.6g} {r['sigma2_over_alpha']:14.6g}"
        + (f" {r['dg_dalpha']:12.6g}" if args.derivative else "")
        for r in rows
    ]
    _emit(
        args,
        {"los_sigma": args.sigma, "nlos": args.nlos, "tau": args.tau, "rows": json_ready(rows)},
        "\n".join(lines),
    )


@command("bound", "per-agent CRLB of a network given as networkx node-link JSON")
def add_bound(p: argparse.ArgumentParser) -> None:
    p.add_argument("network", help="node-link JSON file (networkx.node_link_data)")
    _add_noise_flags(p)
    p.add_argument(
        "--noise-file",
        metavar="FILE",
        help="TOML/JSON file mapping link_class -> noise model (overrides the flags)",
    )
    p.add_argument(
        "--allow-singular",
        action="store_true",
        help="report inf for agents that cannot be localized instead of failing",
    )
    sparse = p.add_mutually_exclusive_group()
    sparse.add_argument(
        "--sparse", dest="sparse", action="store_true", default=None, help="force the sparse path"
    )
    sparse.add_argument("--dense", dest="sparse", action="store_false", help="force the dense path")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_bound)


def run_bound(args: argparse.Namespace) -> None:
    from crlb.bounds import network_bounds
    from crlb.network import read_network
    from crlb.noise import load_noise_file

    G = read_network(args.network)
    noise = load_noise_file(args.noise_file) if args.noise_file else _mixture(args.alpha, args)
    b = network_bounds(G, noise, sparse=args.sparse, allow_singular=args.allow_singular)
    payload = b.to_dict()
    payload["network"] = args.network
    _emit(args, payload, _bounds_text(b))


def _bounds_text(b, limit: int = 50) -> str:
    finite = b.rmse[np.isfinite(b.rmse)]
    lines = [f"{'agent':>12} {'RMSE bound [m]':>15}"]
    for a, r in list(zip(b.agents, b.rmse))[:limit]:
        lines.append(f"{a!s:>12} {r:15.6g}")
    if len(b.agents) > limit:
        lines.append(f"{'...':>12} ({len(b.agents) - limit} more; use --json for all)")
    lines.append(
        f"{len(b.agents)} agents, {int((~b.localizable).sum())} not localizable; "
        f"mean RMSE bound {np.mean(finite) if finite.size else float('nan'):.6g} m, "
        f"max {np.max(finite) if finite.size else float('nan'):.6g} m, "
        f"trace(F^-1) {b.trace:.6g} m^2"
    )
    return "\n".join(lines)


@command("demo", "short demo: g(p) of a LOS/NLOS mixture and the bounds of a random network")
def add_demo(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int, default=2012, help="random seed (default 2012)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_demo)


def run_demo(args: argparse.Namespace) -> None:
    from crlb.bounds import network_bounds
    from crlb.information import los_nlos_information
    from crlb.network import random_network
    from crlb.noise import ExGaussian, Gaussian, los_nlos

    los, nlos = Gaussian(1.0), ExGaussian(1.0, tau=5.0)
    alphas = np.array([0.1, 0.3, 0.5, 0.7, 0.9, 1.0])
    g = los_nlos_information(alphas, los, nlos)
    G = random_network(20, 6, radius=40.0, size=100.0, rng=args.seed)
    b = network_bounds(G, los_nlos(0.5, los, nlos), allow_singular=True)
    text = ["g(p) for alpha N(0, 1) + (1 - alpha) ExGaussian(sigma=1, tau=5) [m]:"]
    text += [
        f"  alpha={a:.1f}  g={x:.4f} 1/m^2  1/g={1 / x:.4f} m^2  sigma^2/alpha={1 / a:.4f}"
        for a, x in zip(alphas, g)
    ]
    text.append("\nPer-agent bounds: 20 agents, 6 anchors, 100 m square, R = 40 m, alpha = 0.5:")
    text.append(_bounds_text(b))
    payload = {
        "g": [{"alpha": float(a), "g": float(x)} for a, x in zip(alphas, g)],
        "bounds": b.to_dict(),
    }
    _emit(args, payload, "\n".join(text))


def _verdict_line(results) -> str:
    failed = sum(not r.passed for r in results)
    errata = sum(r.verdict == "ERRATUM" for r in results)
    return (
        f"{len(results)} checks: {len(results) - failed} passed ({errata} of them report an "
        f"ERRATUM: the paper's statement is wrong as written, see the notes), {failed} failed"
    )


@command("check", "run the paper checks (every theorem against exact computation)")
def add_check(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "names", nargs="*", help="check modules to run (default: all), e.g. check_anchor_law"
    )
    p.add_argument("--quick", action="store_true", help="small sizes (under a minute in all)")
    p.add_argument("--out", metavar="DIR", help="write report.md (and check artifacts) to DIR")
    p.add_argument("--list", action="store_true", help="list the checks and exit")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_check)


def run_check(args: argparse.Namespace) -> int:
    from pathlib import Path

    from crlb.paper._harness import discover, report_markdown, run_checks

    known = discover()
    if args.list:
        _emit(args, {"checks": known}, "\n".join(known))
        return 0
    unknown = [n for n in args.names if n not in known]
    if unknown:
        raise CrlbError(f"unknown check(s) {', '.join(unknown)}; known: {', '.join(known)}")
    out = Path(args.out) if args.out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    results = run_checks(quick=args.quick, names=args.names or None, out=out, quiet=args.json)
    if out:
        (out / "report.md").write_text(report_markdown(results))
    summary = "\n".join(f"{r.verdict:8s} {r.name}" for r in results)
    failed = [r.name for r in results if not r.passed]
    summary += "\n" + _verdict_line(results)
    _emit(args, {"checks": [r.to_dict() for r in results], "failed": failed}, summary)
    return 1 if failed else 0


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
    p.add_argument("--lat", type=float, default=0.0, help="receiver latitude [deg] (default 0)")
    p.add_argument("--lon", type=float, default=0.0, help="receiver longitude [deg] (default 0)")


def _almanac_and_week(args: argparse.Namespace):
    from crlb.gnss import PAPER_WEEK, gps_nominal, read_yuma

    if args.almanac:
        alm = read_yuma(args.almanac, week_rollover=args.week_rollover)
        week = args.week if args.week is not None else int(alm.week[0])
    else:
        week = args.week if args.week is not None else PAPER_WEEK
        alm = gps_nominal(week=week)
    return alm, week


@command("sky", "satellites seen from a receiver: azimuth, elevation, DOP, visibility")
def add_sky(p: argparse.ArgumentParser) -> None:
    _add_sky_flags(p)
    p.add_argument(
        "--mask-range",
        type=float,
        nargs=2,
        default=[55.0, 85.0],
        metavar=("LO", "HI"),
        help="elevation mask drawn uniformly in [LO, HI] deg (paper: 55 85)",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_sky)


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
    _emit(args, payload, "\n".join(lines))


@command("skyplot", "draw the sky plot (the paper's Fig. 6) as PNG and PDF")
def add_skyplot(p: argparse.ArgumentParser) -> None:
    p.add_argument("out_dir", help="output directory")
    _add_sky_flags(p)
    p.add_argument(
        "--galileo", action="store_true", help="overlay the nominal Galileo constellation"
    )
    p.add_argument("--quick", action="store_true", help="fast, low-resolution version")
    p.set_defaults(func=run_skyplot)


def run_skyplot(args: argparse.Namespace) -> None:
    from crlb.paper.figures.fig_skyplot import main as skyplot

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


@command("reproduce", "regenerate the paper's results: every check and figure, with an index")
def add_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="small sizes: a few minutes on 2 cores")
    p.add_argument("--out", metavar="DIR", default="reproduce_out", help="output directory")
    p.add_argument("--figures", nargs="*", metavar="NAME", help="only these figure scripts")
    p.add_argument("--checks", nargs="*", metavar="NAME", help="only these paper checks")
    p.add_argument("--json", action="store_true", help="machine-readable summary")
    p.set_defaults(func=run_reproduce)


def run_reproduce(args: argparse.Namespace) -> int:
    from crlb.paper import reproduce

    log = (lambda *_: None) if args.json else (lambda msg: print(msg, file=sys.stderr))
    rep = reproduce(
        args.out,
        quick=args.quick,
        figures=args.figures,
        checks=args.checks,
        quiet=args.json,
        log=log,
    )
    failed = [c.name for c in rep.checks if not c.passed]
    summary = [f"{c.verdict:8s} {c.name}" for c in rep.checks]
    summary += [f"figure   {n}: {len(p)} file(s)" for n, p in rep.figures.items()]
    summary += [f"FAILED   figure {n}" for n in rep.failures]
    summary.append(_verdict_line(rep.checks))
    summary.append(f"{len(rep.figures)} figures written, {len(rep.failures)} failed")
    summary.append(f"index: {rep.index}")
    payload = {
        "index": str(rep.index),
        "checks": {c.name: c.verdict for c in rep.checks},
        "figures": {n: [str(x) for x in p] for n, p in rep.figures.items()},
        "failed_checks": failed,
        "failed_figures": list(rep.failures),
        "seconds": rep.seconds,
    }
    _emit(args, payload, "\n".join(summary))
    return 0 if rep.ok else 1


@command("derive", "print a symbolic derivation (sympy) of one of the paper's results")
def add_derive(p: argparse.ArgumentParser) -> None:
    p.add_argument("theorem", choices=["separation", "anchor-law", "agent-law", "ins"])
    p.add_argument("--latex", action="store_true", help="LaTeX instead of pretty text")
    p.add_argument("--ascii", action="store_true", help="ASCII pretty printing (no unicode)")
    p.add_argument("--out", metavar="DIR", help="also write THEOREM.txt and THEOREM.tex to DIR")
    p.set_defaults(func=run_derive)


def run_derive(args: argparse.Namespace) -> None:
    from pathlib import Path

    from crlb.symbolic import derive

    d = derive(args.theorem)
    print(d.latex() if args.latex else d.text(use_unicode=not args.ascii))
    if args.out:
        d.write(Path(args.out), args.theorem)


@command("mobile", "full (smoothing) and causal (filtering) CRLB of a mobile network over time")
def add_mobile(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        help='JSON file {"dt": s, "sigma_ins": m/s, "graphs": [node-link graph, ...]} '
        "(crlb.mobile.write_mobile)",
    )
    _add_noise_flags(p)
    p.add_argument("--noise-file", metavar="FILE", help="TOML/JSON: link_class -> noise model")
    ins = p.add_argument_group("INS noise (overrides the file's)")
    ins.add_argument("--sigma-ins", type=float, metavar="M_PER_S", help="velocity noise [m/s]")
    ins.add_argument("--dt", type=float, metavar="S", help="time step [s]")
    ins.add_argument(
        "--sigma-displacement", type=float, metavar="M", help="displacement noise per step [m]"
    )
    which = p.add_mutually_exclusive_group()
    which.add_argument("--full-only", action="store_true", help="only the smoothing bound")
    which.add_argument("--causal-only", action="store_true", help="only the filtering bound")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_mobile_command)


def run_mobile_command(args: argparse.Namespace) -> None:
    from crlb.mobile import mobile_summary, run_mobile
    from crlb.noise import load_noise_file

    noise = load_noise_file(args.noise_file) if args.noise_file else _mixture(args.alpha, args)
    payload = run_mobile(
        args.scenario,
        noise,
        sigma_ins=args.sigma_ins,
        dt=args.dt,
        sigma_displacement=args.sigma_displacement,
        smoothing=not args.causal_only,
        causal=not args.full_only,
    )
    _emit(args, payload, mobile_summary(payload))


@command("simulate", "run the cooperative particle filter on the paper's road scenario")
def add_simulate(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE", help="TOML/YAML/JSON with [scenario] and [filter]")
    p.add_argument(
        "--set",
        dest="sets",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a setting, e.g. --set scenario.sigma_r=2 (repeatable)",
    )
    p.add_argument("--seed", type=int, help="root seed of every random stream")
    p.add_argument("--steps", type=int, help="time steps (scenario.n_steps; 100 = 10 s)")
    p.add_argument("--particles", type=int, help="particles per vehicle (filter.n_particles)")
    p.add_argument("--no-baseline", action="store_true", help="skip the least-squares GPS fixes")
    p.add_argument("--no-bounds", action="store_true", help="skip the full and causal CRLB")
    p.add_argument("--keep-errors", action="store_true", help="include every error in the output")
    p.add_argument("--out", metavar="DIR", help="write metrics.json and error plots to DIR")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run_simulate)


def run_simulate(args: argparse.Namespace) -> None:
    from crlb.vehicular import load_config, merge_config, parse_overrides, run, save_run

    base = load_config(args.config).to_dict() if args.config else {}
    flags: dict = {}
    if args.seed is not None:
        flags["seed"] = args.seed
    if args.steps is not None:
        flags.setdefault("scenario", {})["n_steps"] = args.steps
    if args.particles is not None:
        flags.setdefault("filter", {})["n_particles"] = args.particles
    if args.no_baseline:
        flags["baseline"] = False
    if args.no_bounds:
        flags["bounds"] = False
    if args.keep_errors:
        flags["keep_errors"] = True
    flags["progress"] = False if args.json else None
    config = merge_config(merge_config(base, flags), parse_overrides(args.sets))
    metrics = run(config)
    if args.out:
        save_run(metrics, args.out)
    s = metrics["summary"]

    def f(key: str) -> str:
        v = s.get(key)
        return "n/a" if v is None else f"{v:.3g}"

    text = "\n".join(
        [
            f"{s['n_vehicles']} vehicles, {s['n_steps']} steps (first {s['burn_in']} left out)",
            f"filter: mean error {f('mean_error')} m, RMSE {f('rmse')} m, "
            f"90th percentile {f('p90_error')} m",
            f"bounds: causal CRLB {f('bound_causal_rms')} m, full CRLB {f('bound_full_rms')} m",
            f"least-squares GPS: mean error {f('ls_mean_error')} m, fix rate {f('ls_fix_rate')}",
            f"N_eff mean {f('neff_mean')}; resampled {s.get('resampling_count')} times; "
            f"diverged fraction {f('diverged_fraction')}",
        ]
    )
    _emit(args, metrics, text)


def build_parser() -> argparse.ArgumentParser:
    from . import _design as cli_design  # noqa: F401  (registers design, placement, bound-map)
    from ._scaling import add_scaling  # noqa: F401  (registers scaling)

    parser = argparse.ArgumentParser(
        prog="crlb",
        description="Cramer-Rao bounds for cooperative localization in LOS/NLOS multipath "
        "(Ekambaram, Ramchandran, Sengupta).",
    )
    parser.add_argument("--version", action="version", version=f"crlb {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (add, help_text) in _COMMANDS.items():
        add(sub.add_parser(name, help=help_text, description=help_text))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        status = args.func(args)
    except CrlbError as exc:
        print(f"crlb {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. `crlb bound net.json | head`
        return 0
    return int(status or 0)


if __name__ == "__main__":
    sys.exit(main())
