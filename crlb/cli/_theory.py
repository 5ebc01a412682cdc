"""The paper's theory on the command line: ``g``, ``bound``, ``mobile`` and ``derive``.

Each ``add_*`` declares a command's arguments; each ``run_*`` calls the
library (imported inside it, so ``crlb --help`` does not load it) and prints.
"""

from __future__ import annotations

import argparse

import numpy as np

from crlb._lib.jsonio import json_ready

from ._common import add_noise_flags, bounds_text, emit, noise_components, noise_mixture
from ._fit import add_fit_flags, bound_noise, run_g_fit

__all__ = [
    "add_bound",
    "add_derive",
    "add_g",
    "add_mobile",
    "nuisance_text",
    "run_bound",
    "run_derive",
    "run_g",
    "run_mobile",
]


def add_g(p: argparse.ArgumentParser) -> None:
    add_noise_flags(p, alpha_many=True)
    p.add_argument("--derivative", action="store_true", help="also print dg/dalpha (Fig. 5(b))")
    add_fit_flags(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run_g(args: argparse.Namespace) -> None:
    from crlb.information import los_nlos_information

    if args.fit:
        return run_g_fit(args)

    los, nlos = noise_components(args)
    g, dg = los_nlos_information(np.asarray(args.alpha, dtype=float), los, nlos, derivative=True)
    rows = []
    for a, gi, di in zip(args.alpha, g.tolist(), dg.tolist()):
        approx = args.sigma * args.sigma / a if a > 0 else float("inf")  # inf past 1.8e308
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
    emit(
        args,
        {"los_sigma": args.sigma, "nlos": args.nlos, "tau": args.tau, "rows": json_ready(rows)},
        "\n".join(lines),
    )


def add_bound(p: argparse.ArgumentParser) -> None:
    p.add_argument("network", help="node-link JSON file (networkx.node_link_data)")
    add_noise_flags(p)
    p.add_argument(
        "--noise-file",
        metavar="FILE",
        help="TOML/JSON file mapping link_class -> noise model (overrides the flags)",
    )
    add_fit_flags(p, bound=True)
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


def run_bound(args: argparse.Namespace) -> None:
    from crlb.bounds import network_bounds
    from crlb.network import read_network
    from crlb.noise import load_noise_file

    G = read_network(args.network)
    fitted, header = None, ""
    if args.noise_fit:
        noise, fitted, header = bound_noise(args, G)
    else:
        noise = (
            load_noise_file(args.noise_file) if args.noise_file else noise_mixture(args.alpha, args)
        )
    b = network_bounds(G, noise, sparse=args.sparse, allow_singular=args.allow_singular)
    payload = b.to_dict()
    payload["network"] = args.network
    if fitted is not None:
        payload["noise_fit"] = fitted
    emit(args, payload, header + bounds_text(b) + nuisance_text(b))


def nuisance_text(b, limit: int = 50) -> str:
    """The clock-bias and uncertain-anchor bounds of ``b`` as text ('' when there are none).

    Examples
    --------
    >>> import networkx as nx
    >>> from crlb import Gaussian, network_bounds
    >>> G = nx.Graph()
    >>> G.add_node("u", pos=(0.0, 0.0))
    >>> for i, p in enumerate([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)]):
    ...     G.add_node(i, pos=p, anchor=True, pos_sigma=0.5 if i == 1 else 0.0)
    ...     G.add_edge("u", i, modality="pseudorange")
    >>> print(nuisance_text(network_bounds(G, Gaussian(1.0))))
    <BLANKLINE>
           agent   clock RMSE bound [m]
               u               0.707107
    <BLANKLINE>
    uncertain anchor  RMSE bound [m]
                   1        0.707107
    """
    lines: list[str] = []
    has = ~np.isnan(b.clock_rmse)
    if has.any():
        lines += ["", f"{'agent':>12} {'clock RMSE bound [m]':>22}"]
        rows = [(a, r) for a, r, h in zip(b.agents, b.clock_rmse, has) if h]
        lines += [f"{a!s:>12} {r:22.6g}" for a, r in rows[:limit]]
        if len(rows) > limit:
            lines.append(f"{'...':>12} ({len(rows) - limit} more; use --json for all)")
    if b.uncertain_anchors:
        lines += ["", f"{'uncertain anchor':>16} {'RMSE bound [m]':>15}"]
        pairs = list(zip(b.uncertain_anchors, b.anchor_rmse))
        lines += [f"{a!s:>16} {r:15.6g}" for a, r in pairs[:limit]]
        if len(pairs) > limit:
            lines.append(f"{'...':>16} ({len(pairs) - limit} more; use --json for all)")
    return "\n".join(lines)


def add_mobile(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        help='JSON file {"dt": s, "sigma_ins": m/s, "graphs": [node-link graph, ...]} '
        "(crlb.mobile_files.write_mobile)",
    )
    add_noise_flags(p)
    p.add_argument("--noise-file", metavar="FILE", help="TOML/JSON: link_class -> noise model")
    ins = p.add_argument_group("INS noise (overrides the file's)")
    ins.add_argument("--sigma-ins", type=float, metavar="M_PER_S", help="velocity noise [m/s]")
    ins.add_argument("--dt", type=float, metavar="S", help="time step [s]")
    ins.add_argument(
        "--sigma-displacement", type=float, metavar="M", help="displacement noise per step [m]"
    )
    ins.add_argument(
        "--clock-drift-sigma", type=float, metavar="M", help="receiver clock noise per step [m]"
    )
    mot = p.add_argument_group("motion model instead of the INS random walk (crlb.motion)")
    mot.add_argument(
        "--motion",
        choices=["cv", "ca"],
        help="nearly constant velocity or acceleration; needs --q and --dt, and takes "
        "--sigma-ins as INS velocity readings [m/s]",
    )
    mot.add_argument(
        "--q", type=float, metavar="Q", help="noise spectral density [m^2/s^3 (cv), m^2/s^5 (ca)]"
    )
    which = p.add_mutually_exclusive_group()
    which.add_argument("--full-only", action="store_true", help="only the smoothing bound")
    which.add_argument("--causal-only", action="store_true", help="only the filtering bound")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run_mobile(args: argparse.Namespace) -> None:
    import crlb.mobile
    import crlb.mobile_files
    from crlb.noise import load_noise_file

    noise = load_noise_file(args.noise_file) if args.noise_file else noise_mixture(args.alpha, args)
    if args.motion is not None:
        from crlb.network import extract_links

        graphs, _ = crlb.mobile_files.read_mobile(args.scenario)
        model = _motion_model(args, extract_links(graphs[0]).dim if graphs else 2)
        b = crlb.mobile.mobile_bounds(
            graphs, noise, motion=model, smoothing=not args.causal_only, causal=not args.full_only
        )
        payload = {"file": args.scenario, **b.to_dict()}
        emit(args, payload, crlb.mobile_files.mobile_summary(payload))
        return
    payload = crlb.mobile_files.run_mobile(
        args.scenario,
        noise,
        sigma_ins=args.sigma_ins,
        dt=args.dt,
        sigma_displacement=args.sigma_displacement,
        clock_drift_sigma=args.clock_drift_sigma,
        smoothing=not args.causal_only,
        causal=not args.full_only,
    )
    emit(args, payload, crlb.mobile_files.mobile_summary(payload))


def _motion_model(args: argparse.Namespace, dim: int):
    from crlb.errors import InvalidParameterError
    from crlb.motion import constant_acceleration, constant_velocity

    if args.q is None or args.dt is None or args.sigma_displacement is not None:
        raise InvalidParameterError(
            f"--motion {args.motion} needs --q and --dt (and takes --sigma-ins as velocity "
            "readings, not --sigma-displacement)",
            param="--motion",
        )
    make = constant_velocity if args.motion == "cv" else constant_acceleration
    return make(args.q, args.dt, dim, sigma_ins=args.sigma_ins)


def add_derive(p: argparse.ArgumentParser) -> None:
    p.add_argument("theorem", choices=["separation", "anchor-law", "agent-law", "ins"])
    p.add_argument("--latex", action="store_true", help="LaTeX instead of pretty text")
    p.add_argument("--ascii", action="store_true", help="ASCII pretty printing (no unicode)")
    p.add_argument("--out", metavar="DIR", help="also write THEOREM.txt and THEOREM.tex to DIR")


def run_derive(args: argparse.Namespace) -> None:
    from pathlib import Path

    from crlb._lib.outputs import output_directory
    from crlb.symbolic import derive

    if args.out:
        output_directory(args.out, param="--out")
    d = derive(args.theorem)
    print(d.latex() if args.latex else d.text(use_unicode=not args.ascii))
    if args.out:
        d.write(Path(args.out), args.theorem)
