"""Theorem 2 (scaling law for anchors) and Appendix A, derived symbolically.

Claim (Theorem 2): adding M~ random anchors to a network with F = g F_G,

    Trace(F~^-1) = (1/g) sum_i 1 / (lambda_i + rho M~ / 2),   rho = pi R^2,

with lambda_i the eigenvalues of F_G; the proof sketch states
F~ -> F + (rho M~/2) I_2N, and Appendix A derives
sum_i [[D_Ri^2, D_Ri D_Ii], [D_Ri D_Ii, D_Ii^2]] -> (M'/2) I_2N from
E[cos^2] = E[sin^2] = 1/2, E[cos sin] = 0, writes F = (1/g) [E^T D E ...]
and defines rho = pi R^2 / A.

:func:`crlb.symbolic.laws.derive_anchor_law` builds the increment from a
networkx graph in angle form, takes its expectation by sympy integration, and
derives the neighbour probability pi R^2 / A. Findings: Theorem 2's
rho = pi R^2 holds only for a unit-area field (Appendix A's pi R^2/A is the
neighbour probability); Appendix A's F = (1/g) F_G contradicts Theorem 1
(F = g F_G, as Weiss et al.'s 1/sigma^2 is g of a Gaussian); the sketch's
F~ -> F + (rho M~/2) I drops g (with F = g F_G the increment is g rho M~/2 I,
which is what the theorem's 1/g needs). The law is a limit of the matrix: the
expected trace has a Jensen gap, relative 1/M~ to first order, infinite mean
for M~ = 2.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from crlb.paper import CheckResult, Row, check_main, symbolic_row
from crlb.symbolic.derive import Derivation
from crlb.symbolic.laws import A, Mtilde, R, angle_moment, derive_anchor_law, g, rho

NAME = "check_symbolic_anchor_law"
CLAIM = "Theorem 2: tr(F~^-1) = (1/g) sum 1/(lambda_i + rho M~/2), rho = pi R^2"


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Run the check (always fast; ``quick`` is accepted for the common interface)."""
    d = derive_anchor_law(n_agents=2, n_new=2)
    result = CheckResult(NAME, CLAIM, _appendix_rows(d) + _rho_rows(d) + _trace_rows(d))
    if out is not None:
        result.artifacts += d.write(out, NAME)
    return result.finish()  # prints the table; the derivation holds the files


def _appendix_rows(d: Derivation) -> list[Row]:
    """Appendix A: the angle moments, the increment of F_G and its expectation."""
    rows: list[Row] = []
    for (a, b), name, paper in (
        ((2, 0), "E[cos^2 phi] = 1/2", sp.Rational(1, 2)),
        ((0, 2), "E[sin^2 phi] = 1/2", sp.Rational(1, 2)),
        ((1, 1), "E[cos phi sin phi] = 0", 0),
    ):
        rows.append(
            symbolic_row(f"Appendix A: {name}, phi ~ U(0, 2 pi)", paper, angle_moment(a, b))
        )
    rows.append(
        symbolic_row(
            "Appendix A: increment of F_G = sum_i [[D_Ri^2, D_Ri D_Ii], [D_Ri D_Ii, D_Ii^2]] "
            "(N = 2, M' = 2, from the graph)",
            d.values["paper increment"],
            d.values["increment"],
            at={
                s: sp.Rational(k + 1, 4)
                for k, s in enumerate(sorted(d.values["increment"].free_symbols, key=str))
            },
        )
    )
    rows.append(
        symbolic_row(
            "Appendix A: E[increment] = (M'/2) I_2N (N = 2, M' = 2)",
            sp.eye(4),
            d.values["E[increment]"],
        )
    )
    return rows


def _rho_rows(d: Derivation) -> list[Row]:
    """rho as Theorem 2 prints it and as Appendix A derives it; the scale g of F."""
    rows: list[Row] = []
    at = {R: 1, A: 4, Mtilde: 10, g: 2}
    frac = d.values["neighbour fraction"]
    rows.append(
        symbolic_row(
            "Theorem 2: rho = pi R^2 (rho M~ = mean number of new anchor neighbours)",
            sp.pi * R**2,
            frac,
            at=at,
            erratum=(
                "the probability that a uniform anchor in a field of area A is within R of an "
                "agent is pi R^2 / A (integrated in polar coordinates); Appendix A defines rho "
                "that way. Theorem 2's rho = pi R^2 holds only for A = 1 (or with M~ a density "
                "per m^2); shown at R = 1, A = 4"
            ),
        )
    )
    rows.append(symbolic_row("Appendix A: rho = pi R^2 / A", sp.pi * R**2 / A, frac, at=at))
    FG = sp.Matrix(sp.MatrixSymbol("F_G", 2, 2))
    rows.append(
        symbolic_row(
            "Appendix A: F = (1/g) [[E1^T D_R^2 E1, ...]] = F_G / g",
            FG / g,
            g * FG,
            at={g: 2, **{FG[i, j]: 1 + i + j for i in range(2) for j in range(2)}},
            erratum=(
                "Theorem 1 gives F = g F_G (for N(0, sigma^2), g = 1/sigma^2: Weiss et al.'s "
                "1/sigma^2 is g, not 1/g); the matrix of a symbolic 2x2 F_G is shown at g = 2"
            ),
        )
    )
    return rows


def _trace_rows(d: Derivation) -> list[Row]:
    """Theorem 2's trace, the proof sketch's scale, and the large-M~ (Jensen gap) limit."""
    rows: list[Row] = []
    c = rho * Mtilde / 2
    a, b, e = sp.symbols("a b e", real=True)
    S = sp.Matrix([[a, b], [b, e]])
    derived = (g * (S + c * sp.eye(2))).inv().trace()
    paper = sum(1 / (lam + c) for lam in S.eigenvals(multiple=True)) / g
    rows.append(
        symbolic_row(
            "Theorem 2: tr(F~^-1) = (1/g) sum_i 1/(lambda_i(F_G) + rho M~/2), F~ = g(F_G + "
            "rho M~/2 I) (generic symmetric 2x2 F_G)",
            sp.cancel(sp.together(paper)),
            sp.cancel(derived),
            at={a: 3, b: 1, e: 2, rho: sp.Rational(1, 10), Mtilde: 20, g: 2},
        )
    )
    F = sp.Symbol("F")
    rows.append(
        symbolic_row(
            "proof sketch of Theorem 2: F~ -> F + (rho M~/2) I",
            F + c,
            F + g * c,
            at={F: 1, rho: sp.Rational(1, 10), Mtilde: 20, g: 2},
            erratum=(
                "with F = g F_G the new links add g (rho M~/2) I; the sketch's F + (rho M~/2) I "
                "with 'lambda_i the eigenvalues of F' is Theorem 2 only for g = 1 (the theorem "
                "itself, with lambda_i of F_G and the factor 1/g, is right)"
            ),
        )
    )
    gap = 1 / Mtilde
    rows.append(
        symbolic_row(
            "Theorem 2 is a large-M~ limit: relative Jensen gap of E tr(F~^-1) -> 0",
            0,
            sp.limit(gap, Mtilde, sp.oo),
            note=(
                "one agent, no other links: tr = 4 M~/(M~^2 - |Z|^2), E|Z|^2 = M~, so "
                "E tr = (4/M~)(1 + 1/M~ + ...): relative gap 1/M~; for M~ = 2 the mean is "
                f"{d.values['E tr, M~ = 2']} (integral of 1/sin^2)"
            ),
        )
    )
    return rows


if __name__ == "__main__":  # pragma: no cover
    check_main(main)
