"""Benchmark of the mobile CRLB: block-tridiagonal recursions against dense inversion.

Scenario (synthetic blocks, built with numpy, no graphs): N = 32 cars on a 1 km
ring road, 16 per direction on two lanes each (30 mph = 13.4 m/s), range links
within 50 m (sigma 1 m), four roadside anchors seen within 40 m (sigma 3 m), a
GPS fix of 10 m per coordinate at every step (so that every prefix of F is
invertible and the dense route applies), INS 1 m/s at dt = 0.1 s (displacement
sigma 0.1 m). d = 2, so n = 64
unknowns per step.

Part 1, T = 25, 50, 100: both bounds by the recursions of
``crlb.mobile.block_tridiagonal_bounds`` against the plain dense route:
``np.linalg.inv`` of the whole (64 T x 64 T) matrix for the full bound and of
every prefix (steps 1..t, data up to t) for the causal bound. The ratio is
dense time / block time, with the largest relative difference of the two
results. For T >= 50 the causal dense time is estimated from ten evenly spaced
prefixes (t = T/10, 2T/10, ..., T; the sum over all t is integrated by the
trapezoid rule) and marked "est."; the error column then covers those prefixes.

Part 2, T = 1e3 and 1e4: the block path alone (both bounds), with the slope of
log time against log T (1 = linear, from the best of repeated runs) and the
peak resident memory of a fresh process for T = 1e4. Wall times on a shared
machine grow with its load (printed); CPU times are less sensitive.

Part 3 (``--scale``, separate): the mobile bound at scale, N = 1000 agents
(n = 2000 unknowns per step) for T steps (default 100; ``--scale-steps``):
agents uniform in a square with 5% fixed anchors, each agent moving by a
random walk of 0.01 of the link radius per step, range links (sigma 1) within
the radius of mean degree 10 (``scipy.spatial.cKDTree`` per step), INS links
of information q = 100. The per-step blocks are sparse (about 11 nonzero
2 x 2 blocks per agent row), but ``Y_t`` and ``J_t`` are dense after one
step, so the time is that of 4-5 dense ``n x n`` LAPACK calls per step; the
script prints the time per phase, the LAPACK flops and the rate against
DGEMM on the same machine.

Run ``python benchmarks/bench_mobile.py`` (5-15 minutes on 2 shared cores,
mostly the dense baseline), ``--quick`` (about 10 s), ``--no-dense`` (part 2
only, about 30 s) or ``--scale`` (part 3 only; T = 100 takes minutes and
about 7 GB: ``--scale-steps 10`` for a look).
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

# Single-threaded BLAS, before numpy loads it, so that the ratios compare one core against one core
# (a caller's explicit setting wins).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from crlb.linalg import block_tridiagonal_matrix  # noqa: E402
from crlb.mobile import block_tridiagonal_bounds  # noqa: E402

RING = 1000.0  # ring road length [m]
SPEED = 13.4  # 30 mph [m/s]
RADIUS, ANCHOR_RADIUS = 50.0, 40.0  # [m]
SIGMA_R, SIGMA_A = 1.0, 3.0  # ranging noise, vehicle-vehicle and vehicle-anchor [m]
SIGMA_GPS = 10.0  # GPS fix per coordinate [m]
SIGMA_INS, DT = 1.0, 0.1  # [m/s], [s]
ANCHORS = np.array([[0.0, -10.0], [250.0, 22.0], [500.0, -10.0], [750.0, 22.0]])  # [m]


def road_blocks(n_steps: int, n_agents: int = 32, *, rng=None) -> tuple[np.ndarray, float]:
    """Per-step range Fisher blocks (T, 2N, 2N) of the ring-road scenario, and q [1/m^2]."""
    gen = np.random.default_rng(rng)
    N = n_agents
    lane = np.arange(N) % 4
    x0 = gen.uniform(0.0, RING, N)
    y = 4.0 * lane
    v = np.where(lane < 2, SPEED, -SPEED)
    G = np.zeros((n_steps, 2, N, 2, N))
    eyeN = np.eye(N, dtype=bool)
    for s0 in range(0, n_steps, 500):
        t = np.arange(s0, min(s0 + 500, n_steps))
        x = (x0[None, :] + v[None, :] * DT * t[:, None]) % RING
        P = np.stack([x, np.broadcast_to(y, x.shape)], axis=-1)  # (c, N, 2)
        D = P[:, :, None, :] - P[:, None, :, :]
        D[..., 0] -= RING * np.round(D[..., 0] / RING)  # minimum image along the ring
        r = np.linalg.norm(D, axis=-1)
        link = (r <= RADIUS) & ~eyeN
        U = np.where(link[..., None], D / np.where(link, r, 1.0)[..., None], 0.0)
        O = np.einsum("ckma,ckmb->ckmab", U, U) / SIGMA_R**2  # (c, N, N, 2, 2)
        Da = P[:, :, None, :] - ANCHORS[None, None, :, :]
        Da[..., 0] -= RING * np.round(Da[..., 0] / RING)
        ra = np.linalg.norm(Da, axis=-1)
        seen = ra <= ANCHOR_RADIUS
        Ua = np.where(seen[..., None], Da / np.where(seen, ra, 1.0)[..., None], 0.0)
        Oa = np.einsum("ckja,ckjb->ckab", Ua, Ua) / SIGMA_A**2  # (c, N, 2, 2)
        blk = -O.transpose(0, 3, 1, 4, 2)  # (c, a, k, b, m)
        diag = O.sum(axis=2) + Oa + np.eye(2) / SIGMA_GPS**2  # (c, N, 2, 2)
        k = np.arange(N)
        blk[:, :, k, :, k] += diag.transpose(1, 0, 2, 3)
        G[t] = blk
    return G.reshape(n_steps, 2 * N, 2 * N), 1.0 / (SIGMA_INS * DT) ** 2


def _blocks_of(inv: np.ndarray, N: int) -> np.ndarray:
    idx = np.arange(N)[:, None] + N * np.arange(2)[None, :]
    return inv[idx[:, :, None], idx[:, None, :]]  # (N, 2, 2)


def dense_full(G: np.ndarray, q: float) -> np.ndarray:
    """Full bound by ``np.linalg.inv`` of the whole dense F: (T, N, 2, 2)."""
    T, n, _ = G.shape
    Finv = np.linalg.inv(block_tridiagonal_matrix(G, q).toarray())
    return np.stack(
        [_blocks_of(Finv[t * n : (t + 1) * n, t * n : (t + 1) * n], n // 2) for t in range(T)]
    )


def dense_causal_step(F: np.ndarray, n: int, t: int, q: float, T: int) -> np.ndarray:
    """Causal bound at step t (1-based): inverse of F restricted to steps 1..t, data up to t."""
    Ft = F[: t * n, : t * n].copy()
    if t < T:  # the reading between t and t + 1 is not yet available
        Ft[(t - 1) * n :, (t - 1) * n :] -= q * np.eye(n)
    return _blocks_of(np.linalg.inv(Ft)[(t - 1) * n :, (t - 1) * n :], n // 2)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def compare(T: int, *, estimate_causal: bool, rng=0) -> dict:
    G, q = road_blocks(T, rng=rng)
    n = G.shape[1]
    t0 = time.perf_counter()
    b = block_tridiagonal_bounds(G, q)
    t_block = time.perf_counter() - t0
    t0 = time.perf_counter()
    b_full = block_tridiagonal_bounds(G, q, causal=False)
    t_block_full = time.perf_counter() - t0

    t0 = time.perf_counter()
    full = dense_full(G, q)
    t_dense_full = time.perf_counter() - t0
    F = block_tridiagonal_matrix(G, q).toarray()
    stride = T // 10 if estimate_causal else 1
    steps = list(range(stride, T + 1, stride))
    times, err_c = [], 0.0
    for t in steps:
        t0 = time.perf_counter()
        c = dense_causal_step(F, n, t, q, T)
        times.append(time.perf_counter() - t0)
        err_c = max(err_c, _rel(b.causal_cov[t - 1], c))
    if estimate_causal:  # trapezoid over t = 0, stride, ..., T of the measured per-prefix times
        t_dense_causal = stride * (sum(times) - 0.5 * times[-1])
    else:
        t_dense_causal = sum(times)
    return {
        "T": T,
        "block_both_s": t_block,
        "block_full_s": t_block_full,
        "dense_full_s": t_dense_full,
        "dense_causal_s": t_dense_causal,
        "causal_estimated": estimate_causal,
        "ratio_full": t_dense_full / t_block_full,
        "ratio_both": (t_dense_full + t_dense_causal) / t_block,
        "err_full": _rel(b_full.full_cov, full),
        "err_causal": err_c,
    }


def time_block(T: int, repeats: int) -> tuple[float, float, float]:
    """First, best wall-clock and best CPU (this process, all threads) times of both bounds [s].

    The first run also pays the first touch of its (T, 64, 64) output stack,
    which in a VM can cost up to ~4 ms per MB the guest has not used before;
    the best of the repeats is the steady state.
    """
    G, q = road_blocks(T, rng=1)
    first, best, cpu = None, math.inf, math.inf
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        block_tridiagonal_bounds(G, q)
        wall = time.perf_counter() - t0
        first = wall if first is None else first
        best = min(best, wall)
        cpu = min(cpu, time.process_time() - c0)
    return first, best, cpu


def _peak_bytes() -> int:
    """Peak resident memory of this process: VmHWM (Linux), else ru_maxrss.

    ru_maxrss is not used on Linux because a child started by fork + exec
    inherits the parent's value, which would count the dense matrices of part 1.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _child(T: int) -> None:
    """Run in a fresh process: time one large case and report the peak resident memory."""
    first, t, cpu = time_block(T, 2)
    print(
        json.dumps(
            {
                "T": T,
                "first_seconds": first,
                "seconds": t,
                "cpu_seconds": cpu,
                "peak_bytes": _peak_bytes(),
            }
        )
    )


