"""Benchmark of the mobile CRLB under a motion model: crlb.motion vs dense inversion.

Scenario: the ring road of ``bench_mobile.py`` (N = 32 cars, range links
within 50 m, roadside anchors, a 10 m GPS fix per coordinate at every step),
with nearly-constant-velocity states (``q = 1 m^2/s^3``, ``dt = 0.1 s``) and
INS velocity readings of 1 m/s per coordinate: ``s = 4`` per car in 2-D, so
``N s = 128`` unknowns per step.

Part 1, T = 10, 25, 50: both bounds (positions and velocities) by
``crlb.motion.motion_block_bounds`` against ``np.linalg.inv`` of the dense
``(128 T x 128 T)`` Fisher matrix, assembled here from the definition (full
bound), and of every prefix (steps 1..t, data up to t) for the causal bound
(T <= 25; at T = 50 from five evenly spaced prefixes, trapezoid rule, marked
"est."). The ratio is dense time / recursion time, with the largest relative
difference of the two results (positions and velocities).

Part 2, T = 1e3 and 1e4: the recursions alone, both bounds, wall and CPU
time and the peak resident memory of a fresh process at T = 1e4 (the target:
under 20 s of CPU time, printed as met or MISSED), and the CPU time per step.
One BLAS thread, forced before numpy loads whatever the environment says (a
2-core machine shared with other jobs gains nothing from threads at n = 128).
Wall times grow with the machine's load (printed); so, less, do CPU times.

Run ``python benchmarks/bench_motion.py`` (3-6 minutes on 2 shared cores),
``--quick`` (about 30 s) or ``--no-dense`` (part 2 only).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

# One BLAS thread, whatever the caller's environment says (the target is about one core's CPU
# time); set before numpy loads, and inherited by the T = 1e4 child process.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_mobile import _peak_bytes, road_blocks  # noqa: E402

from crlb.motion import constant_velocity, motion_block_bounds  # noqa: E402

Q_ACC, DT, SIGMA_INS = 1.0, 0.1, 1.0  # [m^2/s^3], [s], [m/s]
N_AGENTS = 32


def model():
    return constant_velocity(Q_ACC, DT, 2, sigma_ins=SIGMA_INS)


def dense_fisher(G: np.ndarray, m) -> np.ndarray:
    """F of steps 1..T (agent-major state per step: [p_x, p_y, v_x, v_y] of car 0, ...)."""
    T, N = G.shape[0], G.shape[1] // 2
    eye = np.eye(N)
    A, W = np.kron(eye, m.A), np.kron(eye, np.linalg.inv(m.Q))
    S = np.kron(eye, m.step_information)
    n = 4 * N
    pos = np.array([k * 4 + a for a in range(2) for k in range(N)])  # [x_1..x_N, y_1..y_N]
    F = np.zeros((T * n, T * n))
    AtW, AtWA = A.T @ W, A.T @ W @ A
    for t in range(T):
        b = slice(t * n, (t + 1) * n)
        F[b, b] += S
        F[np.ix_(t * n + pos, t * n + pos)] += G[t]
        if t + 1 < T:
            c = slice((t + 1) * n, (t + 2) * n)
            F[b, b] += AtWA
            F[c, c] += W
            F[b, c] -= AtW
            F[c, b] -= AtW.T
    return F


def _agent_blocks(C: np.ndarray, N: int, offset: int) -> np.ndarray:
    """(N, 2, 2) blocks of one step's covariance: offset 0 positions, 2 velocities."""
    idx = np.arange(N)[:, None] * 4 + offset + np.arange(2)[None, :]
    return C[idx[:, :, None], idx[:, None, :]]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def compare(T: int, *, estimate_causal: bool) -> dict:
    G, _ = road_blocks(T, N_AGENTS, rng=0)
    m = model()
    t0 = time.perf_counter()
    b = motion_block_bounds(G, m)
    t_both = time.perf_counter() - t0
    t0 = time.perf_counter()
    motion_block_bounds(G, m, causal=False)
    t_full = time.perf_counter() - t0

    n = 4 * N_AGENTS
    t0 = time.perf_counter()
    F = dense_fisher(G, m)
    Finv = np.linalg.inv(F)
    t_dense_full = time.perf_counter() - t0
    err_f = 0.0
    for t in range(T):
        blk = Finv[t * n : (t + 1) * n, t * n : (t + 1) * n]
        err_f = max(err_f, _rel(b.full_cov[t], _agent_blocks(blk, N_AGENTS, 0)))
        err_f = max(err_f, _rel(b.full_velocity_cov[t], _agent_blocks(blk, N_AGENTS, 2)))
    del Finv
    stride = max(T // 5, 1) if estimate_causal else 1
    times, err_c = [], 0.0
    for t in range(stride, T + 1, stride):
        t0 = time.perf_counter()
        Ft = dense_fisher(G[:t], m)
        blk = np.linalg.inv(Ft)[(t - 1) * n :, (t - 1) * n :]
        times.append(time.perf_counter() - t0)
        err_c = max(err_c, _rel(b.causal_cov[t - 1], _agent_blocks(blk, N_AGENTS, 0)))
        err_c = max(err_c, _rel(b.causal_velocity_cov[t - 1], _agent_blocks(blk, N_AGENTS, 2)))
    t_dense_causal = stride * (sum(times) - 0.5 * times[-1]) if estimate_causal else sum(times)
    return {
        "T": T,
        "motion_both_s": t_both,
        "motion_full_s": t_full,
        "dense_full_s": t_dense_full,
        "dense_causal_s": t_dense_causal,
        "causal_estimated": estimate_causal,
        "ratio_full": t_dense_full / t_full,
        "ratio_both": (t_dense_full + t_dense_causal) / t_both,
        "err_full": err_f,
        "err_causal": err_c,
    }


def time_motion(T: int, repeats: int) -> tuple[float, float, float]:
    """First, best wall-clock and best CPU times of both bounds [s]."""
    G, _ = road_blocks(T, N_AGENTS, rng=1)
    m = model()
    first, best, cpu = None, math.inf, math.inf
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        motion_block_bounds(G, m)
        wall = time.perf_counter() - t0
        first = wall if first is None else first
        best = min(best, wall)
        cpu = min(cpu, time.process_time() - c0)
    return first, best, cpu


def _child(T: int) -> None:
    _, t, cpu = time_motion(T, 1)
    print(json.dumps({"T": T, "seconds": t, "cpu_seconds": cpu, "peak_bytes": _peak_bytes()}))


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes (about 30 s)")
    p.add_argument("--no-dense", action="store_true", help="part 2 only")
    p.add_argument("--child", type=int, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        _child(a.child)
        return
    if not a.no_dense:
        _part1((5, 10) if a.quick else (10, 25, 50))
    _part2((100, 1000) if a.quick else (1000, 10000), a.quick)


def _part1(dense_T: tuple[int, ...]) -> None:
    print("Part 1: crlb.motion recursions vs dense inversion (N = 32, NCV, s = 4, d = 2)")
    print(
        f"{'T':>5} {'rec both':>10} {'rec full':>10} {'dense full':>11} {'dense causal':>13}"
        f" {'full ratio':>11} {'both ratio':>11} {'err full':>9} {'err causal':>10}"
    )
    for T in dense_T:
        r = compare(T, estimate_causal=T >= 50)
        est = " est." if r["causal_estimated"] else ""
        print(
            f"{T:>5} {r['motion_both_s']:>9.3f}s {r['motion_full_s']:>9.3f}s "
            f"{r['dense_full_s']:>10.3f}s {r['dense_causal_s']:>8.2f}s{est:<4} "
            f"{r['ratio_full']:>10.1f}x {r['ratio_both']:>10.1f}x "
            f"{r['err_full']:>9.1e} {r['err_causal']:>10.1e}",
            flush=True,
        )


def _part2(big_T: tuple[int, int], quick: bool) -> None:
    print("\nPart 2: the recursions alone, both bounds (positions and velocities)")
    _, t_small, cpu_small = time_motion(big_T[0], 2)
    out = subprocess.run(
        [sys.executable, __file__, "--child", str(big_T[1])],
        capture_output=True,
        text=True,
        check=True,
    )
    big = json.loads(out.stdout.strip().splitlines()[-1])
    slope = math.log(big["cpu_seconds"] / cpu_small) / math.log(big_T[1] / big_T[0])
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(
        f"T = {big_T[0]:>6}: {t_small:8.3f} s wall, {cpu_small:8.3f} s CPU (best of 2), "
        f"{cpu_small / big_T[0] * 1e3:.3f} ms CPU per step"
    )
    print(
        f"T = {big_T[1]:>6}: {big['seconds']:8.3f} s wall, {big['cpu_seconds']:8.3f} s CPU, "
        f"{big['cpu_seconds'] / big_T[1] * 1e3:.3f} ms CPU per step, "
        f"peak RSS {big['peak_bytes'] / 2**30:.2f} GiB (fresh process, with the input blocks)"
    )
    print(f"slope of log CPU time vs log T: {slope:.3f} (1 = linear)")
    threads = os.environ["OPENBLAS_NUM_THREADS"]
    print(
        f"load average: {load:.2f} on {os.cpu_count()} CPUs (wall times grow with it); "
        f"OPENBLAS_NUM_THREADS={threads}"
    )
    if not quick:
        ok = big["cpu_seconds"] < 20
        print(f"target: T = 1e4, both bounds < 20 s (CPU): {'met' if ok else 'MISSED'}")


if __name__ == "__main__":
    main()
