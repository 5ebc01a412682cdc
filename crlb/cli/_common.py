"""What several command families share: the noise flags, the noise they build, and the output.

Every command that prints results accepts ``--json``; :func:`emit` writes
either the JSON payload or the text.
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["add_noise_flags", "bounds_text", "emit", "noise_components", "noise_mixture"]


def add_noise_flags(p: argparse.ArgumentParser, *, alpha_many: bool = False) -> None:
    """``--alpha``, ``--sigma``, ``--tau`` and ``--nlos``: the paper's LOS/NLOS mixture.

    With ``alpha_many``, ``--alpha`` takes one or more values (a list).
    """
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


def noise_components(args: argparse.Namespace):
    """LOS and NLOS models from the flags (the Gaussian NLOS matches the ex-Gaussian's moments)."""
    from crlb.noise import paper_mixture

    los = paper_mixture(1.0, args.sigma, tau=args.tau)
    return los, paper_mixture(0.0, args.sigma, tau=args.tau, nlos=args.nlos)


def noise_mixture(alpha: float, args: argparse.Namespace):
    """The LOS/NLOS mixture of LOS fraction ``alpha`` with the flags' components."""
    from crlb.noise import paper_mixture

    return paper_mixture(alpha, args.sigma, tau=args.tau, nlos=args.nlos)


def emit(args: argparse.Namespace, payload: dict, text: str) -> None:
    """Write ``payload`` as JSON if ``--json`` was given, else ``text`` (one final newline)."""
    if getattr(args, "json", False):
        json.dump(payload, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")


def bounds_text(b, limit: int = 50) -> str:
    """A table of per-agent bounds (the first ``limit`` agents) and a summary line.

    The summary follows :func:`crlb.bounds.rmse_summary`, as the JSON does:
    the mean and the maximum over every agent (``inf`` as soon as one is not
    localizable, like the trace), then, when some but not all agents are
    localizable, the same over those. Never ``nan``.

    Examples
    --------
    >>> import numpy as np
    >>> from crlb.bounds import position_bounds
    >>> b = position_bounds(np.diag([1.0, 4.0, 1.0, 0.0]), allow_singular=True)
    >>> print(bounds_text(b).splitlines()[-1].replace("; ", ";\\n"))
    2 agents, 1 not localizable;
    mean RMSE bound inf m, max inf m (over the 1 localizable: mean 1.41421 m, max 1.41421 m);
    trace(F^-1) inf m^2
    """
    lines = [f"{'agent':>12} {'RMSE bound [m]':>15}"]
    for a, r in list(zip(b.agents, b.rmse))[:limit]:
        lines.append(f"{a!s:>12} {r:15.6g}")
    if len(b.agents) > limit:
        lines.append(f"{'...':>12} ({len(b.agents) - limit} more; use --json for all)")
    s = b.summary()
    n, k = s["n_agents"], s["n_localizable"]
    if n == 0:
        stats = "no agents"
    else:
        stats = f"mean RMSE bound {s['mean_rmse']:.6g} m, max {s['max_rmse']:.6g} m"
        if 0 < k < n:
            stats += (
                f" (over the {k} localizable: mean {s['mean_rmse_localizable']:.6g} m, "
                f"max {s['max_rmse_localizable']:.6g} m)"
            )
    lines.append(f"{n} agents, {n - k} not localizable; {stats}; trace(F^-1) {b.trace:.6g} m^2")
    return "\n".join(lines)
