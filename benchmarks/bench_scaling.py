"""Scaling-law Monte Carlo benchmark: batched exact traces vs a plain per-deployment loop.

Run ``python benchmarks/bench_scaling.py`` (``--quick`` for 1e3 deployments).
One run prints, for 1e4 random deployments of N = 50 agents and M = 5 anchors
in the unit square (radius for an average degree ~10) to which M~ = 20
random anchors are added, the time to get every exact ``Tr(F~_G^-1)``:

* batched, the package's route (:func:`crlb.scaling.positions_traces`,
  used by :func:`~crlb.scaling.anchor_trials`): one compiled kernel that
  assembles each ``F_G`` from the position arrays in a cache-sized buffer and
  takes ``Tr(F^-1)`` by Cholesky and a triangular inverse;
* batched, stacked: :func:`~crlb.scaling.geometry_matrices` and
  :func:`~crlb.scaling.link_blocks` (numpy broadcasting over deployments
  and links, chunks of 32 deployments) then
  :func:`~crlb.scaling.trace_inverse` on the (B, 2N, 2N) stack;
* loop: per deployment, :func:`crlb.geometry_matrix` of a networkx graph and
  ``numpy.linalg.inv``. The graphs are built beforehand and not timed (the
  conservative baseline); their construction time is printed separately. The
  loop runs on a subset and is extrapolated linearly to all deployments (the
  script says so).

Targets (issue 3): batched >= 5x faster than the loop; 1e4 deployments in
under 30 s. The traces of the two routes are compared on the subset.

It then times the laws that hold in bounded fields on the same deployments
(issue 14): the exact coverage integrals ``Phi(u_k)`` of every agent
(:func:`~crlb.scaling.anchor_coverage`), the pencil ``F_G + m D`` diagonalized
once (:func:`~crlb.scaling.law_spectrum`) and the trace at 10 levels of
``M~``; and the expected Schur increment of one new agent
(:func:`~crlb.scaling.agent_increment`, a quadrature) on a few deployments.
"""

from __future__ import annotations

import argparse
import os
import time

# one BLAS thread for both routes: on a shared 2-core machine a threaded inv of a 100 x 100
# matrix is slower, and the comparison should not depend on the machine's thread count
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from crlb.fisher import geometry_matrix  # noqa: E402
from crlb.scaling import (  # noqa: E402
    Field,
    add_blocks,
    agent_increment,
    anchor_coverage,
    geometry_matrices,
    law_spectrum,
    link_blocks,
    positions_traces,
    trace_inverse,
    uniform_deployments,
)

N, M, M_NEW = 50, 5, 20
RADIUS = float(np.sqrt(10.0 / (np.pi * N)))  # expected degree pi R^2 N = 10 (less at the edges)
CHUNK = 32  # deployments per batch: small enough for the stack to stay in cache


def fused(P, Q, Qn) -> np.ndarray:
    return positions_traces(P, np.concatenate([Q, Qn], axis=1), RADIUS)


def stacked(P, Q, Qn) -> np.ndarray:
    out = np.empty(P.shape[0])
    for s in range(0, P.shape[0], CHUNK):
        sl = slice(s, s + CHUNK)
        F = geometry_matrices(P[sl], Q[sl], RADIUS)
        out[sl] = trace_inverse(add_blocks(F, link_blocks(P[sl], Qn[sl], RADIUS)))
    return out


def graph(P, A) -> nx.Graph:
    """One deployment as a graph: agents 0..N-1, anchors after, links within RADIUS."""
    G = nx.Graph()
    G.add_nodes_from((k, {"pos": tuple(p)}) for k, p in enumerate(P))
    G.add_nodes_from((N + a, {"pos": tuple(q), "anchor": True}) for a, q in enumerate(A))
    pairs = cKDTree(np.concatenate([P, A])).query_pairs(RADIUS, output_type="ndarray")
    G.add_edges_from(pairs[(pairs[:, 0] < N) | (pairs[:, 1] < N)].tolist())
    return G


