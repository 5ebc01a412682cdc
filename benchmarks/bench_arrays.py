"""Networks as arrays: deployment, links and assembly without networkx, against the graph path.

Run ``python benchmarks/bench_arrays.py`` (``--quick`` for N up to 1e5). One run
prints, for uniform deployments with 5% anchors and mean degree about 10 in the
unit square (2-D):

* the deployment and its links: ``random_network(..., as_arrays=True)`` (a
  KD-tree radius rule into a :class:`crlb.ArrayNetwork`) against
  ``random_network(...)`` building the networkx graph (the plain baseline);
* the Fisher matrix assembly (sparse F) from each.

Target (issue 16): at N = 1e6 the deployment and its links in under 10 s. The
graph path is skipped above 3e5 nodes (it needs about a minute at 1e6).
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import crlb


def timed(fn, *args, **kwargs):
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N up to 1e5 only")
    args = parser.parse_args()
    sizes = [10_000, 100_000] if args.quick else [10_000, 100_000, 300_000, 1_000_000]
    noise = crlb.Gaussian(1.0)
    print(
        f"{'N':>9} {'links':>9} {'arrays s':>9} {'graph s':>8} {'ratio':>6} "
        f"{'F(arrays) s':>11} {'F(graph) s':>10} {'ratio':>6}"
    )
    for n in sizes:
        m = n // 20
        radius = float(np.sqrt(10.0 / (np.pi * (n + m))))
        kw = dict(radius=radius, size=1.0, rng=1)
        t_arr, net = timed(crlb.random_network, n, m, as_arrays=True, **kw)
        t_fa, _ = timed(crlb.fisher_matrix, net, noise, sparse=True)
        if n <= 300_000:
            t_graph, G = timed(crlb.random_network, n, m, **kw)
            t_fg, _ = timed(crlb.fisher_matrix, G, noise, sparse=True)
            del G
            graph = (
                f"{t_graph:8.2f} {t_graph / t_arr:5.1f}x {t_fa:11.2f} {t_fg:10.2f} "
                f"{t_fg / t_fa:5.1f}x"
            )
        else:
            graph = f"{'-':>8} {'-':>6} {t_fa:11.2f} {'-':>10} {'-':>6}"
        print(f"{n:>9} {net.n_edges:>9} {t_arr:9.2f} {graph}", flush=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    print(f"peak memory {peak:.1f} GB")


if __name__ == "__main__":
    main()
