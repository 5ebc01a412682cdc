"""The paper's results on the command line: ``check``, ``reproduce`` and ``demo``.

``check`` and ``reproduce`` run :mod:`crlb.paper` (the claim checks and the
figure scripts); ``demo`` is a short tour of the theory. The library is
imported inside each ``run_*``.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from crlb._lib.outputs import output_directory
from crlb.errors import CrlbError

from ._common import bounds_text, emit

__all__ = ["add_check", "add_demo", "add_reproduce", "run_check", "run_demo", "run_reproduce"]


def _verdict_line(results) -> str:
    failed = sum(not r.passed for r in results)
    errata = sum(r.verdict == "ERRATUM" for r in results)
    return (
        f"{len(results)} checks: {len(results) - failed} passed ({errata} of them report an "
        f"ERRATUM: the paper's statement is wrong as written, see the notes), {failed} failed"
    )


def add_check(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "names", nargs="*", help="check modules to run (default: all), e.g. check_anchor_law"
    )
    p.add_argument("--quick", action="store_true", help="small sizes (under a minute in all)")
    p.add_argument("--out", metavar="DIR", help="write report.md (and check artifacts) to DIR")
    p.add_argument("--list", action="store_true", help="list the checks and exit")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run_check(args: argparse.Namespace) -> int:
    from crlb.paper import discover, report_markdown, run_checks

    known = discover()
    if args.list:
        emit(args, {"checks": known}, "\n".join(known))
        return 0
    unknown = [n for n in args.names if n not in known]
    if unknown:
        raise CrlbError(
            f"unknown check(s) {', '.join(unknown)}; known: {', '.join(known)}", param="names"
        )
    out = output_directory(args.out, param="--out") if args.out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    results = run_checks(quick=args.quick, names=args.names or None, out=out, quiet=args.json)
    if out:
        (out / "report.md").write_text(report_markdown(results))
    summary = "\n".join(f"{r.verdict:8s} {r.name}" for r in results)
    failed = [r.name for r in results if not r.passed]
    summary += "\n" + _verdict_line(results)
    emit(args, {"checks": [r.to_dict() for r in results], "failed": failed}, summary)
    return 1 if failed else 0


def add_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="small sizes: a few minutes on 2 cores")
    p.add_argument("--out", metavar="DIR", default="reproduce_out", help="output directory")
    p.add_argument("--figures", nargs="*", metavar="NAME", help="only these figure scripts")
    p.add_argument("--checks", nargs="*", metavar="NAME", help="only these paper checks")
    p.add_argument("--json", action="store_true", help="machine-readable summary")


def run_reproduce(args: argparse.Namespace) -> int:
    from crlb.paper import reproduce

    log = (lambda *_: None) if args.json else (lambda msg: print(msg, file=sys.stderr))
    output_directory(args.out, param="--out")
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
    emit(args, payload, "\n".join(summary))
    return 0 if rep.ok else 1


def add_demo(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int, default=2012, help="random seed (default 2012)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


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
    text.append(bounds_text(b))
    payload = {
        "g": [{"alpha": float(a), "g": float(x)} for a, x in zip(alphas, g)],
        "bounds": b.to_dict(),
    }
    emit(args, payload, "\n".join(text))
