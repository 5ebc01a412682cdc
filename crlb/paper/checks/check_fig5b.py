r"""Check of Fig. 5(b): ``g'(alpha) = dg/dalpha`` for the Gaussian / ex-Gaussian mixture.

Claims (Section V, text around Fig. 5): "the differential change in g(.)
varies sharply at lower values and higher values of alpha. This suggests that
at lower values of alpha, even a small fraction of LOS measurements can
significantly help and at higher alpha a small fraction of NLOS can
significantly hurt."

NLOS parameters are not given in the paper: ``sigma = 1``, ``tau = 1, 3, 5``
(as in ``check_fig5a``). What this script computes:

1. ``g'(alpha)`` three independent ways: :func:`crlb.los_nlos_information`
   (``derivative=True``, quadrature in log space); the integral over n of
   the sympy-derived integrand ``d/dalpha (p'^2/p)``
   (:func:`crlb.symbolic.noise.numeric_integrands`, scipy ``quad``); and
   central finite differences of ``g``. The end values are the closed forms
   of :func:`crlb.symbolic.noise.alpha_derivative_limit`:
   ``g'(0) = 0`` and ``g'(1) = 2 tau^2 / sigma^4``.
2. The claim, read three ways:

   * literally, ``|g'|`` is large at both ends: ``g`` is convex in alpha
     (Fisher information is convex in the density), so ``g'`` is
     non-decreasing: it is smallest at ``alpha = 0``, where it is exactly
     0, and largest at ``alpha = 1``;
   * ``g'`` "varies sharply" = ``g''`` is large at both ends, compared with
     mid-range (``g''(0.01)`` and ``g''(0.99)`` against ``g''(0.5)``, by
     finite differences of ``g'``; "sharply" = more than twice);
   * "a small fraction helps/hurts significantly" = the relative sensitivity
     of the bound, ``|d ln(1/g) / dalpha| = g'/g``, is larger at the ends than
     at ``alpha = 0.5``.

Run ``python paper_checks/check_fig5b.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.integrate import quad

from crlb.information import los_nlos_information
from crlb.noise import ExGaussian, Gaussian
from crlb.paper import CheckResult, Row, check_main
from crlb.symbolic.noise import alpha_derivative_limit, numeric_integrands, sigma, tau

SIGMA = 1.0
TAUS = (1.0, 3.0, 5.0)
ENDS = (0.01, 0.99)  # "lower" and "higher" alpha
READINGS = (ENDS[0], 0.5, ENDS[1])  # low, mid-range and high alpha of the readings
SHARP = 2.0  # "varies sharply": g'' more than twice its mid-range value (stated reading)
FD_H = 1e-4  # central-difference step in alpha


def symbolic_dg(a: float, tau_: float, sigma_: float = SIGMA) -> float:
    r"""``g'(alpha)`` by quadrature of the sympy integrand over ``n`` (0 < alpha < 1).

    The lambdified closed form gives 0/0 where both densities underflow, so
    the range is ``[-12 sigma, 12 sigma + 40 tau]``: beyond it the integrand
    is below ``e^-72`` (Gaussian side) and ``e^-40`` relative (exponential
    tail), far under the 1e-9 tolerance used here.
    """
    f = numeric_integrands().dg_integrand
    hi = 12.0 * sigma_ + 40.0 * tau_
    pts = [0.0, tau_, 3.0 * tau_, 10.0 * tau_]
    val, _ = quad(
        lambda n: f(n, a, sigma_, tau_),
        -12.0 * sigma_,
        hi,
        points=pts,
        limit=400,
        epsabs=1e-13,
        epsrel=1e-11,
    )
    return float(val)


def _end_values(tau_: float, *, symbolic: bool) -> tuple[float, float]:
    """``g'(0)`` and ``g'(1)``: sympy's closed forms, or (quick) their known values 0 and
    ``2 tau^2 / sigma^4`` (derived in :func:`crlb.symbolic.noise.alpha_derivative_limit`;
    the sympy derivation takes ~10 s, so only the full run repeats it)."""
    if not symbolic:
        return 0.0, 2.0 * tau_**2 / SIGMA**4
    subs = {sigma: SIGMA, tau: tau_}
    return (
        float(alpha_derivative_limit(0).subs(subs)),
        float(alpha_derivative_limit(1).subs(subs)),
    )


def dg_curve(alphas: np.ndarray, tau_: float) -> tuple[np.ndarray, np.ndarray]:
    """``g`` and ``g'`` along ``alphas`` (quadrature of crlb.information)."""
    return los_nlos_information(
        alphas, Gaussian(SIGMA), ExGaussian(SIGMA, tau=tau_), derivative=True
    )


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Compute both sides of the Fig. 5(b) claims; print and return the table.

    Parameters
    ----------
    quick : bool
        Fewer alpha points for the three-way comparison of ``g'``.
    out : path, optional
        Directory for ``check_fig5b.md`` and ``.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    test_alphas = (0.01, 0.5, 0.99) if quick else (0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99)
    rows: list[Row] = []
    for t in TAUS:
        rows += _derivative_rows(t, np.asarray(test_alphas))
        end_rows, end1 = _end_rows(t, quick)
        rows += end_rows
        rows += _curvature_rows(t)
        rows += _sensitivity_rows(t, end1)
    result = CheckResult(
        name="check_fig5b",
        claim="Fig. 5(b): g'(alpha) varies sharply at low and high alpha (small LOS fraction "
        "helps at low alpha, small NLOS fraction hurts at high alpha)",
        rows=rows,
    )
    return result.finish(out)


