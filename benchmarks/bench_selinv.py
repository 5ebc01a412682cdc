"""Benchmark of crlb.linalg: per-agent CRLB blocks of a large sparse Fisher matrix.

Test matrices: N agents uniform in the unit square, range links within the
radius of mean degree 10 (``cKDTree.query_pairs``), 5% of the agents with one
anchor range (d = 2). Such networks always contain a few isolated or
single-link agents, so F is singular in a handful of directions; the engine
flags them and the timings include that work.

Prints, for N = 1e3, 4e3, 1e4, 1e5 (``--quick``: 1e3, 4e3): the time of each
stage (input checks, ordering, symbolic analysis, numeric factorization,
selected inversion, null vectors), nnz(L), the largest front, the peak
resident memory (each size runs in its own process), the time of
``numpy.linalg.inv`` of the dense F (measured for N <= 2000, extrapolated as
N^3 from N = 2000 beyond, unless ``--dense-max`` is raised) and the ratio.
The numba compile time (cold cache) and cache load time (CPU seconds) are
reported apart, for a small problem and for one above the size up to which the
ordering and symbolic kernels run interpreted.

Run: ``python benchmarks/bench_selinv.py [--quick] [--dense-max N]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _generator():
    """``random_geometric_fisher`` from the test module (one definition of the test matrices)."""
    spec = importlib.util.spec_from_file_location(
        "test_selinv", HERE.parent / "tests" / "linalg" / "test_selinv.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.random_geometric_fisher


def run_one(N: int, repeats: int, dense: bool) -> dict:
    from crlb.linalg._selinv import _inverse_diagonal_blocks

    gen = _generator()
    Fw, bw, _ = gen(50, 2, rng=0)  # warm-up: load (or compile) the numba cache
    _inverse_diagonal_blocks(Fw, bw, method="sparse")
    F, blocks, _ = gen(N, 2, degree=10.0, anchor_frac=0.05, rng=12345)
    out = {"N": N, "n": F.shape[0], "nnzF": int(F.nnz)}
    best = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        cov, ok, sym = _inverse_diagonal_blocks(F, blocks, method="sparse")
        total = time.perf_counter() - t0
        if best is None or total < best["total"]:
            best = dict(sym.times, total=total)
    out.update(best)
    out["nnzL"] = sym.nnz_l
    out["supernodes"] = int(sym.sn_fc.size)
    ns, nr = sym.sn_ns.astype(float), np.diff(sym.sn_rptr).astype(float)
    out["max_front"] = int((ns + nr).max())
    out["gflop"] = float(2 * np.sum(ns**3 / 3 + ns**2 * nr + ns * nr**2) / 1e9)
    out["not_identifiable"] = int((~ok).sum())
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if dense:
        # F is exactly singular (isolated agents): time the inverse of F + 1e-9 I (same cost)
        A = F.toarray()
        t0 = time.perf_counter()
        np.linalg.inv(A + 1e-9 * np.eye(A.shape[0]))
        out["dense_inv"] = time.perf_counter() - t0
        if N <= 1000:  # accuracy: pseudo-inverse blocks from an eigendecomposition
            w, U = np.linalg.eigh(A)
            keep = w > 1e-12 * w.max()
            Ur = U[:, keep]
            Z = (Ur / w[keep]) @ Ur.T
            ref = Z[blocks[:, :, None], blocks[:, None, :]]
            err = np.linalg.norm(cov - ref, axis=(1, 2)) / np.linalg.norm(ref, axis=(1, 2))
            out["max_rel_err_identifiable"] = float(err[ok].max())
            touch = np.linalg.norm(U[:, ~keep][blocks], axis=(1, 2)) > 1e-6
            out["mask_matches_eigh"] = bool(np.array_equal(ok, ~touch))
    return out


def compile_times() -> dict:
    """CPU seconds of a first call with an empty numba cache (compilation) and of a warm
    one (cache load), fresh processes: on a small problem (the ordering and symbolic
    kernels run interpreted, nothing but the factorization compiles) and on one of
    1600 blocks (everything compiles)."""
    code = (
        "import sys, time, numpy as np, scipy.sparse as sp\n"
        "t=time.process_time()\n"
        "from crlb.linalg import inverse_diagonal_blocks\n"
        "k=int(sys.argv[1])\n"
        "T=sp.diags([-np.ones(k-1), 4.1*np.ones(k), -np.ones(k-1)], [-1, 0, 1])\n"
        "F=sp.csr_array(sp.kron(sp.identity(k), T) - sp.kron(sp.diags([np.ones(k-1)]*2, [-1, 1]),"
        " sp.identity(k)))\n"
        "inverse_diagonal_blocks(F, np.arange(k*k)[:,None], method='sparse')\n"
        "print(time.process_time()-t)\n"
    )
    res = {}
    for size, k in (("small", 3), ("large", 40)):
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            for label in ("compile_cold_cache", "load_warm_cache"):
                r = subprocess.run(
                    [sys.executable, "-c", code, str(k)], env=env, capture_output=True, text=True
                )
                res[f"{label}_{size}"] = (
                    float(r.stdout.strip().splitlines()[-1]) if r.returncode == 0 else float("nan")
                )
    return res


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small run: N = 1e3, 4e3")
    ap.add_argument(
        "--dense-max", type=int, default=2000, help="largest N with a measured dense inverse"
    )
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)  # worker: one size
    ap.add_argument("--repeats", type=int, default=3, help=argparse.SUPPRESS)
    ap.add_argument("--dense", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(run_one(args.one, args.repeats, args.dense)))
        return

    sizes = [1000, 4000] if args.quick else [1000, 4000, 10000, 100000]
    dense_sizes = sorted({s for s in [*sizes, 2000] if s <= args.dense_max})
    if args.quick:
        dense_sizes = [1000]
    ct = compile_times()
    for size, what in (("small", "9 blocks"), ("large", "1600 blocks")):
        print(
            f"numba first call ({what}): {ct[f'compile_cold_cache_{size}']:.1f} s CPU with a "
            f"cold cache (compilation), {ct[f'load_warm_cache_{size}']:.2f} s with a warm cache"
        )
    rows = {}
    for N in sorted(set(sizes) | set(dense_sizes)):
        cmd = [sys.executable, __file__, "--one", str(N), "--repeats", "1" if N >= 100000 else "3"]
        if N in dense_sizes:
            cmd.append("--dense")
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(r.stderr)
            raise SystemExit(f"worker for N={N} failed")
        rows[N] = json.loads(r.stdout.strip().splitlines()[-1])
    # dense inverse beyond the measured sizes: cubic extrapolation from the largest measured
    nref = max(dense_sizes)
    tref = rows[nref]["dense_inv"]
    hdr = (
        f"{'N':>7} {'check':>6} {'order':>6} {'symb':>6} {'factor':>6} {'selinv':>6} "
        f"{'null':>6} {'total':>7} {'nnz(L)':>10} {'GFlop':>6} {'front':>5} {'peakMB':>7} "
        f"{'dense inv':>12} {'ratio':>7} {'relerr':>8} {'#inf':>5}"
    )
    print(hdr)
    for N in sizes:
        r = rows[N]
        if "dense_inv" in r:
            dense, tag = r["dense_inv"], "m"
        else:
            dense, tag = tref * (N / nref) ** 3, "x"
        err = f"{r['max_rel_err_identifiable']:.1e}" if "max_rel_err_identifiable" in r else "-"
        print(
            f"{N:>7} {r['check']:6.3f} {r['ordering']:6.3f} {r['symbolic']:6.3f} "
            f"{r['factor']:6.3f} {r['selinv']:6.3f} {r['null']:6.3f} {r['total']:7.3f} "
            f"{r['nnzL']:>10} {r['gflop']:6.2f} {r['max_front']:>5} {r['peak_rss_mb']:7.0f} "
            f"{dense:10.3g} {tag} {dense / r['total']:7.0f} {err:>8} {r['not_identifiable']:>5}"
        )
    print(
        "times in s; GFlop = factorization flops (selected inversion: about as many); "
        "front = largest frontal matrix; dense inv: m = measured, x = extrapolated as N^3 from "
        f"N = {nref} ({tref:.2f} s); ratio = dense inv / total; relerr = worst block "
        "error of identifiable agents against the dense inverse; #inf = agents flagged "
        "not identifiable; peakMB = peak RSS of the worker process before any dense work"
    )
    for N in sizes:
        if "mask_matches_eigh" in rows[N]:
            print(
                f"N = {N}: identifiable mask equals the eigendecomposition's: "
                f"{rows[N]['mask_matches_eigh']}"
            )


if __name__ == "__main__":
    main()