def loop(graphs) -> np.ndarray:
    out = np.empty(len(graphs))
    for i, G in enumerate(graphs):
        try:
            out[i] = np.trace(np.linalg.inv(geometry_matrix(G)))
        except np.linalg.LinAlgError:
            out[i] = np.inf
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1e3 deployments")
    args = parser.parse_args(argv)
    B = 1_000 if args.quick else 10_000
    subset = 200 if args.quick else 1_000
    print(
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; "
        f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}"
    )
    print(f"{B} deployments: N = {N} agents, M = {M} anchors + M~ = {M_NEW} new, R = {RADIUS:.3f}")
    P, Q, Qn = uniform_deployments(B, (N, M, M_NEW), 1.0, rng=1)
    trace_inverse(np.eye(2)[None])  # numba: load or compile outside the timing
    positions_traces(P[:1], Q[:1], RADIUS)

    t = time.perf_counter()
    fast = fused(P, Q, Qn)
    t_batched = time.perf_counter() - t
    t = time.perf_counter()
    fast2 = stacked(P, Q, Qn)
    t_stacked = time.perf_counter() - t
    same = np.isfinite(fast) == np.isfinite(fast2)
    both = np.isfinite(fast) & np.isfinite(fast2)
    err2 = np.max(np.abs(fast[both] - fast2[both]) / fast2[both])

    t = time.perf_counter()
    graphs = [graph(P[b], np.concatenate([Q[b], Qn[b]])) for b in range(subset)]
    t_graphs = (time.perf_counter() - t) * B / subset
    t = time.perf_counter()
    slow = loop(graphs)
    t_loop = (time.perf_counter() - t) * B / subset

    ok = np.isfinite(slow) & np.isfinite(fast[:subset]) & (slow > 0)
    err = np.max(np.abs(fast[:subset][ok] - slow[ok]) / slow[ok])
    print(f"{'route':<58} {'time [s]':>9} {'per deployment':>15}")
    print(f"{'batched: positions_traces (fused kernel)':<58} {t_batched:9.2f} "
          f"{t_batched / B * 1e6:12.0f} us")  # fmt: skip
    print(f"{'batched, stacked: geometry_matrices + trace_inverse':<58} {t_stacked:9.2f} "
          f"{t_stacked / B * 1e6:12.0f} us")  # fmt: skip
    label = f"loop: geometry_matrix + inv (measured on {subset}, x{B // subset} linear)"
    print(f"{label:<58} {t_loop:9.2f} {t_loop / B * 1e6:12.0f} us")
    label = "  + graph construction, not in the loop time (extrapolated)"
    print(f"{label:<58} {t_graphs:9.2f} {t_graphs / B * 1e6:12.0f} us")
    print(f"ratio loop / batched: {t_loop / t_batched:.1f}x "
          f"({(t_loop + t_graphs) / t_batched:.1f}x counting graph construction); "
          f"loop / stacked: {t_loop / t_stacked:.1f}x")  # fmt: skip
    print(f"targets: ratio >= 5x: {'met' if t_loop / t_batched >= 5 else 'NOT met'}; "
          f"{B} deployments in {t_batched:.1f} s "
          f"({'< 30 s: met' if t_batched < 30 or B < 10_000 else '>= 30 s: NOT met'})")  # fmt: skip
    print(f"max relative difference of the traces: batched vs loop {err:.1e} (subset), "
          f"fused vs stacked {err2:.1e}, same singular set: {bool(same.all())} "
          f"({int((~np.isfinite(fast)).sum())} singular deployments in all)")  # fmt: skip
    bounded_laws(P, Q, 200 if args.quick else 2_000)


def bounded_laws(P, Q, n: int) -> None:
    """The bounded-field laws on the first ``n`` deployments (unit square field)."""
    field = Field.square(1.0)
    t = time.perf_counter()
    D = anchor_coverage(P[:n], RADIUS, field)
    t_cov = time.perf_counter() - t
    F = geometry_matrices(P[:n], Q[:n], RADIUS)
    t = time.perf_counter()
    spec = law_spectrum(F, D)
    t_spec = time.perf_counter() - t
    t = time.perf_counter()
    spec.trace(np.geomspace(10, 1e4, 10).astype(int))
    t_tr = time.perf_counter() - t
    k = 3
    t = time.perf_counter()
    agent_increment(P[:k], Q[:k], RADIUS, field)
    t_inc = (time.perf_counter() - t) / k
    print(f"bounded-field anchor law on {n} deployments: coverage {t_cov:.3f} s "
          f"({t_cov / (n * N) * 1e6:.1f} us per agent), pencil {t_spec:.2f} s "
          f"({t_spec / n * 1e3:.2f} ms per deployment), 10 levels {t_tr:.3f} s")  # fmt: skip
    print(f"finite-radius agent law: agent_increment {t_inc:.2f} s per deployment "
          f"(N = {N}, M = {M}, 256 angles)")  # fmt: skip


if __name__ == "__main__":
    main()