def _derivative_rows(t: float, a: np.ndarray) -> list[Row]:
    """g'(alpha) at ``a``: the quadrature against the sympy integrand and central differences."""
    rows: list[Row] = []
    los, nlos = Gaussian(SIGMA), ExGaussian(SIGMA, tau=t)
    _, dg = dg_curve(a, t)
    sym = np.array([symbolic_dg(x, t) for x in a])
    gp = los_nlos_information(a + FD_H, los, nlos)
    gm = los_nlos_information(a - FD_H, los, nlos)
    fd = (gp - gm) / (2 * FD_H)
    # error model of central differences: h^2 |g'''| / 6 (g''' from second differences
    # of the quadrature g' with step 10 h) plus rounding 1e-15 g / h; tolerance twice it
    _, d3 = dg_curve(np.concatenate([a - 10 * FD_H, a + 10 * FD_H]), t)
    g3 = np.abs(d3[a.size :] - 2 * dg + d3[: a.size]) / (10 * FD_H) ** 2
    fd_err = 2 * (FD_H**2 * g3 / 6 + 1e-15 / FD_H) / np.abs(dg)
    k = int(np.argmax(np.abs(dg - sym) / np.abs(sym)))
    rows.append(
        Row(
            f"g'(alpha): crlb quadrature vs sympy integrand (worst alpha = {a[k]:g}, tau = {t:g})",
            float(sym[k]),
            float(dg[k]),
            tol=1e-9,  # both are 1e-11-accurate quadratures of the same integral
            note="independent routes: log-space quadrature vs the lambdified closed form",
        )
    )
    k = int(np.argmax(np.abs(dg - fd) / np.abs(fd) / fd_err))
    rows.append(
        Row(
            f"g'(alpha): quadrature vs central differences of g, h = {FD_H:g} "
            f"(worst alpha = {a[k]:g}, tau = {t:g})",
            float(fd[k]),
            float(dg[k]),
            tol=float(fd_err[k]),
            note="tolerance = 2 (h^2 |g'''| / 6 + 1e-15 / h) / g', the central-difference "
            f"error, with |g'''| ~ {g3[k]:.3g} from the quadrature g'",
        )
    )
    return rows


