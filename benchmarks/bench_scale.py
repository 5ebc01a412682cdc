"""City-scale benchmark: exact per-agent bounds of up to a million agents, from arrays.

Deployments as a simulator hands them over, as arrays: N agents and N/20
anchors uniform in the unit square (cube), range links between the nodes
within the radius of mean degree 10 in 2-D, 11 in 3-D (counting every node;
``scipy.spatial.cKDTree.query_pairs``), anchor-anchor pairs dropped, Gaussian
ranging (sigma = 1). No networkx graph is built: the links go straight into
:class:`crlb.network.Links` and :func:`crlb.fisher.assemble` (the sparse CSR
assembly that :func:`crlb.fisher_matrix` uses), then into the selected
inversion of :mod:`crlb.linalg`. For a small N the same seed gives the graph
of :func:`crlb.random_network`, and the script checks that both paths give
the same F.

Prints, for N = 1e4, 1e5, 3e5, 1e6 (2-D) and 1e4, 1e5 (3-D) (``--quick``:
1e4, 3e4 in 2-D and 3e3, 1e4 in 3-D), each size in its own process:

* the time of the deployment (positions, KD-tree links), the assembly of F
  and the bounds, split into the phases of the selected inversion (input
  checks, ordering, symbolic analysis, numeric factorization, selected
  inversion, null vectors), wall-clock and CPU (on a shared machine the CPU
  time is the one to compare: it leaves out the time spent waiting for a
  core);
* the peak resident memory of the process (``ru_maxrss``);
* the arithmetic of the dense kernels (GFlop of the LAPACK / BLAS-3 calls of
  the factorization and of the selected inversion), the rate achieved and the
  share of the two phases spent in dense kernels (the same kernel calls
  replayed alone on fronts of the same sizes), against the machine's DGEMM
  rate measured here;
* the exponent of time against N fitted over the sizes of each dimension;
* a plain baseline where it is affordable: ``scipy.sparse.linalg.splu`` of F
  and one solve per wanted column (the ``d`` columns of each agent's block)
  for a random sample of agents, extrapolated linearly to all N agents, and
  the ratio baseline / crlb. The baseline needs a nonsingular matrix, so both
  run on ``F + 1e-8 mean(diag F) I`` for the comparison (crlb's timings
  above are on F itself, with its non-localizable agents).

Run: ``python benchmarks/bench_scale.py [--quick] [--blas-threads K]``. On a
shared machine, ``--rows FILE`` appends each size's measurements to a JSON-lines
file as it finishes, ``--only 2:1000000,3:100000`` runs chosen sizes, and
``--report FILE`` prints the tables from such a file, keeping for each size the
run of least CPU time in the bounds (best-of).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

SIZES_2D = [10_000, 100_000, 300_000, 1_000_000]
SIZES_3D = [10_000, 100_000]
QUICK_2D = [10_000, 30_000]
QUICK_3D = [3_000, 10_000]
DEGREE = {2: 10.0, 3: 11.0}
BASELINE_MAX = {2: 100_000, 3: 10_000}  # largest N with the splu baseline
BASELINE_AGENTS = 200  # agents whose blocks the baseline solves for


# --------------------------------------------------------------------------- #
# deployment and assembly from arrays
# --------------------------------------------------------------------------- #
def deployment(n_agents: int, dim: int, rng: int):
    """Positions (agents first, then anchors), the number of agents and the link pairs.

    The draws are those of :func:`crlb.random_network` (same seed, same network).
    """
    from scipy.spatial import cKDTree

    n_anchors = max(n_agents // 20, 3)
    n = n_agents + n_anchors
    ball = np.pi if dim == 2 else 4.0 / 3.0 * np.pi
    radius = (DEGREE[dim] / (ball * n)) ** (1.0 / dim)
    pos = np.random.default_rng(rng).uniform(0.0, 1.0, size=(n, dim))
    pairs = cKDTree(pos).query_pairs(radius, output_type="ndarray")
    pairs = pairs[(pairs[:, 0] < n_agents) | (pairs[:, 1] < n_agents)]
    return pos, n_agents, radius, pairs


def links_from_arrays(pos: np.ndarray, n_agents: int, pairs: np.ndarray):
    """:class:`crlb.network.Links` of range links (agent first; ``m = -1`` for an anchor)."""
    from crlb.network import Links

    # query_pairs gives k < other and anchors come last: k is always an agent
    k, other = pairs[:, 0], pairs[:, 1]
    m = np.where(other < n_agents, other, -1)
    L = len(k)
    return Links(
        agents=tuple(range(n_agents)),
        dim=pos.shape[1],
        agent_pos=pos[:n_agents],
        k=k,
        m=m,
        diff=pos[k] - pos[other],
        class_code=np.zeros(L, dtype=np.intp),
        class_names=("default",),
        modality_code=np.zeros(L, dtype=np.intp),
        modality_names=("range",),
        params={},
        edges=pairs,
    )


def fisher_from_links(links):
    from crlb import Gaussian
    from crlb.fisher import assemble, link_gradients, link_weights

    grads = link_gradients(links)
    return assemble(links, grads, link_weights(links, Gaussian(1.0)), sparse=True)


def check_against_graph_path(n_agents: int = 300) -> float:
    """Largest |F_arrays - F_graph| for a small network (the graph path: random_network)."""
    from crlb import Gaussian, fisher_matrix, random_network

    for dim in (2, 3):
        pos, N, radius, pairs = deployment(n_agents, dim, rng=7)
        F = fisher_from_links(links_from_arrays(pos, N, pairs))
        G = random_network(N, len(pos) - N, radius=radius, size=1.0, dim=dim, rng=7)
        Fg = fisher_matrix(G, Gaussian(1.0), sparse=True)
        worst = float(abs(F - Fg).max())
        if worst > 1e-12:
            raise SystemExit(f"array and graph paths differ in {dim}-D: {worst:.3e}")
    return worst


# --------------------------------------------------------------------------- #
# dense-kernel replay (the same LAPACK / BLAS-3 calls on fronts of the same sizes)
# --------------------------------------------------------------------------- #
def kernel_replay(sym) -> tuple[float, float]:
    """CPU seconds of the dense kernels alone: factorization, selected inversion."""
    from numba import njit

    from crlb.linalg._blas import symm_upper, syr2k_upper
    from crlb.linalg._multifrontal import _eliminate_front

    i0, f0 = np.zeros(1, dtype=np.int64), np.zeros(1)
    cert = (0, 0, i0, i0, i0, i0, f0, i0, i0, i0, f0)

    @njit
    def factor(ns_arr, nr_arr, cert):
        for s in range(ns_arr.size):
            ns = ns_arr[s]
            m = ns + nr_arr[s]
            A = np.zeros((m, m))
            for i in range(m):
                A[i, i] = 4.0
                if i + 1 < m:
                    A[i, i + 1] = -1.0
            z = np.zeros(ns)
            # no pivot is uncertain on these fronts, so the certificate's arrays are not read
            _eliminate_front(A, ns, np.full(ns, 4.0), z, z.copy(), z.copy(), 0.0, cert)

    @njit
    def selinv(ns_arr, nr_arr):
        for s in range(ns_arr.size):
            ns = ns_arr[s]
            nr = nr_arr[s]
            m = ns + nr
            G = np.eye(m)
            if nr > 0:
                LhT = np.full((ns, nr), 0.01)
                flat = G.reshape(m * m)
                symm_upper(flat, ns * m + ns, nr, m, LhT, ns, flat, ns, m)
                syr2k_upper(LhT, ns, nr, flat, ns, m, flat, 0, m)

    ns = sym.sn_ns.astype(np.int64)
    nr = np.diff(sym.sn_rptr).astype(np.int64)
    factor(ns[:1], nr[:1], cert)
    selinv(ns[:1], nr[:1])
    c0 = time.process_time()
    factor(ns, nr, cert)
    c1 = time.process_time()
    selinv(ns, nr)
    return c1 - c0, time.process_time() - c1


def kernel_flops(sym) -> tuple[float, float]:
    """Flops of the dense kernels of a front (``ns`` pivots, ``nr`` rows below): blocked
    ``L D L^T`` (``ns^3 / 3``), ``dtrtri`` + ``dlauum`` (``2 ns^3 / 3``), two ``dtrsm``
    (``2 ns^2 nr``) and ``dsyrk`` (``ns nr^2``); ``dsymm`` + ``dsyr2k`` of the selected
    inversion (``2 ns nr^2 + 2 ns^2 nr``)."""
    ns = sym.sn_ns.astype(float)
    nr = np.diff(sym.sn_rptr).astype(float)
    fac = np.sum(ns**3 + 2.0 * ns**2 * nr + ns * nr**2)
    sel = np.sum(2.0 * ns * nr**2 + 2.0 * ns**2 * nr)
    return float(fac), float(sel)


# --------------------------------------------------------------------------- #
# the plain baseline
# --------------------------------------------------------------------------- #
def baseline(F, blocks, rng) -> dict:
    """splu of ``F + delta I`` and column solves for a sample of agents, vs crlb on the same."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from crlb.linalg._selinv import _inverse_diagonal_blocks

    N, d = blocks.shape
    n = F.shape[0]
    Fr = sp.csr_array(F + 1e-8 * F.diagonal().mean() * sp.identity(n, format="csr"))
    pick = np.random.default_rng(rng).choice(N, min(BASELINE_AGENTS, N), replace=False)
    c0, t0 = time.process_time(), time.perf_counter()
    lu = spla.splu(sp.csc_matrix(Fr))
    c1, t1 = time.process_time(), time.perf_counter()
    E = np.zeros((n, d * pick.size))
    for i, k in enumerate(pick):
        E[blocks[k], d * i + np.arange(d)] = 1.0
    X = lu.solve(E)
    c2, t2 = time.process_time(), time.perf_counter()
    ref = np.stack([X[blocks[k]][:, d * i : d * i + d] for i, k in enumerate(pick)])
    c3, t3 = time.process_time(), time.perf_counter()
    cov, _, _ = _inverse_diagonal_blocks(Fr, blocks, method="sparse")
    crlb_cpu, crlb_wall = time.process_time() - c3, time.perf_counter() - t3
    err = np.linalg.norm(cov[pick] - ref, axis=(1, 2)) / np.linalg.norm(ref, axis=(1, 2))
    per_agent = (c2 - c1) / pick.size
    return {
        "base_factor_cpu": c1 - c0,
        "base_solve_cpu_per_agent": per_agent,
        "base_cpu": (c1 - c0) + per_agent * N,  # extrapolated to all agents
        "base_wall": (t1 - t0) + (t2 - t1) / pick.size * N,
        "base_nnz_lu": int(lu.L.nnz + lu.U.nnz),
        "crlb_reg_cpu": crlb_cpu,
        "crlb_reg_wall": crlb_wall,
        "base_max_rel_diff": float(err.max()),
    }


