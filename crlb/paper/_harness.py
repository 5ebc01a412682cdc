"""Results of the paper checks: a row per claim, a verdict, a Markdown report.

Each script of :mod:`crlb.paper.checks` states one claim of the paper in its
docstring and has ``main(quick=False, out=None) -> CheckResult`` that computes
both sides. A row compares the paper's value (or the law's) with
an exact computation, with its Monte Carlo standard error where there is one:

* ``PASS``: they agree within the stated tolerance;
* ``FAIL``: they do not, and the paper's statement is not known to be wrong
  (a regression in crlb, or an open question);
* ``ERRATUM``: the paper's statement as written is wrong; ``note`` gives the
  corrected statement and the evidence.

``crlb check`` runs every check (:func:`run_checks`) and writes the table.
A check's ``main`` ends with ``return result.finish(out)`` (print the table,
write its ``.md`` and ``.json`` into ``out``) and the script with
``check_main(main)``. :func:`symbolic_row` makes the row of a symbolic
comparison (:func:`crlb.symbolic.compare.compare`).

Examples
--------
>>> r = CheckResult("demo", "1 + 1 = 2", [Row("sum", 2.0, 2.0, tol=1e-12)])
>>> r.rows[0].verdict, r.passed
('PASS', True)
>>> print(r.to_markdown().splitlines()[2])
| sum | 2 | 2 | - | 0 | 1e-12 | PASS |  |
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import json
import math
import pkgutil
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from crlb._lib.outputs import output_directory
from crlb._lib.progress import silenced

__all__ = ["CheckResult", "Row", "check_main", "format_table", "run_checks", "symbolic_row"]

VERDICTS = ("PASS", "FAIL", "ERRATUM")


@dataclass(frozen=True, eq=False)
class Row:
    """One compared quantity (read-only once made).

    Parameters
    ----------
    claim : str
        What is compared, in the paper's notation.
    paper : float
        The paper's (or the law's) value.
    exact : float
        The exact computation.
    se : float, optional
        Monte Carlo standard error of ``exact``.
    tol : float
        Tolerance on the relative gap ``|paper - exact| / |exact|``.
    verdict : str, optional
        Computed from the gap and ``tol`` when omitted; pass ``"ERRATUM"``
        (with a ``note``) when the paper's statement is wrong.
    note : str
        Evidence or corrected statement.
    kind : str
        ``"numeric"`` or ``"symbolic"``.
    """

    claim: str
    paper: float
    exact: float
    se: float | None = None
    tol: float = 0.0
    verdict: str | None = None
    note: str = ""
    kind: str = "numeric"

    def __post_init__(self) -> None:
        if self.verdict is None:
            object.__setattr__(self, "verdict", "PASS" if self.gap <= self.tol else "FAIL")
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")

    @property
    def gap(self) -> float:
        """Relative gap ``|paper - exact| / |exact|`` (absolute when exact is 0)."""
        p, e = float(self.paper), float(self.exact)
        if math.isinf(p) or math.isinf(e):
            return 0.0 if p == e else math.inf
        return abs(p - e) / abs(e) if e != 0 else abs(p - e)


@dataclass(eq=False)
class CheckResult:
    """The outcome of one paper check.

    A check builds it row by row, and :meth:`write` records the files it
    writes in :attr:`artifacts`, so it is not frozen; it compares by identity.
    """

    name: str
    claim: str
    rows: list[Row] = field(default_factory=list)
    artifacts: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """True when no row FAILs (an ERRATUM is a finding, not a failure)."""
        return all(r.verdict != "FAIL" for r in self.rows) and bool(self.rows)

    @property
    def verdict(self) -> str:
        if not self.passed:
            return "FAIL"
        return "ERRATUM" if any(r.verdict == "ERRATUM" for r in self.rows) else "PASS"

    def to_dict(self) -> dict:
        d = asdict(self)
        for r, row in zip(d["rows"], self.rows):
            r["gap"] = _finite(row.gap)
            r["paper"], r["exact"] = _finite(row.paper), _finite(row.exact)
        d["passed"], d["verdict"] = self.passed, self.verdict
        return d

    def to_markdown(self) -> str:
        return format_table(self.rows)

    def write(self, out: str | Path) -> list[Path]:
        """Write ``<name>.md`` (the table) and ``<name>.json`` into directory ``out``.

        Creates ``out`` if needed, appends the paths to :attr:`artifacts` and
        returns them.

        Examples
        --------
        >>> import tempfile
        >>> with tempfile.TemporaryDirectory() as d:
        ...     paths = CheckResult("demo", "1 + 1 = 2", [Row("sum", 2.0, 2.0)]).write(d)
        ...     [p.name for p in paths]
        ['demo.md', 'demo.json']
        """
        o = Path(out)
        o.mkdir(parents=True, exist_ok=True)
        paths = [o / f"{self.name}.md", o / f"{self.name}.json"]
        paths[0].write_text(self.to_markdown() + "\n")
        paths[1].write_text(json.dumps(self.to_dict(), indent=1))
        self.artifacts += [str(p) for p in paths]
        return paths

    def finish(self, out: str | Path | None = None) -> CheckResult:
        """End of a check's ``main``: print the table, :meth:`write` it into ``out`` (if
        given), and return the result."""
        print(self.to_text())
        if out is not None:
            self.write(out)
        return self

    def to_text(self) -> str:
        lines = [f"[{self.verdict}] {self.name}: {self.claim}"]
        for r in self.rows:
            se = f" +- {r.se:.3g}" if r.se is not None else ""
            lines.append(
                f"  {r.verdict:7s} {r.claim}: paper {r.paper:.6g}, exact {r.exact:.6g}{se}, "
                f"gap {r.gap:.3g} (tol {r.tol:.3g})"
            )
            if r.note:
                lines.append(f"          {r.note}")
        return "\n".join(lines)


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _g(x) -> str:
    return "-" if x is None else f"{float(x):.6g}"


def format_table(rows: list[Row]) -> str:
    """Markdown table: claim, paper, exact, s.e., gap, tol, verdict, note."""
    out = [
        "| claim | paper/law | exact | s.e. | gap | tol | verdict | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r.claim} | {_g(r.paper)} | {_g(r.exact)} | {_g(r.se)} | {r.gap:.3g} | "
            f"{r.tol:.3g} | {r.verdict} | {r.note} |"
        )
    return "\n".join(out)


def discover() -> list[str]:
    """Names of the check modules in the ``paper_checks`` package (``check_*``)."""
    import crlb.paper.checks as paper_checks

    return sorted(
        m.name for m in pkgutil.iter_modules(paper_checks.__path__) if m.name.startswith("check_")
    )


def run_checks(
    *,
    quick: bool = True,
    names: list[str] | None = None,
    out: str | Path | None = None,
    quiet: bool = False,
) -> list[CheckResult]:
    """Run the paper checks (all, or the named ones) and return their results.

    Each check prints its table as it finishes; ``quiet`` silences that and
    every progress bar (the CLI's ``--json``). A check that raises is reported as a FAIL row naming
    the exception, so one broken check does not hide the others. ``out`` (where the checks write
    their tables) is checked before any check runs: a file or a directory that cannot be created
    raises :class:`~crlb.errors.InvalidParameterError`.
    """
    if out is not None:
        output_directory(out, param="out")
    results = []
    for name in names or discover():
        buffer = io.StringIO()
        with (
            contextlib.redirect_stdout(buffer if quiet else sys.stdout),
            silenced() if quiet else contextlib.nullcontext(),
        ):
            try:
                module = importlib.import_module(f"crlb.paper.checks.{name}")
                result = module.main(quick=quick, out=out)
            except Exception as exc:  # a crashed check is a failed check, with its reason
                result = CheckResult(
                    name,
                    "the check crashed",
                    [Row("run", 0.0, 1.0, verdict="FAIL", note=repr(exc))],
                )
                print(result.to_text())
        results.append(result)
    return results


def check_main(main: Callable[..., CheckResult], argv: Sequence[str] | None = None) -> CheckResult:
    """Command line of a check script: ``python check_x.py [--quick] [--out DIR]``.

    Use as ``if __name__ == "__main__": check_main(main)``. Parses the
    options (the description is the first line of the module docstring of
    ``main``), calls ``main(quick=..., out=...)`` and returns its result; the
    check prints its own table.
    """
    doc = getattr(sys.modules.get(main.__module__), "__doc__", None) or ""
    parser = argparse.ArgumentParser(description=doc.strip().splitlines()[0] if doc else None)
    parser.add_argument("--quick", action="store_true", help="small sizes (seconds)")
    parser.add_argument("--out", type=Path, help="write the .md and .json results into OUT")
    args = parser.parse_args(argv)
    return main(quick=args.quick, out=args.out)


def report_markdown(results: list[CheckResult], title: str = "Paper checks") -> str:
    """A Markdown report: a summary line per check, then each check's table."""
    lines = [f"# {title}", "", "| check | verdict | claim |", "|---|---|---|"]
    lines += [f"| {r.name} | {r.verdict} | {r.claim} |" for r in results]
    for r in results:
        lines += ["", f"## {r.name} ({r.verdict})", "", r.claim, "", r.to_markdown()]
    return "\n".join(lines) + "\n"


def symbolic_row(
    claim: str,
    paper: Any,
    derived: Any,
    *,
    at: Mapping | None = None,
    erratum: str | None = None,
    note: str = "",
) -> Row:
    """Compare the paper's expression with the derived one as a symbolic check row.

    Parameters
    ----------
    claim : str
        The compared quantity, in the paper's notation.
    paper, derived : sympy expression or Matrix
        The paper's statement and the derivation's result (compared by
        :func:`crlb.symbolic.compare.compare`: exact symbolic equality).
    at : dict, optional
        Sample values of the free symbols, used to show both sides as numbers
        (a matrix by the entry where they differ most, else its largest entry).
    erratum : str, optional
        Which step differs and why, when the paper is known to be wrong here:
        an unequal comparison becomes an ``ERRATUM`` row with this note
        (without it, ``FAIL``).
    note : str
        Extra evidence appended to the note.

    Returns
    -------
    Row
        ``kind="symbolic"``, ``tol=0``. Equal expressions: ``paper == exact``
        and ``PASS``.

    Raises
    ------
    crlb.errors.InvalidParameterError
        If one side is a matrix and the shapes differ.

    Examples
    --------
    >>> import sympy as sp
    >>> s = sp.Symbol("sigma", positive=True)
    >>> symbolic_row("F_INS end block", 2 / s**2, 1 / s**2, at={s: 2},
    ...              erratum="one reading only").verdict
    'ERRATUM'
    >>> symbolic_row("g of N(0, s^2)", 1 / s**2, s**-2, at={s: 2}).gap
    0.0
    """
    from crlb.symbolic.compare import compare  # sympy loads only for symbolic checks

    c = compare(claim, paper, derived, at=at)
    if c.equal:
        return Row(
            claim,
            c.derived_value,
            c.derived_value,
            tol=0.0,
            verdict="PASS",
            note=_join(f"derived: {c.derived_text}", c.where, note),
            kind="symbolic",
        )
    shown = f"paper: {c.paper_text}; derived: {c.derived_text}"
    return Row(
        claim,
        c.paper_value,
        c.derived_value,
        tol=0.0,
        verdict="ERRATUM" if erratum else "FAIL",
        note=_join(erratum or "", f"{c.where} shown" if c.where else "", shown, note),
        kind="symbolic",
    )


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)
