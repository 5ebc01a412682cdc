"""Theorem 3 (scaling law for agents) and Appendix B, derived symbolically.

Claim (Theorem 3, Appendix B eqn (H)): adding N~ random agents, each measuring
the N existing agents and M anchors, the Schur complement on the existing
agents tends to

    F + (rho N~/2) ((1 - 1/(rho(N+M))) I_2N - 1/(rho(N+M)) blockdiag(11^T, 11^T)),

with a factor 1/g in Theorem 3; Appendix B gets there from
Delta11 -> N~/2 I, Delta22 -> (N+M)/2 I, Delta12 Delta22^-1 Delta21 =
(2/(N+M)) Delta12 Delta12^T and the entry limits of eqns (F)-(G).

:func:`crlb.symbolic.laws.derive_agent_law` builds Delta11, Delta12, Delta22
from a networkx graph (N = 2, M = 1, N~ = 2, angle form), takes the
expectations by sympy integration line by line, and derives the exact
expectation of the Schur complement. Findings:

* Delta11, Delta22 and eqns (F)-(G) are right, except that eqn (D) drops the
  sign of Delta12 (harmless) and eqn (G)'s third line writes
  (1/4) sin phi_k sin phi_l for c_k s_k c_l s_l = (1/4) sin 2phi_k sin 2phi_l
  ("if j = k" for "if k = l"); its limit N~/8 is right;
* the step Delta22^-1 -> 2/(N+M) I is not exact: Delta22_j is a sum of only
  K = N + M terms, correlated with Delta12. By the leverage sum rules the exact
  expectation is (K-2)/(2(K-1)) (I - J/K) per new agent: the diagonal agrees
  with eqn (H), the off-diagonal entries are -(K-2)/(2K(K-1)), not -1/(2K)
  (half of it at K = 3); with M = 0 eqn (H) is indefinite (eigenvalue
  -1/(2N) on the translation), the exact increment is PSD;
* Theorem 3's 1/g should be g (the Schur complement of g F~_G is g times that
  of F~_G);
* with a finite radius, a pair of agents that never shares a new neighbour
  gets exactly 0, while the substituted formula gives -N~/(2(N+M)) to every
  pair (rho cancels), however far apart.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from crlb.paper import CheckResult, Row, check_main, symbolic_row
from crlb.symbolic.derive import Derivation
from crlb.symbolic.laws import (
    K,
    M,
    N,
    Ntilde,
    derive_agent_law,
    exact_agent_increment,
    g,
    paper_agent_increment,
    rho,
)

NAME = "check_symbolic_agent_law"
CLAIM = "Theorem 3 / Appendix B: F~ -> F + (N~/2)((1 - 1/(N+M)) I - J/(N+M))"


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Run the check (always fast; ``quick`` is accepted for the common interface)."""
    Nn, Mm, Nt = 2, 1, 2
    d = derive_agent_law(Nn, Mm, Nt)
    angles = sorted(d.values["blocks"]["F~_G"].free_symbols, key=str)
    at = {s: sp.Rational(k + 1, 5) for k, s in enumerate(angles)}  # sample link angles
    rows = _block_rows(d, Nn, Mm, Nt, at)
    rows += _line_rows(d, Nt, at)
    rows += _increment_rows(d, Nn, Mm, Nt)
    rows += _theorem_rows(d)
    result = CheckResult(NAME, CLAIM, rows)
    if out is not None:
        result.artifacts += d.write(out, NAME)
    return result.finish()  # prints the table; the derivation holds the files


def _block_rows(d: Derivation, Nn: int, Mm: int, Nt: int, at: dict) -> list[Row]:
    """The blocks Delta11, Delta22, Delta12 against eqns (C), (D), and their expectations."""
    rows: list[Row] = []
    v = d.values
    blocks, paper = v["blocks"], v["paper blocks"]
    size = f"(N, M, N~) = ({Nn}, {Mm}, {Nt})"
    rows.append(
        symbolic_row(f"Delta11 as in Appendix B {size}", paper["Delta11"], blocks["Delta11"], at=at)
    )
    rows.append(
        symbolic_row(f"Delta22, eqn (C) {size}", paper["Delta22"], blocks["Delta22"], at=at)
    )
    rows.append(
        symbolic_row(
            f"Delta12, eqn (D) {size}",
            paper["Delta12"],
            blocks["Delta12"],
            at=at,
            erratum=(
                "eqn (D) drops the minus sign of eqn (A)'s off-diagonal block -D_R11^2 1_N "
                "(Delta12 = -(eqn D)); harmless, Delta12 enters only as Delta12 Delta22^-1 "
                "Delta21"
            ),
        )
    )
    rows.append(symbolic_row("Delta11 -> (N~/2) I_2N", Nt * sp.eye(2 * Nn) / 2, v["E[Delta11]"]))
    rows.append(
        symbolic_row(
            "Delta22 -> ((N+M)/2) I_2N~ (expectation)",
            sp.Rational(Nn + Mm, 2) * sp.eye(2 * Nt),
            v["E[Delta22]"],
        )
    )
    return rows


