"""``crlb scaling``: a scaling law (Theorem 2 or 3) against its exact Monte Carlo.

:func:`add_scaling` declares the arguments; :func:`run_scaling` runs
:func:`crlb.scaling.law_study` (through :mod:`crlb.sweep`: ``--workers``,
``--store`` and the other sweep options apply) and prints, per level of new
anchors or agents, the exact mean ``Tr(F~^-1)`` with its standard error, the
law (and, for agents, its corollary), the relative gap and the number of
deployments skipped because their existing network is not localizable.
"""

from __future__ import annotations

import argparse
from typing import Any

from crlb._lib.jsonio import json_ready
from crlb._lib.validate import positive
from crlb.errors import InvalidParameterError, LawNotApplicableError

from ._common import add_noise_flags, emit, noise_mixture

__all__ = ["add_scaling", "run_scaling"]

_RHO_NAMES = ("auto", "disk", "square", "torus")
_MAX_DEPLOYMENT_BYTES = 2.0**30  # one deployment's positions and matrices


def _rho_arg(text: str) -> str | float:
    if text in _RHO_NAMES:
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be one of {', '.join(_RHO_NAMES)} or a probability in (0, 1], got {text!r}"
        ) from None


def add_scaling(p: argparse.ArgumentParser) -> None:
    from crlb.sweep import add_sweep_arguments

    p.add_argument(
        "kind", choices=["anchors", "agents"], help="add new anchors (Theorem 2) or agents (3)"
    )
    p.add_argument("--agents", type=int, required=True, metavar="N", help="existing agents")
    p.add_argument("--anchors", type=int, default=0, metavar="M", help="existing anchors (0)")
    p.add_argument(
        "--radius", type=float, required=True, metavar="R", help="range radius [m] (inf: all)"
    )
    p.add_argument("--size", type=float, required=True, metavar="L", help="field side [m]")
    p.add_argument(
        "--new",
        type=int,
        nargs="+",
        required=True,
        metavar="K",
        help="numbers of new anchors M~ (or agents N~) to add",
    )
    p.add_argument("--torus", action="store_true", help="periodic field (no boundary effects)")
    p.add_argument(
        "--deployments", type=int, default=100, metavar="B", help="random deployments (100)"
    )
    p.add_argument(
        "--rho",
        type=_rho_arg,
        default="auto",
        metavar="{auto,disk,square,torus,VALUE}",
        help="the law's link probability: auto (torus or square, as the field), disk "
        "(pi R^2 / L^2), square, torus, or a number in (0, 1]",
    )
    add_noise_flags(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    add_sweep_arguments(p)


def _rho(choice: str | float, radius: float, size: float, torus: bool) -> tuple[float, str]:
    from crlb.scaling import rho_disk, rho_square, rho_torus

    if not isinstance(choice, str):
        if not 0.0 < choice <= 1.0:
            raise InvalidParameterError(
                f"--rho must be a probability in (0, 1] (pi R^2 / A, not pi R^2), got {choice:g}",
                param="--rho",
            )
        return float(choice), "given"
    name = ("torus" if torus else "square") if choice == "auto" else choice
    if name == "disk":
        return rho_disk(radius, size * size), "disk: pi R^2 / L^2"
    return (rho_torus if name == "torus" else rho_square)(radius, size), name


def _check_size(agents: int, anchors: int, levels: list[int]) -> None:
    """Refuse levels whose deployments would not fit in memory, before anything is drawn.

    A deployment draws the positions of all its nodes at once and keeps their
    link products: about ``32 (N + M + K)`` bytes for the largest level K.
    """
    top = max(levels)
    need = 32.0 * (agents + anchors + top)
    if need > _MAX_DEPLOYMENT_BYTES:
        raise InvalidParameterError(
            f"--new {top}: one deployment would need about {need / 1e9:.3g} GB (more than "
            f"{_MAX_DEPLOYMENT_BYTES / 1e9:.3g} GB); use smaller levels",
            param="--new",
        )


def _summary_row(s, i: int, name: str) -> dict[str, float]:
    """Level i of a TrialSummary: the law's mean and its relative gap, keys prefixed by name."""
    return {
        name: float(s.law_mean[i]),
        f"{name}_rel_gap": float(s.rel_gap[i]),
        f"{name}_rel_gap_se": float(s.rel_gap_se[i]),
    }


def run_scaling(args: argparse.Namespace) -> None:
    from crlb.information import fisher_information
    from crlb.scaling import law_study
    from crlb.sweep import sweep_options

    positive("--size", args.size, unit="m")
    opts = sweep_options(args, quiet=args.json)  # checked (workers, store) before any work
    g = fisher_information(noise_mixture(args.alpha, args))
    levels = sorted(set(args.new))
    _check_size(args.agents, args.anchors, levels)
    case = {
        "n_agents": args.agents,
        "n_anchors": args.anchors,
        "radius": args.radius,
        "size": args.size,
        "torus": args.torus,
    }
    (t,) = law_study(
        args.kind,
        [case],
        levels,
        n_deployments=args.deployments,
        **opts,
    )
    rho, rho_name = _rho(args.rho, args.radius, args.size, args.torus)
    summaries: dict[str, Any] = {}
    condition = None
    if args.kind == "anchors":
        summaries["law"] = t.summary(rho, g)
    else:
        try:
            summaries["law"] = t.summary(rho, g, kind="law")
        except LawNotApplicableError as exc:
            condition = {"condition": exc.condition, "message": str(exc), **exc.values}
        summaries["corollary"] = t.summary(rho, g, kind="corollary")
    first = next(iter(summaries.values()))
    rows = []
    for i, k in enumerate(levels):
        row = {
            "level": int(k),
            "exact_mean": float(first.exact_mean[i]),
            "exact_se": float(first.exact_se[i]),
            "skipped": int(first.n_skipped),
        }
        for name, s in summaries.items():
            row.update(_summary_row(s, i, name))
        rows.append(row)
    payload = {
        "kind": args.kind,
        "theorem": 2 if args.kind == "anchors" else 3,
        **case,
        "levels": levels,
        "deployments": args.deployments,
        "used": int(first.n_used),
        "skipped": int(first.n_skipped),
        "rho": rho,
        "rho_kind": rho_name,
        "g": g,
        "law_applicable": condition is None,
        "law_not_applicable": condition,
        "seed": t.params["seed"],
        "deployments_per_unit": t.params["deployments_per_unit"],
        "rows": rows,
    }
    emit(args, json_ready(payload), _text(args, payload, list(summaries)))


def _text(args: argparse.Namespace, d: dict, names: list[str]) -> str:
    new = "M~" if d["kind"] == "anchors" else "N~"
    field = "torus" if d["torus"] else "square"
    lines = [
        f"Theorem {d['theorem']} ({d['kind']}): N = {d['n_agents']} agents, M = "
        f"{d['n_anchors']} anchors, R = {d['radius']:g} m, {d['size']:g} m {field}",
        f"rho = {d['rho']:.4g} ({d['rho_kind']}), g = {d['g']:.4g} 1/m^2 (LOS/NLOS mixture, "
        f"alpha = {args.alpha:g}, sigma = {args.sigma:g} m, tau = {args.tau:g} m)",
        f"{d['deployments']} deployments, {d['used']} used, {d['skipped']} skipped (singular "
        f"existing F_G); seed {d['seed']}",
    ]
    if d["law_not_applicable"]:
        lines.append(d["law_not_applicable"]["message"])
    head = f"{new:>7} {'exact Tr(F~^-1) [m^2]':>26}"
    for name in names:
        head += f" {name + ' [m^2]':>16} {'rel. gap':>18}"
    lines.append(head + f" {'skipped':>8}")
    for r in d["rows"]:
        line = f"{r['level']:7d} {r['exact_mean']:14.6g} +- {r['exact_se']:<8.3g}"
        for name in names:
            gap = f"{r[name + '_rel_gap']:+.4f} +- {r[name + '_rel_gap_se']:.4f}"
            line += f" {r[name]:16.6g} {gap:>18}"
        lines.append(line + f" {r['skipped']:8d}")
    return "\n".join(lines)
