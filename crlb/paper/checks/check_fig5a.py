r"""Check of Fig. 5(a): ``1/g(p_NOISE)`` against ``sigma^2 / alpha`` for two NLOS models.

Claims (Section V, text around Fig. 5). With ``p_LOS = N(0, sigma^2)`` and
``p_NLOS`` either the ex-Gaussian (``N(0, sigma^2)`` plus an ``Exp`` excess of
mean ``tau``) or a positive-mean Gaussian of the same mean and variance
(``N(tau, sigma^2 + tau^2)``):

1. ``sigma^2 / alpha`` "seems to be a good approximation of the behavior at
   higher values of alpha";
2. "at lower alpha values, sigma^2/alpha would be worse off given that we are
   completely discarding the NLOS measurements. However, the ex-gaussian
   curve performs better given that we make use of the noise statistics".

The paper does not give the NLOS parameters of Fig. 5. This script uses
``sigma = 1`` and ``tau = 1, 3, 5`` (``tau = 3`` as the reference) and
reports every claim for each ``tau``. Numbers come from
:func:`crlb.los_nlos_information` (quadrature in log space).

How the claims are read:

* "good approximation" = within 10% of ``1/g``; "higher alpha" = ``alpha =
  0.9`` (and the note gives ``alpha_10``, the smallest alpha above which the
  10% holds everywhere);
* "worse off at lower alpha" = ``1/g < sigma^2/alpha`` at ``alpha = 0.2``
  (the note gives the crossing ``alpha_c``); "the ex-gaussian performs better"
  is also checked against the Gaussian NLOS of equal mean and variance.

``sigma^2/alpha`` is the bound with oracle LOS labels when the NLOS readings
are discarded; it is not an upper bound on ``1/g``: above ``alpha_c`` the
mixture's ``1/g`` is larger (not knowing which readings are LOS costs more
than the NLOS readings bring). The rows say so with numbers.

Run ``python paper_checks/check_fig5a.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from crlb.information import los_nlos_information
from crlb.noise import Gaussian, paper_mixture
from crlb.paper import CheckResult, Row, check_main

SIGMA = 1.0
TAUS = (1.0, 3.0, 5.0)
TOL = 0.10  # "good approximation": within 10% (brief of issue 3)


def nlos_models(tau: float, sigma: float = SIGMA) -> dict[str, object]:
    """The two NLOS densities of Fig. 5(a): ex-Gaussian and the Gaussian of equal mean, var."""
    return {
        "ex-Gaussian": paper_mixture(0.0, sigma, tau=tau),
        "Gaussian": paper_mixture(0.0, sigma, tau=tau, nlos="gaussian"),
    }


def curves(tau: float, alpha: np.ndarray) -> dict[str, np.ndarray]:
    """``1/g`` along ``alpha`` for both NLOS models [m^2]."""
    los = Gaussian(SIGMA)
    return {k: 1.0 / los_nlos_information(alpha, los, m) for k, m in nlos_models(tau).items()}


def _alpha_10(alpha, inv_g) -> float:
    gap = np.abs(SIGMA**2 / alpha - inv_g) / inv_g
    bad = np.flatnonzero(gap > TOL)
    return float(alpha[bad[-1] + 1]) if bad.size else float(alpha[0])


def _crossing(alpha, inv_g) -> float:
    above = np.flatnonzero(inv_g > SIGMA**2 / alpha)
    return float(alpha[above[0]]) if above.size else math.nan


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Compute both sides of the Fig. 5(a) claims; print and return the table.

    Parameters
    ----------
    quick : bool
        Coarser alpha grid for ``alpha_10`` and ``alpha_c`` (1e-3 vs 2.5e-4).
    out : path, optional
        Directory for ``check_fig5a.md`` and ``.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    step = 1e-3 if quick else 2.5e-4
    alpha = np.arange(step, 1.0 + step / 2, step)
    rows: list[Row] = []
    for tau in TAUS:
        c = curves(tau, alpha)
        at = {a: int(np.argmin(np.abs(alpha - a))) for a in (0.2, 0.9)}
        for name, inv_g in c.items():
            i = at[0.9]
            a10 = _alpha_10(alpha, inv_g)
            close = abs(SIGMA**2 / alpha[i] - inv_g[i]) <= TOL * inv_g[i]
            rows.append(
                Row(
                    f"sigma^2/alpha ~ 1/g at alpha = 0.9 ({name} NLOS, tau = {tau:g})",
                    SIGMA**2 / alpha[i],
                    float(inv_g[i]),
                    tol=TOL,
                    verdict="PASS" if close else "ERRATUM",
                    note=f"within 10% for alpha >= alpha_10 = {a10:.3f}"
                    + ("" if close else "; 'higher alpha' must mean alpha >= alpha_10 here"),
                )
            )
        ex, gm = c["ex-Gaussian"], c["Gaussian"]
        i = at[0.2]
        below = bool(ex[i] < SIGMA**2 / alpha[i])
        rows.append(
            Row(
                f"1/g < sigma^2/alpha at alpha = 0.2 (ex-Gaussian NLOS, tau = {tau:g})",
                SIGMA**2 / alpha[i],
                float(ex[i]),
                tol=math.inf,
                verdict="PASS" if below else "ERRATUM",
                note=f"inequality claim; 1/g > sigma^2/alpha above alpha_c = "
                f"{_crossing(alpha, ex):.3f}, so sigma^2/alpha is not an upper bound; the "
                f"Gaussian NLOS of equal moments has 1/g = {gm[i]:.4g} here (alpha_c = "
                f"{_crossing(alpha, gm):.3f})",
            )
        )
        inner = alpha < 1.0
        diff = (ex - gm)[inner]
        j = int(np.argmax(diff))
        rows.append(
            Row(
                f"ex-Gaussian 1/g below the equal-moment Gaussian's for 0 < alpha < 1 "
                f"(tau = {tau:g})",
                float(gm[inner][j]),
                float(ex[inner][j]),
                tol=math.inf,
                verdict="PASS" if diff.max() < 0 else "ERRATUM",
                note=f"closest at alpha = {alpha[inner][j]:.3f}; at alpha -> 0: "
                f"{ex[0]:.4g} vs {gm[0]:.4g} ~ sigma^2 + tau^2 (a Gaussian has the least "
                "information for its variance)",
            )
        )
    result = CheckResult(
        name="check_fig5a",
        claim="Fig. 5(a): sigma^2/alpha approximates 1/g at high alpha; the ex-Gaussian does "
        "better at low alpha",
        rows=rows,
    )
    return result.finish(out)


if __name__ == "__main__":
    check_main(main)