def _line_rows(d: Derivation, Nt: int, at: dict) -> list[Row]:
    """Eqns (F)-(G) of Appendix B: each line's limit, and the third line's identity."""
    rows: list[Row] = []
    v = d.values
    nt = sp.Integer(Nt)
    paper_lim = {"(F)": (3 * nt / 8, nt / 4), "(G1)": (0, 0), "(G2)": (nt / 8, 0), "(G3)": (0, 0)}
    names = {
        "(F)": "eqn (F)",
        "(G1)": "eqn (G) line 2",
        "(G2)": "eqn (G) line 3",
        "(G3)": "eqn (G) line 4",
    }
    for key, (desc, _, _, lim_kk, lim_kl) in v["lines"].items():
        for which, lim, pap in (
            ("k = l", lim_kk, paper_lim[key][0]),
            ("k != l", lim_kl, paper_lim[key][1]),
        ):
            note = (
                "the paper writes 'if j = k' for 'if k = l'"
                if key == "(G2)" and which == "k = l"
                else ""
            )
            rows.append(
                symbolic_row(f"{names[key]}: {desc} -> limit, {which}", pap, lim, note=note)
            )
    lhs, wrong, _ = v["cscs"]
    rows.append(
        symbolic_row(
            "eqn (G) line 3: (D_R D_I 11^T D_R D_I)(kl) = (1/4) sum sin phi_j(l) sin phi_j(k)",
            wrong,
            lhs,
            at=at,
            erratum=(
                f"c_k s_k c_l s_l = (1/4) sin(2 phi_k) sin(2 phi_l) (verified: "
                f"{d.checks['c s c s = (1/4) sin 2phi sin 2phi']}), not (1/4) sin phi_k sin "
                "phi_l; the limit N~/8 for k = l is right (E[sin^2 2phi] = E[sin^2 phi] = 1/2)"
            ),
        )
    )
    return rows


def _increment_rows(d: Derivation, Nn: int, Mm: int, Nt: int) -> list[Row]:
    """Eqn (H), the increment per new agent: the paper's algebra and the exact expectation."""
    rows: list[Row] = []
    v = d.values
    nt = sp.Integer(Nt)
    J = sp.eye(2 * Nn) + sp.diag(sp.ones(Nn, Nn), sp.ones(Nn, Nn))
    rows.append(
        symbolic_row(
            "Delta12 Delta12^T -> (N~/4)(blockdiag(11^T, 11^T) + I_2N)",
            nt / 4 * J,
            v["E[Delta12 Delta12^T]"],
        )
    )
    rows.append(
        symbolic_row(
            "eqn (H) from Delta22^-1 -> 2/(N+M) I (the paper's algebra), per new agent",
            paper_agent_increment(Nn).subs(K, Nn + Mm),
            v["paper step"],
        )
    )
    diag_p, off_p = paper_agent_increment()
    c = exact_agent_increment()
    at_k = {K: Nn + Mm}
    rows.append(
        symbolic_row(
            "eqn (H) diagonal entry per new agent (exact expectation, K = N + M)",
            diag_p,
            c * (1 - 1 / K),
            at=at_k,
            note="exact: leverage sum rule sum_k h_kk = 2, so E[h_kk] = 2/K",
        )
    )
    rows.append(
        symbolic_row(
            "eqn (H) off-diagonal entry per new agent, -1/(2(N+M)) (exact expectation)",
            off_p,
            -c / K,
            at=at_k,
            erratum=(
                "Delta22^-1 -> 2/(N+M) I ignores that Delta22_j sums only K = N + M terms, "
                "correlated with Delta12. Exactly, E[h_kl u_k u_l^T] = (K-2)/(2K(K-1)) I for "
                "k != l (sum rule sum_l h_kl u_k.u_l = 1, exchangeability, rotation "
                "invariance), so the entry is -(K-2)/(2K(K-1)): the paper's -1/(2K) is its "
                "first order in 1/K; shown at K = 3 (Monte Carlo confirms: "
                "tests/test_symbolic_laws.py)"
            ),
        )
    )
    lam_paper, lam_exact = v["translation"]
    rows.append(
        symbolic_row(
            "eqn (H) eigenvalue on the common translation (1; 0), per new agent",
            lam_paper,
            lam_exact,
            at={N: 3, M: 0},
            erratum=(
                "at M = 0 (no anchors) eqn (H) gives (M-1)/(2(N+M)) = -1/(2N) < 0: an "
                "indefinite Fisher increment, impossible for a Schur complement; the exact "
                "value M (N+M-2)/(2(N+M)(N+M-1)) is 0 (links to agents cannot fix a common "
                "translation); shown at N = 3, M = 0"
            ),
        )
    )
    return rows


def _theorem_rows(d: Derivation) -> list[Row]:
    """Theorem 3 itself: the scale g (not 1/g), and the finite-radius substitution."""
    rows: list[Row] = []
    v = d.values
    X = sp.Symbol("X")
    F = sp.Symbol("F")
    rows.append(
        symbolic_row(
            "Theorem 3: F~ = F + (1/g) (rho N~/2)(...)",
            F + X / g,
            F + g * X,
            at={F: 1, X: 1, g: 2},
            erratum=(
                "the Schur complement of g F~_G is g times the Schur complement of F~_G "
                f"(verified: {d.checks['Schur(g F~_G) = g Schur(F~_G)']}), so the increment "
                "X = (rho N~/2)(...) scales with g, not 1/g (shown at g = 2, X = 1)"
            ),
        )
    )
    S = v["finite radius"]
    rows.append(
        symbolic_row(
            "finite radius: (x_k, x_l) entry for agents that never share a new neighbour",
            -(rho * Ntilde / 2) / (rho * (N + M)),
            S[0, 2],
            at={rho: sp.Rational(1, 10), Ntilde: 20, N: 3, M: 1},
            erratum=(
                "a new agent adds nothing to pairs it does not link to (exactly 0 in its "
                "Schur complement, derived for a new agent linked to agents 1, 2 and an anchor, "
                "not agent 3); the substitution N -> rho(N+M), N~ -> rho N~ gives every pair "
                "-N~/(2(N+M)) (rho cancels), however far apart: the dense 11^T block does not "
                "survive a finite radius (shown at N~ = 20, N = 3, M = 1)"
            ),
        )
    )
    return rows


if __name__ == "__main__":  # pragma: no cover
    check_main(main)