# --------------------------------------------------------------------------- #
# one size (worker process)
# --------------------------------------------------------------------------- #
def _clock():
    return time.perf_counter(), time.process_time()


def _since(t):
    return time.perf_counter() - t[0], time.process_time() - t[1]


def run_one(N: int, dim: int, with_baseline: bool, blas_threads: int) -> dict:
    from crlb.linalg._kernels import _BLAS_API
    from crlb.linalg._selinv import _inverse_diagonal_blocks

    if _BLAS_API is not None:
        _BLAS_API[1](blas_threads)
    # warm-up: load (or compile) the numba cache on a small network of the same dimension
    pos, Nw, _, pairs = deployment(200, dim, rng=1)
    Fw = fisher_from_links(links_from_arrays(pos, Nw, pairs))
    _inverse_diagonal_blocks(Fw, np.arange(Nw)[:, None] + Nw * np.arange(dim), method="sparse")
    out: dict = {"N": N, "dim": dim}
    t = _clock()
    pos, N, _, pairs = deployment(N, dim, rng=12345)
    links = links_from_arrays(pos, N, pairs)
    out["deploy_wall"], out["deploy_cpu"] = _since(t)
    t = _clock()
    F = fisher_from_links(links)
    out["assembly_wall"], out["assembly_cpu"] = _since(t)
    del links
    out["links"] = len(pairs)
    out["mean_degree"] = float(2 * len(pairs) / len(pos))
    blocks = np.arange(N)[:, None] + N * np.arange(dim)[None, :]
    t = _clock()
    cov, ok, sym = _inverse_diagonal_blocks(F, blocks, method="sparse")
    out["bounds_wall"], out["bounds_cpu"] = _since(t)
    out["end_to_end_wall"] = out["deploy_wall"] + out["assembly_wall"] + out["bounds_wall"]
    out["end_to_end_cpu"] = out["deploy_cpu"] + out["assembly_cpu"] + out["bounds_cpu"]
    out["wall"] = dict(sym.times)
    out["cpu"] = dict(sym.cpu)
    out["not_localizable"] = int((~ok).sum())
    out["nnzL"] = sym.nnz_l
    ns, nr = sym.sn_ns, np.diff(sym.sn_rptr)
    out["max_front"] = int((ns + nr).max())
    out["supernodes"] = int(ns.size)
    out["peak_rss_gb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
    out["flop_factor"], out["flop_selinv"] = kernel_flops(sym)
    if _BLAS_API is not None:
        _BLAS_API[1](1)  # the replay runs as the factorization does
    out["kernel_factor_cpu"], out["kernel_selinv_cpu"] = kernel_replay(sym)
    out["load"] = os.getloadavg()[0]
    if with_baseline:
        del cov, sym
        out.update(baseline(F, blocks, rng=5))
    return out


# --------------------------------------------------------------------------- #
# driver
# --------------------------------------------------------------------------- #
def dgemm_rate(n: int = 2000) -> dict:
    """GFLOP/s of a square DGEMM through numba's ``np.dot`` (scipy's OpenBLAS), 1 and 2 threads.

    One thread is timed in CPU time (what the phases are compared in), two in wall-clock time.
    """
    from numba import njit

    from crlb.linalg._kernels import _BLAS_API

    @njit
    def mm(A, B, reps):
        C = np.dot(A, B)
        for _ in range(reps - 1):
            C = np.dot(A, B)
        return C

    rng = np.random.default_rng(0)
    A, B = rng.random((n, n)), rng.random((n, n))
    mm(A[:8, :8].copy(), B[:8, :8].copy(), 1)
    rates = {}
    for threads in (1, 2):
        if _BLAS_API is not None:
            _BLAS_API[1](threads)
        # 1 thread: CPU time, comparable with the phases' CPU rates on a loaded machine
        clock = time.process_time if threads == 1 else time.perf_counter
        best = np.inf
        for _ in range(3):
            t = clock()
            mm(A, B, 2)
            best = min(best, (clock() - t) / 2)
        rates[threads] = 2.0 * n**3 / best / 1e9
    return rates


def slope(x, y) -> float:
    """Least-squares exponent of ``y ~ x^p`` (NaN with fewer than two points)."""
    if len(x) < 2:
        return float("nan")
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


PHASES = ("check", "ordering", "symbolic", "factor", "selinv", "null")


def report(rows: list[dict], rates: dict, clock: str) -> None:
    print(f"\nTimes [s] ({clock}; bounds = the six phases of the selected inversion)")
    hdr = (
        f"{'dim':>3} {'N':>8} {'deploy':>7} {'assem':>6} "
        + " ".join(f"{p[:6]:>6}" for p in PHASES)
        + f" {'bounds':>7} {'e2e':>7} {'peakGB':>6} {'#inf':>5}"
    )
    print(hdr)
    for r in rows:
        ph = r[clock]
        print(
            f"{r['dim']:>3} {r['N']:>8} {r[f'deploy_{clock}']:7.2f} {r[f'assembly_{clock}']:6.2f} "
            + " ".join(f"{ph[p]:6.2f}" for p in PHASES)
            + f" {r[f'bounds_{clock}']:7.2f} {r[f'end_to_end_{clock}']:7.2f}"
            f" {r['peak_rss_gb']:6.2f} {r['not_localizable']:>5}"
        )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--blas-threads", type=int, default=1, help="BLAS threads (default 1)")
    ap.add_argument("--no-baseline", action="store_true", help="skip the splu baseline")
    ap.add_argument("--rows", help="append each size's row to this JSON-lines file")
    ap.add_argument("--only", help="sizes to run, as dim:N pairs separated by commas")
    ap.add_argument("--report", help="print the tables from a JSON-lines file (best of runs)")
    ap.add_argument("--one", nargs=2, type=int, help=argparse.SUPPRESS)  # worker: N dim
    ap.add_argument("--baseline", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        N, dim = args.one
        print(json.dumps(run_one(N, dim, args.baseline, args.blas_threads)))
        return

    if args.report:
        rows = [json.loads(line) for line in Path(args.report).read_text().splitlines() if line]
        best: dict = {}
        for r in rows:
            key = (r["dim"], r["N"])
            if key not in best or r["bounds_cpu"] < best[key]["bounds_cpu"]:
                best[key] = r
        runs = {k: sum((r["dim"], r["N"]) == k for r in rows) for k in best}
        counts = ", ".join(f"{d}-D {N}: {c}" for (d, N), c in runs.items())
        print(f"best of runs per size: {counts}")
        print_tables(sorted(best.values(), key=lambda r: (r["dim"], r["N"])), dgemm_rate())
        return
    if args.only:
        sizes = [(int(p.split(":")[1]), int(p.split(":")[0])) for p in args.only.split(",")]
    else:
        sizes = [(N, 2) for N in (QUICK_2D if args.quick else SIZES_2D)]
        sizes += [(N, 3) for N in (QUICK_3D if args.quick else SIZES_3D)]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    worst = check_against_graph_path()
    print(f"F from arrays = F from random_network (N = 300, 2-D and 3-D): max diff {worst:.1e}")
    rates = dgemm_rate()
    print(
        f"DGEMM (n = 2000, numba np.dot, scipy's OpenBLAS): {rates[1]:.1f} GFLOP/s on 1 thread "
        f"(CPU time), {rates[2]:.1f} on 2 (wall)"
    )
    rows = []
    for N, dim in sizes:
        cmd = [sys.executable, str(Path(__file__).resolve()), "--one", str(N), str(dim)]
        cmd += ["--blas-threads", str(args.blas_threads)]
        if not args.no_baseline and N <= BASELINE_MAX[dim]:
            cmd.append("--baseline")
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(r.stderr)
            raise SystemExit(f"worker for N = {N}, {dim}-D failed")
        rows.append(json.loads(r.stdout.strip().splitlines()[-1]))
        if args.rows:
            with open(args.rows, "a") as f:
                f.write(json.dumps(rows[-1]) + "\n")
        print(f"  done: {dim}-D N = {N} ({rows[-1]['bounds_wall']:.1f} s bounds)", flush=True)
    print_tables(rows, rates)


def print_tables(rows: list[dict], rates: dict) -> None:
    """The tables of times, structure and arithmetic, exponents and the baseline."""
    for clock in ("wall", "cpu"):
        report(rows, rates, clock)

    print("\nStructure and arithmetic (CPU time)")
    print(
        f"{'dim':>3} {'N':>8} {'deg':>5} {'nnz(L)':>11} {'front':>6} {'GF fac':>7} {'GF sel':>7} "
        f"{'GF/s fac':>8} {'GF/s sel':>8} {'dense fac':>9} {'dense sel':>9}"
    )
    for r in rows:
        cf, cs = r["cpu"]["factor"], r["cpu"]["selinv"]
        print(
            f"{r['dim']:>3} {r['N']:>8} {r['mean_degree']:5.1f} {r['nnzL']:>11} "
            f"{r['max_front']:>6} "
            f"{r['flop_factor'] / 1e9:7.1f} {r['flop_selinv'] / 1e9:7.1f} "
            f"{r['flop_factor'] / 1e9 / cf:8.1f} {r['flop_selinv'] / 1e9 / cs:8.1f} "
            f"{r['kernel_factor_cpu'] / cf:9.0%} {r['kernel_selinv_cpu'] / cs:9.0%}"
        )
    print(
        f"GF/s: kernel flops / phase CPU time, against DGEMM {rates[1]:.1f} GFLOP/s (1 thread); "
        "dense = share of the phase's CPU time in the dense kernels (replayed alone)"
    )

    print("\nExponent of time against N (CPU time; fitted over the sizes of each dimension)")
    for dim in (2, 3):
        sel = [r for r in rows if r["dim"] == dim]
        Ns = [r["N"] for r in sel]
        parts = {p: slope(Ns, [max(r["cpu"][p], 1e-6) for r in sel]) for p in PHASES}
        parts["bounds"] = slope(Ns, [r["bounds_cpu"] for r in sel])
        parts["assembly"] = slope(Ns, [r["assembly_cpu"] for r in sel])
        print(f"  {dim}-D (N = {Ns}): " + ", ".join(f"{k} {v:.2f}" for k, v in parts.items()))

    base = [r for r in rows if "base_cpu" in r]
    if base:
        print(
            "\nAgainst a plain baseline: scipy.sparse.linalg.splu (COLAMD) of "
            f"F + 1e-8 mean(diag) I and solves for the blocks of {BASELINE_AGENTS} random agents, "
            "extrapolated to all N"
        )
        print(
            f"{'dim':>3} {'N':>8} {'splu [s]':>9} {'solve/agent':>12} {'baseline':>10} "
            f"{'crlb':>8} {'ratio':>8} {'nnz(LU)':>11} {'max rel diff':>12}"
        )
        for r in base:
            print(
                f"{r['dim']:>3} {r['N']:>8} {r['base_factor_cpu']:9.2f} "
                f"{r['base_solve_cpu_per_agent'] * 1e3:10.2f}ms {r['base_cpu']:10.1f} "
                f"{r['crlb_reg_cpu']:8.2f} {r['base_cpu'] / r['crlb_reg_cpu']:8.0f} "
                f"{r['base_nnz_lu']:>11} {r['base_max_rel_diff']:12.1e}"
            )
        print("CPU seconds; ratio = baseline / crlb, both on the same regularized F")


if __name__ == "__main__":
    main()
