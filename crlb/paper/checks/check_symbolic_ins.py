"""The mobile theorem's F_INS (Appendix C), derived symbolically.

Claim (mobile theorem and Appendix C): with INS readings
s_t(m) = u_t(m) - u_{t-1}(m) + w_t(m), w ~ N(0, sigma_INS^2), the Fisher matrix
is F = g F_G + (1/sigma_INS^2) F_INS, where F_G is block diagonal over time and
F_INS has 2/sigma_INS^2 on every diagonal entry and -1/sigma_INS^2 on the
first off-diagonal blocks.

:func:`crlb.symbolic.ins.derive_ins` derives F_INS from the Gaussian
log-likelihood of the readings (score outer product with E[w] = 0,
E[w^2] = sigma^2 and independence; the Hessian route agrees). Findings:

* the first and last diagonal blocks are 1/sigma^2, not 2/sigma^2 (the end
  steps are in one reading only); interior blocks 2/sigma^2 and the
  off-diagonal -1/sigma^2 are right;
* Appendix C's F_INS is positive definite, so it would localize the agents
  from the INS alone; the derived F_INS has the common translation of every
  step in its null space;
* F_INS already holds 1/sigma^2, so the theorem's (1/sigma_INS^2) F_INS counts
  it twice (2/sigma^4, in 1/m^4);
* sigma is the noise of a displacement: sigma = sigma_INS dt when the paper's
  sigma_INS = 1 m/s is a velocity noise.

The derived matrix is also compared with the numeric
:func:`crlb.mobile.ins_information` when that module is available.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np
import sympy as sp

from crlb.paper import CheckResult, Row, check_main, symbolic_row
from crlb.symbolic.ins import derive_ins, sigma

NAME = "check_symbolic_ins"
CLAIM = "Mobile theorem: F = g F_G + F_INS / sigma_INS^2, F_INS = 2/sigma^2 on the diagonal"


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Run the check (always fast; ``quick`` is accepted for the common interface)."""
    result = CheckResult(NAME, CLAIM)
    rows = result.rows
    T, Nn, d = 3, 2, 2
    der = derive_ins(T, Nn, d)
    F, paper = der.values["F_INS"], der.values["paper"]
    n = Nn * d
    at = {sigma: 2}
    rows.append(
        symbolic_row(
            "Appendix C: F_INS = -E[Hessian] = E[score score^T] (derived both ways)",
            der.values["hessian"],
            F,
            at=at,
        )
    )
    rows.append(
        symbolic_row(
            "Appendix C: F_INS diagonal at t = 1 (and t = T)",
            paper[0, 0],
            F[0, 0],
            at=at,
            erratum=(
                "the first and last steps are in one reading each (s_2, resp. s_T), so their "
                "diagonal blocks are 1/sigma^2; 2/sigma^2 only for 1 < t < T (shown at sigma = 2)"
            ),
        )
    )
    rows.append(symbolic_row("Appendix C: F_INS diagonal, 1 < t < T", paper[n, n], F[n, n], at=at))
    rows.append(symbolic_row("Appendix C: F_INS (u_t, u_{t-1}) entry", paper[n, 0], F[n, 0], at=at))
    rows.append(
        symbolic_row(
            "Appendix C: full F_INS (T = 3, N = 2, d = 2)",
            paper,
            F,
            at=at,
            erratum="differs exactly in the end blocks (see the diagonal rows)",
        )
    )
    lam_paper = min(
        der.values["paper block"].eigenvals(multiple=True), key=lambda e: float(e.subs(sigma, 1))
    )
    block = sp.Matrix(T, T, lambda i, j: F[i * n, j * n])
    lam = min(block.eigenvals(multiple=True), key=lambda e: float(e.subs(sigma, 1)))
    rows.append(
        symbolic_row(
            "smallest eigenvalue of F_INS (one coordinate, T = 3)",
            lam_paper,
            lam,
            at=at,
            erratum=(
                "Appendix C's F_INS is positive definite ((2 - sqrt 2)/sigma^2 > 0), so INS "
                "readings alone would give a finite CRLB; the derived F_INS = L_T / sigma^2 "
                "(L_T the path-graph Laplacian) has the common translation in its null space"
            ),
        )
    )
    rows.append(
        symbolic_row(
            "mobile theorem: the INS term (1/sigma_INS^2) F_INS, entry (t, t) for 1 < t < T",
            paper[n, n] / sigma**2,
            F[n, n],
            at=at,
            erratum=(
                "Appendix C's F_INS already holds 1/sigma_INS^2, so the theorem's factor "
                "1/sigma_INS^2 counts it twice: 2/sigma^4 [1/m^4] instead of 2/sigma^2 [1/m^2]; "
                "also sigma is a displacement noise, sigma = sigma_INS dt for sigma_INS in m/s"
            ),
        )
    )
    rows.extend(_numeric_rows(F, T, Nn, d))
    if out is not None:
        result.artifacts += der.write(out, NAME)
    return result.finish()  # prints the table; the derivation holds the files


def _numeric_rows(F: sp.Matrix, T: int, Nn: int, d: int) -> list[Row]:
    """Compare with crlb.mobile.ins_information, when that module exists."""
    try:
        mobile = importlib.import_module("crlb.mobile")
    except ImportError:  # pragma: no cover - the numeric mobile module is optional here
        return []
    if not hasattr(mobile, "ins_information"):  # pragma: no cover
        return []
    s = 0.37
    numeric = mobile.ins_information(Nn, T, s, dim=d)
    numeric = numeric.toarray() if hasattr(numeric, "toarray") else np.asarray(numeric)
    exact = np.array(F.subs(sigma, s).evalf(), dtype=float)
    gap = float(np.abs(numeric - exact).max() / np.abs(exact).max())
    # Both sides are exact up to rounding: 1e-14 relative covers the float64 evaluation.
    return [
        Row(
            "crlb.mobile.ins_information = derived F_INS (sigma = 0.37 m, T = 3, N = 2, d = 2)",
            float(np.abs(numeric).max()),
            float(np.abs(exact).max()),
            tol=1e-14,
            verdict="PASS" if gap <= 1e-14 else "FAIL",
            note=f"max relative entry difference {gap:.2e}",
            kind="symbolic",
        )
    ]


if __name__ == "__main__":  # pragma: no cover
    check_main(main)
