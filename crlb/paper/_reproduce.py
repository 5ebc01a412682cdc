"""Regenerate the paper's results: every paper check and every figure, with an index.

:func:`reproduce` runs the checks of ``paper_checks/`` and the figure scripts of
``figures/`` (each ``fig_*.py`` has ``main(out_dir, quick=False)``) into one
directory and writes ``index.md``: the check table, then each figure with the
script that made it and how long it took. A figure script that fails is listed
with its error instead of stopping the run, and the return value says so.
"""

from __future__ import annotations

import contextlib
import importlib
import pkgutil
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from crlb._lib.outputs import output_directory
from crlb._lib.progress import silenced

from ._harness import CheckResult, report_markdown, run_checks

__all__ = ["Reproduction", "discover_figures", "reproduce"]


@dataclass(eq=False)
class Reproduction:
    """What :func:`reproduce` produced (filled as the run goes; compares by identity)."""

    out: Path
    checks: list[CheckResult]
    figures: dict[str, list[Path]] = field(default_factory=dict)
    failures: dict[str, str] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.failures and all(c.passed for c in self.checks)

    @property
    def index(self) -> Path:
        return self.out / "index.md"


def discover_figures() -> list[str]:
    """Names of the figure modules in the ``figures`` package (``fig_*``)."""
    import crlb.paper.figures as figures

    return sorted(
        m.name for m in pkgutil.iter_modules(figures.__path__) if m.name.startswith("fig_")
    )


def reproduce(
    out: str | Path,
    *,
    quick: bool = True,
    figures: list[str] | None = None,
    checks: list[str] | None = None,
    quiet: bool = False,
    log=print,
) -> Reproduction:
    """Run every paper check and figure script into ``out``; write ``out/index.md``.

    Parameters
    ----------
    out : path
        Output directory (created).
    quick : bool
        Small sizes (minutes on a 2-core machine) instead of the paper's.
    figures, checks : list of str, optional
        Restrict to these module names.
    quiet : bool
        Do not echo the checks' tables, and show no progress bar.
    log : callable
        Progress messages (``print`` by default).

    Returns
    -------
    Reproduction

    Raises
    ------
    InvalidParameterError
        ``out`` is a file, or cannot be created or written (checked first).
    """
    out = output_directory(out, param="out")
    out.mkdir(parents=True, exist_ok=True)
    with silenced() if quiet else contextlib.nullcontext():
        rep = _checks_and_figures(out, quick, figures, checks, quiet, log)
    rep.index.write_text(_index(rep, quick))
    return rep


def _checks_and_figures(out: Path, quick: bool, figures, checks, quiet: bool, log) -> Reproduction:
    t0 = time.perf_counter()
    results = run_checks(quick=quick, names=checks, out=out / "checks", quiet=quiet)
    rep = Reproduction(out=out, checks=results)
    rep.seconds["checks"] = time.perf_counter() - t0
    fig_dir = out / "figures"
    for name in figures or discover_figures():
        t = time.perf_counter()
        log(f"figure {name} ...")
        try:
            module = importlib.import_module(f"crlb.paper.figures.{name}")
            rep.figures[name] = [Path(p) for p in module.main(fig_dir, quick=quick)]
        except Exception:  # report and go on: one broken figure must not hide the rest
            rep.failures[name] = traceback.format_exc(limit=3)
            log(f"figure {name} FAILED")
        rep.seconds[name] = time.perf_counter() - t
    return rep


def _index(rep: Reproduction, quick: bool) -> str:
    size = "quick (small sizes)" if quick else "full (the paper's sizes)"
    lines = [
        "# crlb: reproduction of the paper's results",
        "",
        f"Run size: {size}. Checks took {rep.seconds.get('checks', 0):.1f} s.",
        "",
        report_markdown(rep.checks, title="Paper checks").replace(
            "# Paper checks", "## Paper checks", 1
        ),
        "## Figures",
        "",
    ]
    for name, paths in rep.figures.items():
        lines.append(f"### {name} ({rep.seconds[name]:.1f} s)")
        lines.append("")
        for p in paths:
            rel = p.relative_to(rep.out) if p.is_relative_to(rep.out) else p
            lines.append(f"![{p.stem}]({rel})" if p.suffix == ".png" else f"- [{p.name}]({rel})")
        lines.append("")
    if rep.failures:
        lines += ["## Failures", ""]
        for name, tb in rep.failures.items():
            lines += [f"### {name}", "", "```", tb.rstrip(), "```", ""]
    return "\n".join(lines) + "\n"
