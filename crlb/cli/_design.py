"""The planner's commands: ``design``, ``placement`` and ``bound-map``.

Each ``add_*`` declares a command's arguments; each ``run_*`` calls
:mod:`crlb.design` (imported inside it) and prints. Positions are read from
JSON lists ``[[x, y], ...]`` by :func:`_points`.
"""

from __future__ import annotations

import argparse

import numpy as np

from crlb._lib.jsonio import json_ready
from crlb._lib.outputs import output_file
from crlb._lib.validate import integer, positive
from crlb.errors import InvalidParameterError

from ._common import add_noise_flags, emit, noise_components, noise_mixture

# Upper limits of options that would otherwise allocate in proportion to the user's number.
_MAX_ALPHA_STEPS = 1001  # alphas of a feasible region (each one is three searches)
_MAX_GRID = 2001  # points per axis of a bound map (4 million points)

__all__ = [
    "add_bound_map",
    "add_design",
    "add_placement",
    "run_bound_map",
    "run_design",
    "run_placement",
]


def _points(path: str, what: str) -> np.ndarray:
    """An (n, 2) array from a JSON list of positions [[x, y], ...] [m] (numbers only)."""
    from crlb._lib.files import read_json
    from crlb._lib.validate import positions_2d

    def error(problem: str, *, path: str, line: int | None = None, column: int | None = None):
        at = f"{path}: line {line}" if line is not None else path
        return InvalidParameterError(
            f"{what}: {at}: {problem}", param=what, path=path, line=line, column=column
        )

    data = read_json(path, error=error, what="position list")  # names the flag, file and line
    try:
        return positions_2d(what, data)
    except InvalidParameterError as exc:
        raise InvalidParameterError(
            f"{what}: {path} must hold a list of finite [x, y] positions: {exc}",
            param=what,
            path=path,
        ) from None


