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

A derivation function builds its steps in a :class:`DerivationDraft` and
returns ``draft.finish(result)``: the :class:`Derivation` it returns does not
change afterwards. Comparing a derived expression with the paper's is
:func:`crlb.symbolic.compare.compare`; the paper checks turn comparisons into
table rows (:func:`crlb.paper.symbolic_row`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import sympy as sp

from crlb.errors import InvalidParameterError

__all__ = ["THEOREMS", "Derivation", "DerivationDraft", "derive", "eq"]

THEOREMS = ("separation", "anchor-law", "agent-law", "ins")
"""Names accepted by :func:`derive`."""


def eq(lhs: Any, rhs: Any) -> sp.Eq:
    """An unevaluated ``Eq`` for display (never decided to True/False by sympy)."""
    return sp.Eq(lhs, rhs, evaluate=False)


@dataclass(frozen=True, eq=False)
class Derivation:
    """A derivation: ordered steps, the result, and the identities checked.

    Built by a :class:`DerivationDraft`; read-only once returned.

    Attributes
    ----------
    theorem : str
        Registry name (``"separation"``, ``"anchor-law"``, ...).
    title : str
        One line stating what is derived.
    steps : tuple of (str, sympy object)
        Each step's description and expression (an ``Eq``, a ``Matrix``, ...).
    result : sympy object
        The final expression.
    checks : mapping of str to bool
        Identities verified during the derivation (True when they hold).
    values : mapping of str to sympy object
        Named intermediate results (for the paper checks and tests).
    seconds : float
        Wall-clock time of the derivation [s] (set by :func:`derive`).
    """

    theorem: str
    title: str
    steps: tuple[tuple[str, Any], ...] = ()
    result: Any = None
    checks: Mapping[str, bool] = dataclasses.field(default_factory=dict)
    values: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    seconds: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", tuple(self.steps))
        object.__setattr__(self, "checks", MappingProxyType(dict(self.checks)))
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))

    def __reduce__(self) -> tuple:  # the read-only mappings do not pickle: rebuild from dicts
        fields = (self.theorem, self.title, self.steps, self.result)
        return (Derivation, (*fields, dict(self.checks), dict(self.values), self.seconds))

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


class DerivationDraft:
    """A derivation being built: add steps, checks, values; then :meth:`~DerivationDraft.finish`.

    Examples
    --------
    >>> x = sp.Symbol("x")
    >>> d = DerivationDraft("demo", "A square")
    >>> y = d.add("square x", eq(sp.Symbol("y"), x**2))
    >>> d.check("y is even in x", y.rhs.subs(x, -x) == y.rhs)
    True
    >>> out = d.finish(y.rhs)
    >>> out.result, dict(out.checks), len(out.steps)
    (x**2, {'y is even in x': True}, 1)
    """

    def __init__(self, theorem: str, title: str) -> None:
        self.theorem, self.title = theorem, title
        self.steps: list[tuple[str, Any]] = []
        self.checks: dict[str, bool] = {}
        self.values: dict[str, Any] = {}

    def add(self, description: str, expr: Any) -> Any:
        """Append a step and return its expression (for chaining)."""
        self.steps.append((description, expr))
        return expr

    def check(self, name: str, holds: bool) -> bool:
        """Record a verified identity."""
        self.checks[name] = bool(holds)
        return bool(holds)

    def finish(self, result: Any) -> Derivation:
        """The finished, read-only :class:`Derivation` with ``result``."""
        return Derivation(
            self.theorem, self.title, tuple(self.steps), result, self.checks, self.values
        )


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
    return dataclasses.replace(d, seconds=time.perf_counter() - start)
