"""Comparing the paper's expression with a derived one, exactly and at a sample point.

:func:`compare` decides whether two sympy expressions (or matrices) are equal
by ``simplify(expand(paper - derived)) == 0`` and evaluates both at a stated
sample point, so that a reader sees numbers where they differ; the result is a
:class:`Comparison`. The paper checks turn it into a table row
(:func:`crlb.paper.symbolic_row`); the symbolic layer itself knows nothing of
check tables.

>>> import sympy as sp
>>> s = sp.Symbol("sigma", positive=True)
>>> c = compare("F_INS end block", 2 / s**2, 1 / s**2, at={s: 2})
>>> c.equal, c.paper_value, c.derived_value
(False, 0.5, 0.25)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import sympy as sp

from crlb.errors import InvalidParameterError

__all__ = ["Comparison", "compare"]


@dataclass(frozen=True, eq=False)
class Comparison:
    """The outcome of :func:`compare`.

    Attributes
    ----------
    claim : str
        The compared quantity, in the paper's notation.
    paper, derived : sympy object
        The two sides as given (matrices as ``sympy.Matrix``).
    equal : bool
        Whether they are symbolically equal.
    paper_value, derived_value : float
        Both sides at the sample point (for matrices, the entry named by
        ``where``).
    where : str
        ``"entry (i, j)"`` for matrices (where they differ most, else the
        largest entry), ``""`` for scalars.
    paper_text, derived_text : str
        Both sides in one line of sympy's string form, shortened to 160
        characters.
    """

    claim: str
    paper: Any
    derived: Any
    equal: bool
    paper_value: float
    derived_value: float
    where: str
    paper_text: str
    derived_text: str


def compare(claim: str, paper: Any, derived: Any, *, at: Mapping | None = None) -> Comparison:
    """Compare the paper's expression with the derived one.

    Parameters
    ----------
    claim : str
        The compared quantity (named in errors and kept in the result).
    paper, derived : sympy expression or Matrix
        The paper's statement and the derivation's result (small expressions:
        equality is decided by ``simplify(expand(paper - derived)) == 0``).
    at : dict, optional
        Sample values of the free symbols, to show both sides as numbers.

    Returns
    -------
    Comparison

    Raises
    ------
    InvalidParameterError
        If one side is a matrix and the shapes differ.

    Examples
    --------
    >>> x = sp.Symbol("x")
    >>> c = compare("square", (x + 1) ** 2, x**2 + 2 * x + 1, at={x: 2})
    >>> c.equal, c.derived_value
    (True, 9.0)
    >>> compare("row", sp.Matrix([[1, x]]), sp.Matrix([[1, -x]]), at={x: 2}).where
    'entry (0, 1)'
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
    return Comparison(
        claim, paper, derived, equal, p_value, d_value, where, _short(paper), _short(derived)
    )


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
    """The matrix entry shown: the largest difference, else the largest entry."""
    P = [_value(e, at) for e in paper]
    D = [_value(e, at) for e in derived]
    key = [abs(d) for d in D] if equal else [abs(p - d) for p, d in zip(P, D)]
    k = max(range(len(key)), key=key.__getitem__)
    return P[k], D[k], f"entry ({k // derived.cols}, {k % derived.cols})"


def _short(x: Any, limit: int = 160) -> str:
    s = " ".join(sp.sstr(x).split())
    return s if len(s) <= limit else s[: limit - 3] + "..."