def _end_rows(t: float, quick: bool) -> tuple[list[Row], float]:
    """g'(0) = 0 and g'(1) = 2 tau^2 / sigma^4, and the literal reading; also g'(1)."""
    rows: list[Row] = []
    end0, end1 = _end_values(t, symbolic=not quick)
    _, dg_ends = dg_curve(np.array([0.0, 1.0]), t)
    rows.append(
        Row(
            f"g'(0) = 0 (closed form) vs quadrature (tau = {t:g})",
            float(dg_ends[0]),
            end0,
            tol=1e-12,  # absolute (exact value 0): quadrature of an exact derivative
        )
    )
    rows.append(
        Row(
            f"g'(1) = 2 tau^2 / sigma^4 (closed form) vs quadrature (tau = {t:g})",
            float(dg_ends[1]),
            end1,
            tol=1e-9,
        )
    )
    # literal reading: |g'| large at both ends
    rows.append(
        Row(
            f"literal: |g'| largest at low alpha as at high alpha (tau = {t:g})",
            end1,
            float(dg_ends[0]),
            tol=0.5,
            verdict="ERRATUM",
            note="g is convex in alpha, so g' is non-decreasing: g'(0) = 0 exactly "
            f"(second order: a small LOS fraction changes g by g''(0) alpha^2 / 2), while "
            f"g'(1) = 2 tau^2/sigma^4 = {end1:g}. Corrected: g' is largest at alpha = 1 only; "
            "what is large at low alpha (for tau >> sigma) is g''",
        )
    )
    return rows, end1


def _curvature_rows(t: float) -> list[Row]:
    """The curvature reading: g'' near the ends against g''(0.5)."""
    rows: list[Row] = []
    pts = np.array(READINGS)
    _, dgp = dg_curve(pts + FD_H, t)
    _, dgm = dg_curve(pts - FD_H, t)
    g2 = (dgp - dgm) / (2 * FD_H)
    for label, i in (("low", 0), ("high", 2)):
        ratio = g2[i] / g2[1]
        sharp = ratio > SHARP
        rows.append(
            Row(
                f"g' varies sharply at {label} alpha: g''({pts[i]:g}) vs g''(0.5) (tau = {t:g})",
                float(g2[1]),
                float(g2[i]),
                tol=math.inf,
                verdict="PASS" if sharp else "ERRATUM",
                note=f"ratio {ratio:.3g} ({'>' if sharp else '<='} {SHARP:g}: "
                f"{'sharp' if sharp else 'not sharp for this tau'})",
            )
        )
    return rows


def _sensitivity_rows(t: float, end1: float) -> list[Row]:
    """The sensitivity reading: g'/g near the ends against mid-range."""
    rows: list[Row] = []
    pts = np.array(READINGS)
    g3, dg3 = dg_curve(pts, t)
    sens = dg3 / g3
    _, dg_tail = dg_curve(np.array([1.0 - 1e-6, 1.0 - 1e-12]), t)
    tail = (
        f"; g'(1 - 1e-6) = {dg_tail[0]:.3g}, g'(1 - 1e-12) = {dg_tail[1]:.3g} vs g'(1) = "
        f"{end1:g}: the limit is approached only as the NLOS tail beats the Gaussian one "
        "beyond n ~ sigma sqrt(2 ln(1/(1 - alpha))), i.e. slower than any power of 1 - alpha"
    )
    for label, i, what in (("low", 0, "LOS helps"), ("high", 2, "NLOS hurts")):
        more = sens[i] > sens[1]
        rows.append(
            Row(
                f"a small fraction of {what} most at {label} alpha: g'/g at {pts[i]:g} vs "
                f"0.5 (tau = {t:g})",
                float(sens[1]),
                float(sens[i]),
                tol=math.inf,
                verdict="PASS" if more else "ERRATUM",
                note=f"relative change of the bound 1/g per unit alpha; ratio "
                f"{sens[i] / sens[1]:.3g}"
                + (
                    tail
                    if label == "high"
                    else ""
                    if more
                    else "; corrected: at low alpha a small LOS fraction helps the bound "
                    "less than at mid-range (g'(0) = 0)"
                ),
            )
        )
    return rows


if __name__ == "__main__":
    check_main(main)