def swarm_blocks(n_agents: int, n_steps: int, *, degree: float = 10.0, rng=None):
    """Dense per-step range Fisher blocks (T, 2N, 2N) of a random swarm, 5% anchors.

    Built step by step from a KD-tree of the current positions (the stack is
    the only large array: 8 (2N)^2 T bytes).
    """
    from scipy.spatial import cKDTree

    gen = np.random.default_rng(rng)
    N = n_agents
    n_anchors = max(N // 20, 3)
    n = N + n_anchors
    radius = math.sqrt(degree / (math.pi * n))
    agents = gen.uniform(0.0, 1.0, size=(N, 2))
    anchors = gen.uniform(0.0, 1.0, size=(n_anchors, 2))
    G = np.zeros((n_steps, 2 * N, 2 * N))
    for t in range(n_steps):
        pos = np.vstack([agents, anchors])
        pairs = cKDTree(pos).query_pairs(radius, output_type="ndarray")
        k, m = pairs[:, 0], pairs[:, 1]  # k < m, anchors last: k is an agent
        keep = k < N
        k, m = k[keep], m[keep]
        u = pos[k] - pos[m]
        u /= np.linalg.norm(u, axis=1)[:, None]
        J = u[:, :, None] * u[:, None, :]  # (L, 2, 2), sigma = 1
        Gt = G[t].reshape(2, N, 2, N)
        both = m < N
        km, mm = k[both], m[both]
        for a in range(2):
            for b in range(2):
                np.add.at(Gt[a, :, b], (k, k), J[:, a, b])
                np.add.at(Gt[a, :, b], (mm, mm), J[both, a, b])
                np.add.at(Gt[a, :, b], (km, mm), -J[both, a, b])
                np.add.at(Gt[a, :, b], (mm, km), -J[both, a, b])
        agents = np.clip(agents + gen.normal(0.0, 0.01 * radius, size=agents.shape), 0.0, 1.0)
    return G, 100.0


def _part3(n_agents: int, n_steps: int) -> None:
    from crlb.linalg._kernels import _BLAS_API

    if _BLAS_API is not None:
        _BLAS_API[1](1)
    n = 2 * n_agents
    print(f"\nPart 3: mobile bound at scale, N = {n_agents} agents (n = {n}), T = {n_steps}")
    c0, t0 = time.process_time(), time.perf_counter()
    G, q = swarm_blocks(n_agents, n_steps, rng=3)
    print(f"blocks: {time.perf_counter() - t0:.1f} s wall, {time.process_time() - c0:.1f} s CPU")
    c0, t0 = time.process_time(), time.perf_counter()
    b = block_tridiagonal_bounds(G, q)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    # LAPACK flops per step: check (potrf n^3/3), two links (potrf n^3/3 + potrs 2 n^3),
    # two marginals (potrf n^3/3 + trtri n^3/3)
    flops = n_steps * n**3 * (1 / 3 + 2 * (7 / 3) + 2 * (2 / 3))
    rate = dgemm_rate(n)
    print(
        f"both bounds: {wall:.1f} s wall, {cpu:.1f} s CPU ({cpu / n_steps:.2f} s per step); "
        f"{flops / 1e12:.2f} TFlop of LAPACK: {flops / cpu / 1e9:.1f} GFLOP/s against DGEMM "
        f"{rate:.1f} GFLOP/s (n = {n}, 1 thread)"
    )
    print(
        f"peak RSS {_peak_bytes() / 2**30:.2f} GiB; localizable (full, last step): "
        f"{int(b.full_localizable[-1].sum())} of {n_agents}; load {os.getloadavg()[0]:.1f}"
    )
    print(
        f"at the same rate T = 100 would take {cpu / n_steps * 100:.0f} s CPU; "
        f"the flop floor of the exact recursions at DGEMM speed: "
        f"{flops / n_steps * 100 / rate / 1e9:.0f} s"
    )


def dgemm_rate(n: int) -> float:
    """Best-of-3 GFLOP/s (CPU time) of an n x n DGEMM through scipy's BLAS (the recursions')."""
    from scipy.linalg import blas

    A = np.random.default_rng(0).random((n, n))
    best = math.inf
    for _ in range(3):
        t0 = time.process_time()
        blas.dgemm(1.0, A, A)
        best = min(best, time.process_time() - t0)
    return 2.0 * n**3 / best / 1e9


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes (about 15 s)")
    p.add_argument("--no-dense", action="store_true", help="part 2 only (skip the dense baseline)")
    p.add_argument("--scale", action="store_true", help="part 3 only: N = 1000 agents")
    p.add_argument("--scale-steps", type=int, default=100, help="T of part 3 (default 100)")
    p.add_argument("--child", type=int, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        _child(a.child)
        return
    if a.scale:
        _part3(1000, a.scale_steps)
        return
    dense_T = (10, 20) if a.quick else (25, 50, 100)
    big_T = (200, 2000) if a.quick else (1000, 10000)

    if not a.no_dense:
        _part1(dense_T)
    _part2(big_T, a.quick)


def _part1(dense_T: tuple[int, ...]) -> None:
    print("Part 1: block-tridiagonal recursions vs dense inversion (N = 32, d = 2)")
    print(
        f"{'T':>5} {'block both':>11} {'block full':>11} {'dense full':>11} {'dense causal':>13}"
        f" {'full ratio':>11} {'both ratio':>11} {'err full':>9} {'err causal':>10}"
    )
    for T in dense_T:
        r = compare(T, estimate_causal=T >= 50)
        est = " est." if r["causal_estimated"] else ""
        print(
            f"{T:>5} {r['block_both_s']:>10.3f}s {r['block_full_s']:>10.3f}s "
            f"{r['dense_full_s']:>10.3f}s {r['dense_causal_s']:>8.2f}s{est:<4} "
            f"{r['ratio_full']:>10.1f}x {r['ratio_both']:>10.1f}x "
            f"{r['err_full']:>9.1e} {r['err_causal']:>10.1e}"
        )


def _part2(big_T: tuple[int, int], quick: bool) -> None:
    print("\nPart 2: block path alone, both bounds")
    _, t_small, cpu_small = time_block(big_T[0], 3)
    out = subprocess.run(
        [sys.executable, __file__, "--child", str(big_T[1])],
        capture_output=True,
        text=True,
        check=True,
    )
    big = json.loads(out.stdout.strip().splitlines()[-1])
    slope = math.log(big["seconds"] / t_small) / math.log(big_T[1] / big_T[0])
    cpu_slope = math.log(big["cpu_seconds"] / cpu_small) / math.log(big_T[1] / big_T[0])
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(f"T = {big_T[0]:>6}: {t_small:8.3f} s wall, {cpu_small:8.3f} s CPU (best of 3)")
    print(
        f"T = {big_T[1]:>6}: {big['seconds']:8.3f} s wall, {big['cpu_seconds']:8.3f} s CPU "
        f"(best of 2; first run {big['first_seconds']:.3f} s),\n"
        f"          peak RSS {big['peak_bytes'] / 2**30:.2f} GiB "
        "(fresh process, including the input blocks)"
    )
    print(f"slope of log time vs log T: {slope:.3f} wall, {cpu_slope:.3f} CPU (1 = linear)")
    print(f"load average: {load:.2f} on {os.cpu_count()} CPUs (wall times grow with it)")
    if not quick:
        checks = [
            ("T = 1e4 first run < 10 s", big["first_seconds"] < 10),
            ("peak < 2 GB", big["peak_bytes"] < 2 * 2**30),
            ("wall slope within 10% of 1", abs(slope - 1) <= 0.1),
            ("CPU slope within 10% of 1", abs(cpu_slope - 1) <= 0.1),
        ]
        print("targets: " + "; ".join(f"{k}: {'met' if v else 'MISSED'}" for k, v in checks))


if __name__ == "__main__":
    main()