def add_design(p: argparse.ArgumentParser) -> None:
    from crlb.sweep import add_sweep_arguments

    p.add_argument("--agents", type=int, required=True, metavar="N", help="number of agents")
    size = p.add_mutually_exclusive_group(required=True)
    size.add_argument("--size", type=float, metavar="L", help="side of the square field [m]")
    size.add_argument("--density", type=float, help="agents per m^2 (instead of --size)")
    p.add_argument("--radius", type=float, required=True, metavar="R", help="range radius [m]")
    p.add_argument("--target", type=float, required=True, metavar="T", help="target RMSE [m]")
    add_noise_flags(p, alpha_many=True)
    p.add_argument(
        "--alpha-range",
        type=float,
        nargs=2,
        metavar=("LO", "HI"),
        help="feasible region: --alpha-steps values of alpha from LO to HI (overrides --alpha)",
    )
    p.add_argument(
        "--alpha-steps",
        type=int,
        default=9,
        help=f"alphas in --alpha-range (9; at most {_MAX_ALPHA_STEPS})",
    )
    p.add_argument(
        "--statistic",
        default="mean",
        help="per deployment: mean (sqrt(tr F^-1 / N)), worst, or q<pct>, e.g. q90",
    )
    p.add_argument(
        "--reliability",
        type=float,
        default=0.9,
        help="fraction of random deployments that must meet the target (0.9)",
    )
    p.add_argument("--confidence", type=float, default=0.95, help="interval level (0.95)")
    p.add_argument("--max-anchors", type=int, default=1000, metavar="K", help="anchor budget")
    p.add_argument("--anchors", metavar="FILE", help="JSON list of existing anchors [[x, y], ...]")
    p.add_argument("--torus", action="store_true", help="periodic field (no boundary effects)")
    p.add_argument("--law-only", action="store_true", help="skip the exact Monte Carlo")
    p.add_argument("--replicates", type=int, default=200, help="random deployments per M (200)")
    p.add_argument("--base", type=int, default=16, help="agent deployments for the law (16)")
    p.add_argument(
        "--budget-seconds",
        type=float,
        default=20.0,
        metavar="S",
        help="estimated single-core seconds one evaluated M may cost (20); the exact search "
        "stops at the largest M that fits, the answer then says so",
    )
    p.add_argument(
        "--budget-total",
        type=float,
        default=120.0,
        metavar="S",
        help="estimated single-core seconds the whole exact search may cost (120)",
    )
    p.add_argument("--plot", metavar="FILE", help="statistic vs M plot (.png or .pdf)")
    p.add_argument("--region-plot", metavar="FILE", help="feasible region over (alpha, M)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    add_sweep_arguments(p)


def _count(name: str, value: int, lo: int, hi: int) -> int:
    """An integer option in ``lo..hi`` (refused before anything is allocated for it)."""
    if integer(name, value, minimum=lo) > hi:
        raise InvalidParameterError(f"{name} must be at most {hi}, got {value}", param=name)
    return value


def _plots(args: argparse.Namespace, *names: str) -> None:
    """Check the figure files of the options ``names`` before any work (format, directory)."""
    for name in names:
        value = getattr(args, name.lstrip("-").replace("-", "_"))
        if value is not None:
            output_file(value, param=name, figure=True)


def run_design(args: argparse.Namespace) -> None:
    from crlb.design import DesignProblem, EvaluationBudget, design
    from crlb.plotting import plot_design, plot_feasible_region
    from crlb.sweep import sweep_options

    _plots(args, "--plot", "--region-plot")
    opts = sweep_options(args, quiet=args.json)
    budget = EvaluationBudget(
        seconds=positive("--budget-seconds", args.budget_seconds, unit="s"),
        total_seconds=positive("--budget-total", args.budget_total, unit="s"),
    )
    if args.alpha_range:
        _count("--alpha-steps", args.alpha_steps, 1, _MAX_ALPHA_STEPS)
        alpha = tuple(np.linspace(*args.alpha_range, args.alpha_steps).tolist())
    else:
        alpha = args.alpha[0] if len(args.alpha) == 1 else tuple(args.alpha)
    los, nlos = noise_components(args)
    kw = dict(
        n_agents=args.agents,
        radius=args.radius,
        target=args.target,
        alpha=alpha,
        los=los,
        nlos=nlos,
        statistic=args.statistic,
        reliability=args.reliability,
        confidence=args.confidence,
        max_anchors=args.max_anchors,
        torus=args.torus,
        anchors=_points(args.anchors, "--anchors") if args.anchors else None,
    )
    if args.density is not None:
        problem = DesignProblem.from_density(density=args.density, **kw)
    else:
        problem = DesignProblem(size=args.size, **kw)
    res = design(
        problem,
        method="law" if args.law_only else "both",
        replicates=args.replicates,
        n_base=args.base,
        budget=budget,
        plot_grid=bool(args.plot or args.region_plot),
        **opts,
    )
    if args.plot:
        plot_design(res, args.plot)
    if args.region_plot:
        plot_feasible_region(res, args.region_plot)
    emit(args, res.to_dict(), res.to_text())


def add_placement(p: argparse.ArgumentParser) -> None:
    p.add_argument("agents", metavar="AGENTS", help="JSON list of agent positions [[x, y], ...]")
    p.add_argument("sites", metavar="SITES", help="JSON list of candidate anchor sites")
    p.add_argument("--budget", type=int, required=True, metavar="K", help="anchors to place")
    p.add_argument("--radius", type=float, required=True, metavar="R", help="range radius [m]")
    p.add_argument(
        "--objective",
        choices=["trace", "worst", "logdet"],
        default="trace",
        help="minimize trace(F^-1), the worst agent's bound, or maximize log det F",
    )
    p.add_argument("--anchors", metavar="FILE", help="JSON list of anchors already in place")
    add_noise_flags(p)
    p.add_argument("--plot", metavar="FILE", help="bound map of the chosen layout")
    p.add_argument("--target", type=float, help="target contour on the plot [m]")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run_placement(args: argparse.Namespace) -> None:
    from crlb.design import bound_map, greedy_placement
    from crlb.plotting import plot_bound_map

    _plots(args, "--plot")
    agents, sites = _points(args.agents, "AGENTS"), _points(args.sites, "SITES")
    noise = noise_mixture(args.alpha, args)
    anchors = _points(args.anchors, "--anchors") if args.anchors else None
    pl = greedy_placement(
        agents,
        sites,
        args.budget,
        radius=args.radius,
        objective=args.objective,
        noise=noise,
        anchors=anchors,
    )
    if args.plot:
        lo = np.minimum(agents.min(0), sites.min(0))
        hi = np.maximum(agents.max(0), sites.max(0))
        x, y = np.linspace(lo[0], hi[0], 201), np.linspace(lo[1], hi[1], 201)
        layout = pl.sites if anchors is None else np.vstack([anchors, pl.sites])
        Z = bound_map(
            x,
            y,
            layout,
            radius=args.radius,
            noise=noise,
            cooperators=agents,
            cooperator_std=pl.bounds.covariance,
        )
        plot_bound_map(x, y, Z, layout, args.plot, target=args.target, agents=agents)
    payload = {
        "chosen": [int(i) for i in pl.chosen],
        "sites": pl.sites.tolist(),
        "objective": json_ready(pl.objective),
        "objective_name": pl.objective_name,
        "guarantee": pl.guarantee,
        "bounds": pl.bounds.to_dict(),
    }
    lines = [f"picked sites (in order): {', '.join(map(str, pl.chosen))}"]
    for k, (i, v) in enumerate(zip(pl.chosen, pl.objective), 1):
        where = tuple(np.round(sites[i], 2).tolist())
        lines.append(f"  K = {k:3d}: site {i:4d} at {where}  {args.objective} = {v:.4g}")
    lines.append(pl.guarantee)
    emit(args, payload, "\n".join(lines))


def add_bound_map(p: argparse.ArgumentParser) -> None:
    p.add_argument("anchors", metavar="ANCHORS", help="JSON list of anchor positions [[x, y], ...]")
    p.add_argument("--radius", type=float, required=True, metavar="R", help="range radius [m]")
    p.add_argument(
        "--extent",
        type=float,
        nargs=4,
        metavar=("X0", "X1", "Y0", "Y1"),
        required=True,
        help="map window [m]",
    )
    p.add_argument(
        "--grid", type=int, default=201, help=f"points per axis (201; at most {_MAX_GRID})"
    )
    p.add_argument("--cooperators", metavar="FILE", help="JSON list of static cooperating nodes")
    p.add_argument(
        "--cooperator-std", type=float, default=0.0, help="their position std [m] (0: known)"
    )
    add_noise_flags(p)
    p.add_argument("--target", type=float, help="target contour [m]")
    p.add_argument("--plot", metavar="FILE", help="heat map (.png or .pdf)")
    p.add_argument("--json", action="store_true", help="machine-readable output (with the map)")


def run_bound_map(args: argparse.Namespace) -> None:
    from crlb.design import bound_map
    from crlb.plotting import plot_bound_map

    _plots(args, "--plot")
    _count("--grid", args.grid, 2, _MAX_GRID)
    anchors = _points(args.anchors, "ANCHORS")
    coop = _points(args.cooperators, "--cooperators") if args.cooperators else None
    noise = noise_mixture(args.alpha, args)
    x = np.linspace(args.extent[0], args.extent[1], args.grid)
    y = np.linspace(args.extent[2], args.extent[3], args.grid)
    std = None if coop is None else np.full(len(coop), args.cooperator_std)
    Z = bound_map(
        x, y, anchors, radius=args.radius, noise=noise, cooperators=coop, cooperator_std=std
    )
    if args.plot:
        plot_bound_map(x, y, Z, anchors, args.plot, target=args.target)
    fin = Z[np.isfinite(Z)]
    summary = {
        "localizable_fraction": float(np.isfinite(Z).mean()),
        "median_m": float(np.median(fin)) if fin.size else None,
        "max_finite_m": float(fin.max()) if fin.size else None,
        "target_fraction": None if args.target is None else float((Z <= args.target).mean()),
    }
    text = "\n".join(f"{k}: {v}" for k, v in summary.items())
    emit(args, {**summary, "x": x.tolist(), "y": y.tolist(), "rmse": json_ready(Z)}, text)
