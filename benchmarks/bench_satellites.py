"""Satellite propagation benchmark: vectorized almanac positions against a scalar loop.

Run ``python benchmarks/bench_satellites.py`` (``--quick`` for a small run). One
run prints the time to compute ECEF positions of the 24 nominal GPS satellites
at T times (the paper's road scenario needs a few hundred 100 ms steps; a
sweep over masks or epochs needs many more) with :func:`crlb.gnss.positions`,
against a plain baseline: the IS-GPS-200 algorithm written with ``math`` for
one satellite at one time, called in a double loop. The two must agree to 1 mm.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from crlb.gnss import MU, OMEGA_E, gps_nominal, positions


def scalar_position(alm, k: int, week: int, tow: float) -> tuple[float, float, float]:
    """The plain baseline: one satellite, one time, Python floats."""
    a = float(alm.sqrt_a[k]) ** 2
    e = float(alm.e[k])
    tk = (week - int(alm.week[k])) * 604800.0 + tow - float(alm.toa[k])
    m = float(alm.m0[k]) + math.sqrt(MU / a**3) * tk
    E = m
    for _ in range(50):
        step = (E - e * math.sin(E) - m) / (1.0 - e * math.cos(E))
        E -= step
        if abs(step) < 1e-12:
            break
    nu = math.atan2(math.sqrt(1 - e * e) * math.sin(E), math.cos(E) - e)
    u = nu + float(alm.omega[k])
    r = a * (1 - e * math.cos(E))
    node = float(alm.omega0[k]) + (float(alm.omega_dot[k]) - OMEGA_E) * tk
    node -= OMEGA_E * float(alm.toa[k])
    x, y = r * math.cos(u), r * math.sin(u)
    ci, si = math.cos(float(alm.i[k])), math.sin(float(alm.i[k]))
    return (x * math.cos(node) - y * ci * math.sin(node),
            x * math.sin(node) + y * ci * math.cos(node), y * si)  # fmt: skip


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(quick: bool = False) -> None:
    alm = gps_nominal()
    sizes = (100, 1000) if quick else (100, 1000, 10_000, 100_000)
    print(f"{'T':>8} {'crlb [s]':>10} {'loop [s]':>10} {'ratio':>8}")
    for n_times in sizes:
        tows = 568800.0 + 0.1 * np.arange(n_times)
        t_vec = best_of(lambda tows=tows: positions(alm, 703, tows), 3)
        n_loop = min(n_times, 1000)
        sub = tows[:n_loop]
        t_loop = best_of(
            lambda sub=sub: [[scalar_position(alm, k, 703, t) for k in range(len(alm))]
                             for t in sub], 1)  # fmt: skip
        t_loop *= n_times / n_loop  # linear in T
        ref = np.array([[scalar_position(alm, k, 703, t) for k in range(len(alm))] for t in sub])
        err = np.max(np.abs(positions(alm, 703, sub) - ref))
        if err > 1e-3:
            raise SystemExit(f"vectorized and loop positions differ by {err:.3g} m")
        note = "" if n_loop == n_times else f"  (loop timed on {n_loop}, scaled)"
        print(f"{n_times:>8} {t_vec:>10.4f} {t_loop:>10.4f} {t_loop / t_vec:>7.0f}x{note}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    main(parser.parse_args().quick)
