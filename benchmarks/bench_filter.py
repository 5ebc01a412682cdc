"""Benchmark of the cooperative particle filter: the paper's size on one core.

Scenario: the Section VI defaults (32 vehicles on the 100 m ring, radius 50 m,
so about 31 neighbours each and about 990 directed V2V links per step, plus
about 16 satellite links), 2000 particles per vehicle, 20 steps after a
warm-up run that compiles the numba kernel.

Reported:

1. the whole filter step (proposal, all link updates, weights, estimates,
   resampling): milliseconds per 100 ms step for all 32 vehicles together
   and the real-time factor (100 ms / compute time; target > 1);
2. the link kernel alone (:func:`crlb.vehicular.link_update`): particle-link
   updates per second;
3. the same link updates by a straightforward per-particle Python loop (the
   same formulas with the ``math`` module, over Python lists), timed on the
   first ``--loop-particles`` particles of every vehicle (64 by default) and
   scaled linearly to 2000 (the loop's cost is exactly linear in the number
   of particles); the ratio loop / kernel (target >= 20) and the largest
   difference of the two results on the particles both computed.

BLAS/OpenMP threads are set to 1 before numpy is imported; numba runs the
kernel single-threaded. Run ``python benchmarks/bench_filter.py`` (about a
minute) or ``--quick``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from crlb.vehicular import Scenario, simulate  # noqa: E402
from crlb.vehicular._filter import FilterSettings, _directed_links, link_update, run_filter  # noqa: E402

STEP = 0.1  # the broadcast interval [s]


def python_loop(px, py, links, phi, period, n_particles):
    """The link updates of the first ``n_particles`` particles by a plain Python loop."""
    px, py = px[:, :n_particles].tolist(), py[:, :n_particles].tolist()
    cols = {k: np.asarray(v).tolist() for k, v in links.items()}
    phi_l = [[row[:n_particles] for row in veh] for veh in phi.tolist()]
    inc = [[0.0] * n_particles for _ in px]
    log2pi = math.log(2.0 * math.pi)
    for l in range(len(cols["k"])):
        k, j = cols["k"][l], cols["j"][l]
        a, rho, tau = cols["alpha"][l], cols["rho"][l], cols["tau"][l]
        for i in range(n_particles):
            dx = px[k][i] - cols["mx"][l]
            if cols["wrap"][l]:
                dx -= period * round(dx / period)
            dy = py[k][i] - cols["my"][l]
            r2 = dx * dx + dy * dy + cols["mz"][l] ** 2
            v = (cols["cxx"][l] * dx * dx + 2 * cols["cxy"][l] * dx * dy
                 + cols["cyy"][l] * dy * dy) / r2  # fmt: skip
            s2 = cols["sig2"][l] + v
            s = math.sqrt(s2)
            n = cols["theta"][l] - math.sqrt(r2)
            u = n / s - s / tau
            lg = -0.5 * n * n / s2 - 0.5 * (log2pi + math.log(s2))
            if u >= 0:
                le = (-math.log(tau) + 0.5 * s2 / tau**2 - n / tau
                      + math.log1p(-0.5 * math.erfc(u / math.sqrt(2))))  # fmt: skip
            else:
                y = -u / math.sqrt(2)
                ln_erfcx = (
                    math.log(math.erfc(y)) + y * y if y < 25 else -math.log(y * math.sqrt(math.pi))
                )
                le = -math.log(2 * tau) - 0.5 * n * n / s2 + ln_erfcx
            q = a if cols["new"][l] else rho * phi_l[k][j][i] + (1 - rho) * a
            a1 = lg + math.log(q) if q > 0 else -math.inf
            a0 = le + math.log(1 - q) if q < 1 else -math.inf
            m = max(a1, a0)
            tot = m + math.log(math.exp(a1 - m) + math.exp(a0 - m))
            phi_l[k][j][i] = math.exp(a1 - tot)
            inc[k][i] += tot
    return np.array(inc)


def main(quick: bool = False, loop_particles: int = 64) -> dict:
    K = 2000
    steps = 5 if quick else 20
    sc = Scenario(n_steps=steps + 1)
    sim = simulate(sc, rng=1)
    settings = FilterSettings(n_particles=K)
    run_filter(simulate(Scenario(n_steps=2, vehicles_per_lane=1), rng=0),
               FilterSettings(n_particles=10), rng=0)  # compile  # fmt: skip

    t0 = time.perf_counter()
    res = run_filter(sim, settings, rng=2, progress=False)
    step_s = (time.perf_counter() - t0) / sim.n_steps

    # the kernel on one realistic step: broadcasts = the filter's own estimates at t = 4
    t = min(4, sim.n_steps - 1)
    links = _directed_links(sim, t, res.mean[t - 1] + sim.ins[t], res.cov[t - 1])
    links["new"] = np.zeros(len(links["k"]), dtype=bool)
    gen = np.random.default_rng(3)
    px = res.mean[t, :, 0:1] + gen.normal(0.0, 0.5, (sim.n_vehicles, K))
    py = res.mean[t, :, 1:2] + gen.normal(0.0, 0.5, (sim.n_vehicles, K))
    phi = gen.uniform(0.05, 0.95, (sim.n_vehicles, sim.n_vehicles + sim.n_satellites, K))
    n_links = len(links["k"])
    reps = 3 if quick else 10
    phi_k = phi.copy()
    inc = link_update(px, py, links, phi_k, period=sc.road_length)
    t0 = time.perf_counter()
    for _ in range(reps):
        link_update(px, py, links, phi.copy(), period=sc.road_length)
    kernel_s = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    inc_loop = python_loop(px, py, links, phi, sc.road_length, loop_particles)
    loop_s = (time.perf_counter() - t0) * K / loop_particles
    diff = float(np.max(np.abs(inc_loop - inc[:, :loop_particles])))

    out = {
        "vehicles": sim.n_vehicles,
        "particles": K,
        "directed_links_per_step": n_links,
        "step_ms": 1e3 * step_s,
        "real_time_factor": STEP / step_s,
        "kernel_ms": 1e3 * kernel_s,
        "kernel_updates_per_s": n_links * K / kernel_s,
        "python_loop_ms_scaled": 1e3 * loop_s,
        "python_loop_updates_per_s": n_links * K / loop_s,
        "speedup_vs_python_loop": loop_s / kernel_s,
        "step_speedup_vs_python_loop": loop_s / step_s,
        "max_abs_difference": diff,
        "loop_particles_timed": loop_particles,
    }
    print(f"{sim.n_vehicles} vehicles x {K} particles, {n_links} directed links per step, 1 core")
    print(f"  whole filter step : {out['step_ms']:7.1f} ms per 100 ms step  "
          f"(real-time factor {out['real_time_factor']:.2f}; target > 1)")  # fmt: skip
    print(f"  link kernel       : {out['kernel_ms']:7.1f} ms  "
          f"({out['kernel_updates_per_s'] / 1e6:.1f} M particle-link updates/s)")  # fmt: skip
    print(f"  Python loop       : {out['python_loop_ms_scaled']:7.0f} ms  "
          f"({out['python_loop_updates_per_s'] / 1e6:.2f} M updates/s; timed on "
          f"{loop_particles} particles per vehicle, scaled x{K / loop_particles:.0f})")  # fmt: skip
    print(f"  ratio loop/kernel : {out['speedup_vs_python_loop']:7.0f}x  (loop / whole step: "
          f"{out['step_speedup_vs_python_loop']:.0f}x; target >= 20); max |difference| "
          f"{diff:.1e}")  # fmt: skip
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--loop-particles", type=int, default=64)
    ap.add_argument("--json", action="store_true", help="print the numbers as JSON too")
    a = ap.parse_args()
    result = main(a.quick, a.loop_particles)
    if a.json:
        print(json.dumps(result, indent=1))
