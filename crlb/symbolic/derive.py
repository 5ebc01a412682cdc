"""Derivations as printable step lists, and the registry behind ``crlb derive``.

A :class:`Derivation` is what the symbolic layer returns when it proves one of
the paper's results: an ordered list of ``(description, sympy expression)``
steps, the final result, and the identities it verified on the way (each a
name and a bool). Print it with :meth:`Derivation.text` (sympy's pretty
printer) or :meth:`Derivation.latex`:

>>> d = derive("ins", n_steps=2, dim=1)
>>> d.theorem, all(d.checks.values())
('ins', True)
>>> print(d.steps[-1][0])
Appendix C's F_INS, as written: 2/sigma^2 on every diagonal block

:func:`symbolic_row` turns a comparison of the paper's expression with the
derived one into a :class:`crlb.paper.Row` of kind ``"symbolic"``: exact
symbolic equality gives gap 0; otherwise both sides are evaluated at a stated
sample point and the row is an ``ERRATUM`` (with the note saying which step
differs) or a ``FAIL``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import sympy as sp

from crlb.errors import InvalidParameterError
from crlb.paper import Row

__all__ = ["THEOREMS", "Derivation", "derive", "eq", "symbolic_row"]

THEOREMS = ("separation", "anchor-law", "agent-law", "ins")
"""Names accepted by :func:`derive`."""


def eq(lhs: Any, rhs: Any) -> sp.Eq:
    """An unevaluated ``Eq`` for display (never decided to True/False by sympy)."""
    return sp.Eq(lhs, rhs, evaluate=False)


@dataclass
class Derivation:
    """A derivation: ordered steps, the result, and the identities checked.

    Attributes
    ----------
    theorem : str
        Registry name (``"separation"``, ``"anchor-law"``, ...).
    title : str
        One line stating what is derived.
    steps : list of (str, sympy object)
        Each step's description and expression (an ``Eq``, a ``Matrix``, ...).
    result : sympy object
        The final expression.
    checks : dict of str to bool
        Identities verified during the derivation (True when they hold).
    values : dict of str to sympy object
        Named intermediate results (for the paper checks and tests).
    seconds : float
        Wall-clock time of the derivation [s] (set by :func:`derive`).
    """

    theorem: str
    title: str
    steps: list[tuple[str, Any]] = field(default_factory=list)
    result: Any = None
    checks: dict[str, bool] = field(default_factory=dict)
    values: dict[str, Any] = field(default_factory=dict)
    seconds: float = 0.0

    def add(self, description: str, expr: Any) -> Any:
        """Append a step and return its expression (for chaining)."""
        self.steps.append((description, expr))
        return expr

    def check(self, name: str, holds: bool) -> bool:
        """Record a verified identity."""
        self.checks[name] = bool(holds)
        return bool(holds)

    def text(self, *, use_unicode: bool = True, wrap_line: bool = False) -> str:
        """The steps, numbered, each expression pretty-printed by sympy."""
        lines = [f"{self.title}", ""]
        for i, (desc, expr) in enumerate(self.steps, 1):
            lines.append(f"{i}. {desc}")
            if expr is not None:
                pretty = sp.pretty(expr, use_unicode=use_unicode, wrap_line=wrap_line)
                lines += ["    " + s for s in pretty.splitlines()]
            lines.append("")
        if self.checks:
            lines.append(
                "Verified: "
                + ", ".join(f"{k} [{'ok' if v else 'FAILS'}]" for k, v in self.checks.items())
            )
        return "\n".join(lines).rstrip() + "\n"

    def latex(self) -> str:
        """The steps as a LaTeX ``enumerate`` list (one display equation per step)."""
        out = [f"% {self.title}", r"\begin{enumerate}"]
        for desc, expr in self.steps:
            out.append(rf"\item {_latex_text(desc)}")
            if expr is not None:
                out.append(r"\[ " + sp.latex(expr) + r" \]")
        out.append(r"\end{enumerate}")
        return "\n".join(out) + "\n"

    def write(self, out: str | Path, name: str) -> list[str]:
        """Write ``name.txt`` (ASCII pretty print) and ``name.tex`` into directory ``out``.

        Returns the paths written.
        """
        path = Path(out)
        path.mkdir(parents=True, exist_ok=True)
        text, tex = path / f"{name}.txt", path / f"{name}.tex"
        text.write_text(self.text(use_unicode=False))
        tex.write_text(self.latex())
        return [str(text), str(tex)]

    def __str__(self) -> str:
        return self.text()


_LATEX_TEXT = {
    "\\": r"\textbackslash{}",
    "_": r"\_",
    "^": r"\^{}",
    "&": r"\&",
    "%": r"\%",
    "#": r"\#",
    "~": r"\textasciitilde{}",
    "$": r"\$",
    "{": r"\{",
    "}": r"\}",
}


def _latex_text(s: str) -> str:
    """Escape a description for LaTeX text mode (one pass, so escapes are not re-escaped)."""
    return "".join(_LATEX_TEXT.get(ch, ch) for ch in s)


def _registry() -> dict[str, Callable[..., Derivation]]:
    from crlb.symbolic import ins, laws, separation

    return {
        "separation": separation.derive_separation,
        "anchor-law": laws.derive_anchor_law,
        "agent-law": laws.derive_agent_law,
        "ins": ins.derive_ins,
    }


def derive(theorem: str, **options: Any) -> Derivation:
    """Derive one of the paper's results symbolically.

    Parameters
    ----------
    theorem : {"separation", "anchor-law", "agent-law", "ins"}
        ``separation``: Theorem 1, ``F = g(p) F_G`` from the log-likelihood
        (:func:`crlb.symbolic.separation.derive_separation`); ``anchor-law``:
        Theorem 2 / Appendix A (:func:`crlb.symbolic.laws.derive_anchor_law`);
        ``agent-law``: Theorem 3 / Appendix B
        (:func:`crlb.symbolic.laws.derive_agent_law`); ``ins``: the mobile
        theorem's ``F_INS`` / Appendix C (:func:`crlb.symbolic.ins.derive_ins`).
    **options
        Passed to the derivation function (sizes such as ``n_links``).

    Returns
    -------
    Derivation
        With ``seconds`` set to the time the derivation took.

    Raises
    ------
    InvalidParameterError
        If ``theorem`` is not one of :data:`THEOREMS`.

    Examples
    --------
    >>> d = derive("separation")
    >>> d.result
    g*F_G
    >>> derive("theorem-4")
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: unknown theorem 'theorem-4'; known: separation, \
anchor-law, agent-law, ins
    """
    if theorem not in THEOREMS:
        raise InvalidParameterError(f"unknown theorem {theorem!r}; known: {', '.join(THEOREMS)}")
    start = time.perf_counter()
    d = _registry()[theorem](**options)
    d.seconds = time.perf_counter() - start
    return d


def _is_zero(x: Any) -> bool:
    if isinstance(x, sp.MatrixBase):
        return all(_is_zero(e) for e in x)
    x = sp.sympify(x)
    if x == 0:
        return True
    return sp.simplify(sp.expand(x)) == 0


def _value(x: Any, at: Mapping) -> float:
    return float(sp.N(sp.sympify(x).subs(dict(at))))


def _entry(paper: sp.MatrixBase, derived: sp.MatrixBase, at: Mapping, equal: bool):
    """The matrix entry shown in a row: the largest difference, else the largest entry."""
    P = [_value(e, at) for e in paper]
    D = [_value(e, at) for e in derived]
    key = [abs(d) for d in D] if equal else [abs(p - d) for p, d in zip(P, D)]
    k = max(range(len(key)), key=key.__getitem__)
    return P[k], D[k], f"entry ({k // derived.cols}, {k % derived.cols})"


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
        The paper's statement and the derivation's result (small expressions:
        equality is decided by ``simplify(expand(paper - derived)) == 0``).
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
    crlb.paper.Row
        ``kind="symbolic"``, ``tol=0``. Equal expressions: ``paper == exact``
        and ``PASS``.

    Examples
    --------
    >>> s = sp.Symbol("sigma", positive=True)
    >>> symbolic_row("F_INS end block", 2 / s**2, 1 / s**2, at={s: 2},
    ...              erratum="one reading only").verdict
    'ERRATUM'
    >>> symbolic_row("g of N(0, s^2)", 1 / s**2, s**-2, at={s: 2}).gap
    0.0
    """
    at = {} if at is None else at
    if isinstance(paper, sp.MatrixBase) or isinstance(derived, sp.MatrixBase):
        paper, derived = sp.Matrix(paper), sp.Matrix(derived)
        if paper.shape != derived.shape:
            raise InvalidParameterError(
                f"{claim}: the paper's matrix is {paper.shape}, the derived one {derived.shape}"
            )
        equal = _is_zero(paper - derived)
        p_value, d_value, where = _entry(paper, derived, at, equal)
    else:
        equal = _is_zero(sp.sympify(paper) - sp.sympify(derived))
        p_value, d_value, where = _value(paper, at), _value(derived, at), ""
    if equal:
        return Row(
            claim,
            d_value,
            d_value,
            tol=0.0,
            verdict="PASS",
            note=_join(f"derived: {_short(derived)}", where, note),
            kind="symbolic",
        )
    shown = f"paper: {_short(paper)}; derived: {_short(derived)}"
    return Row(
        claim,
        p_value,
        d_value,
        tol=0.0,
        verdict="ERRATUM" if erratum else "FAIL",
        note=_join(erratum or "", f"{where} shown" if where else "", shown, note),
        kind="symbolic",
    )


def _short(x: Any, limit: int = 160) -> str:
    s = " ".join(sp.sstr(x).split())
    return s if len(s) <= limit else s[: limit - 3] + "..."


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)
