"""Benchmark: a 200-point curve g(alpha) of the LOS/NLOS mixture (Fig. 5(a)).

Package: ``crlb.information.los_nlos_information`` (shared Gauss-Legendre nodes,
log-space, broadcast over alpha). Baseline: a loop of ``scipy.integrate.quad``
calls, one per alpha, on the naive integrand
:math:`(\\alpha p_L' + (1-\\alpha) p_N')^2 / (\\alpha p_L + (1-\\alpha) p_N)`.
Both are checked against mpmath (30 digits) quadrature of the sympy-derived
integrand (``crlb.symbolic.noise``) at a few alphas.

Run: ``python benchmarks/bench_information.py [--points 200] [--tau 5] [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import math
import time

import mpmath as mp
import numpy as np
from scipy import integrate
from scipy.special import erfc

from crlb.information import los_nlos_information
from crlb.noise import ExGaussian, Gaussian
from crlb.symbolic.noise import numeric_integrands


def naive_integrand(x: float, a: float, sigma: float, tau: float) -> float:
    """The paper's mixture integrand written directly from the densities."""
    p_l = math.exp(-0.5 * (x / sigma) ** 2) / (math.sqrt(2 * math.pi) * sigma)
    dp_l = -x / sigma**2 * p_l
    e = math.exp(0.5 * (sigma / tau) ** 2 - x / tau)
    u = x / sigma - sigma / tau
    p_n = e * 0.5 * erfc(-u / math.sqrt(2)) / tau
    dp_n = -p_n / tau + e * math.exp(-0.5 * u * u) / (math.sqrt(2 * math.pi) * sigma * tau)
    p = a * p_l + (1 - a) * p_n
    return (a * dp_l + (1 - a) * dp_n) ** 2 / p


def baseline(alphas: np.ndarray, sigma: float, tau: float) -> np.ndarray:
    # The naive form is 0/0 where p underflows (beyond ~38 sigma on the left, and on
    # the right beyond ~38 sigma at alpha = 1 or ~700 tau otherwise), so the baseline
    # integrates over a finite range that covers all the mass.
    out = np.empty(len(alphas))
    for i, a in enumerate(alphas):
        lo, hi = -30 * sigma, 30 * sigma + (0.0 if a == 1 else 45 * tau)
        pts = sorted({0.0, sigma, 3 * sigma, 10 * sigma, tau, 5 * tau, 20 * tau} - {lo, hi})
        pts = [x for x in pts if lo < x < hi]
        out[i] = integrate.quad(
            naive_integrand, lo, hi, args=(a, sigma, tau), points=pts, epsrel=1e-10, limit=200
        )[0]
    return out


def reference(a: float, sigma: float, tau: float) -> float:
    f = numeric_integrands("mpmath").g_integrand
    with mp.workdps(30):
        # mpf arguments: with floats, sigma**2/tau**2 would be rounded in double first.
        a, sigma, tau = mp.mpf(a), mp.mpf(sigma), mp.mpf(tau)
        pts = [-mp.inf, *(k * sigma for k in (-10, -3, -1, 0, 1, 3, 10)), 5 * tau, 20 * tau, mp.inf]
        return float(mp.quad(lambda x: f(x, a, sigma, tau), sorted(set(pts))))


def best_time(fun, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(points: int = 200, tau: float = 5.0, sigma: float = 1.0, repeat: int = 5) -> None:
    los, nlos = Gaussian(sigma), ExGaussian(sigma, tau=tau)
    alphas = np.linspace(0.0, 1.0, points)
    t_pkg = best_time(lambda: los_nlos_information(alphas, los, nlos), repeat)
    t_pkg_d = best_time(lambda: los_nlos_information(alphas, los, nlos, derivative=True), repeat)
    print(f"{points}-point alpha curve, sigma={sigma}, tau={tau}")
    print(f"  crlb los_nlos_information      : {t_pkg * 1e3:8.2f} ms")
    print(f"  crlb with dg/dalpha            : {t_pkg_d * 1e3:8.2f} ms")
    check = np.array([0.0, 0.1, 0.5, 0.9, 0.99])
    ref = np.array([reference(float(a), sigma, tau) for a in check])
    err_pkg = np.abs(los_nlos_information(check, los, nlos) / ref - 1)
    try:
        t_base = best_time(lambda: baseline(alphas, sigma, tau), max(1, repeat // 2))
        err_base = np.abs(baseline(check, sigma, tau) / ref - 1)
    except (OverflowError, ZeroDivisionError) as exc:  # the naive form at extreme tau/sigma
        t_base, err_base = math.nan, np.array([math.nan])
        print(f"  baseline failed: {type(exc).__name__}: {exc}")
    print(f"  baseline: {points} scipy quad calls : {t_base * 1e3:8.2f} ms")
    print(f"  speed-up (baseline / crlb)     : {t_base / t_pkg:8.1f}x")
    print(f"  accuracy vs mpmath at alpha={check.tolist()}:")
    print(f"    crlb     max rel error {err_pkg.max():.1e}")
    print(f"    baseline max rel error {err_base.max():.1e}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200, help="number of alphas")
    parser.add_argument("--tau", type=float, default=5.0, help="NLOS exponential mean")
    parser.add_argument("--sigma", type=float, default=1.0, help="Gaussian standard deviation")
    parser.add_argument("--repeat", type=int, default=5, help="timing repetitions (best of)")
    args = parser.parse_args()
    main(args.points, args.tau, args.sigma, args.repeat)
