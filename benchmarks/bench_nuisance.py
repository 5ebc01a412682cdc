"""Nuisance benchmark: per-agent bounds with clock biases and uncertain anchors (issue 12).

Run ``python benchmarks/bench_nuisance.py`` (``--quick`` for a small run). For
random geometric networks of average degree about 10 (N agents, N/20
anchors, as ``bench_core.py``), every agent-anchor link becomes a pseudorange
(the agents are not synchronized: TOA with an unknown transmit time, one clock
per agent that hears an anchor: about 40% of them) and 5% of the anchors are
known to only a tenth of the radius (``pos_sigma``). One run prints, for
N = 1e3 .. 1e5:

* end to end, the deployment (with its nuisance attributes) and
  ``network_bounds``, with the nuisance parameters and without them (the same
  deployment, ranges, exact anchors), and the ratio; once with the network
  as a :class:`crlb.ArrayNetwork` (the fast input), once as a networkx graph;
* the stages of the array route with nuisance: deployment, links
  (validation), assembly of the joint F, selected inversion of its
  (d + 1)-blocks;
* the selected inversion alone of the same joint F with each clock inside
  its agent's block (crlb's layout) and as its own block (``[clock, -1]``);
* where it fits (N <= 2000), the dense route: the EFIM as a dense Schur
  complement (:func:`crlb.nuisance.efim`) and ``numpy.linalg.inv``, with the
  largest relative difference of the bounds; and at every N, the largest
  relative difference between the array and the graph routes.

Times are CPU seconds (``time.process_time``, one BLAS and one numba thread
unless the environment says otherwise), the best of two runs up to N = 1e4.

Target (issue 12): exact per-agent bounds with clocks and uncertain anchors
for N = 1e5 in under 10 s end to end (the line ``target`` at the end).

``--clock-cost``: instead, what estimating a receiver clock costs the vehicles
of the paper's Section VI scenario (``crlb.vehicular.Scenario()`` defaults,
seed 0): the satellite links become pseudoranges with a random-walk clock per
vehicle (:func:`crlb.mobile_bounds` with ``clock_drift_sigma``, several drifts per
step), against the same links with known clocks (:func:`crlb.mobile_bounds`).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # CPU time of one core, before numpy loads
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse
import gc
import resource
import time

import numpy as np

from crlb import Gaussian, array_network, network_bounds, random_network
from crlb.linalg import inverse_diagonal_blocks
from crlb.network import extract_links
from crlb.nuisance import efim, links_joint_fisher


def _setup(n: int, rng: int):
    radius = float(np.sqrt(10.0 / (np.pi * n)))
    n_anchors = max(n // 20, 3)
    gen = np.random.default_rng(rng)
    uncertain = gen.choice(np.arange(n, n + n_anchors), max(1, n_anchors // 20), replace=False)
    return radius, n_anchors, uncertain


def network(n: int, rng: int = 1, *, nuisance: bool = True):
    """N agents, N/20 anchors, radius for an average degree ~10; pseudoranges, 5% uncertain."""
    radius, n_anchors, uncertain = _setup(n, rng)
    G = random_network(n, n_anchors, radius=radius, size=1.0, rng=rng)
    if not nuisance:
        return G
    for a in range(n, G.number_of_nodes()):
        for k in G[a]:
            G.edges[a, k]["modality"] = "pseudorange"
    for a in uncertain:
        G.nodes[int(a)]["pos_sigma"] = 0.1 * radius
    return G


def arrays(n: int, rng: int = 1, *, nuisance: bool = True):
    """The same deployment as :func:`network`, as a :class:`crlb.ArrayNetwork`."""
    radius, n_anchors, uncertain = _setup(n, rng)
    net = random_network(n, n_anchors, radius=radius, size=1.0, rng=rng, as_arrays=True)
    if not nuisance:
        return net
    to_anchor = net.anchor[net.edges].any(axis=1)
    pos_sigma = np.full(net.n_nodes, np.nan)
    pos_sigma[uncertain] = 0.1 * radius
    return array_network(
        net.pos,
        net.edges,
        anchor=net.anchor,
        modality=np.where(to_anchor, "pseudorange", "range").tolist(),
        pos_sigma=pos_sigma,
    )


def timed(fn, *args, repeat: int = 1, **kwargs):
    """Best CPU time [s] over ``repeat`` runs, and the last result."""
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.process_time()
        out = fn(*args, **kwargs)
        best = min(best, time.process_time() - t)
    return best, out


def peak_rss_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def layouts(net, noise):
    """The joint F and its blocks two ways: clocks inside their agents' blocks, or apart."""
    links = extract_links(net, nuisance=True)
    F, layout = links_joint_fisher(links, noise, sparse=True)
    inside = layout.blocks()
    pos = inside[:, : layout.dim]
    c = layout.clock_index[layout.clock_index >= 0]
    clocks = np.full((c.size, layout.dim), -1, dtype=np.int64)
    clocks[:, 0] = c
    return F, inside, np.vstack([pos, clocks])


def dense_route(G, noise):
    """The EFIM as a dense Schur complement, then its inverse.

    Timed with ``numpy.linalg.inv`` of ``J + 1e-9 I`` (the same cost; a random
    network has a few non-localizable agents, so ``J`` is singular); the
    bounds compared are those of the pseudo-inverse, exact for the others.
    """
    t = time.process_time()
    J = efim(G, noise)
    np.linalg.inv(J + 1e-9 * np.eye(len(J)))
    seconds = time.process_time() - t
    n = J.shape[0] // 2
    inv = np.linalg.pinv(J, hermitian=True)
    return seconds, np.sqrt(np.diag(inv)[:n] + np.diag(inv)[n:])


def end_to_end(build, n: int, noise, repeat: int):
    """CPU seconds of building the network and of its bounds, and the bounds."""
    t_build, net = timed(build, n, repeat=repeat)
    t_bounds, b = timed(network_bounds, net, noise, sparse=True, allow_singular=True,
                        repeat=repeat)  # fmt: skip
    return t_build, t_bounds, b, net


def stages(net, noise, repeat: int) -> str:
    """CPU seconds of the array route's stages: links, joint assembly, selected inversion."""
    t_links, links = timed(extract_links, net, nuisance=True, repeat=repeat)
    t_asm, (F, layout) = timed(links_joint_fisher, links, noise, sparse=True, repeat=repeat)
    t_inv, _ = timed(inverse_diagonal_blocks, F, layout.blocks(), repeat=repeat)
    return f"links {t_links:.3f}, joint F {t_asm:.3f}, selected inversion {t_inv:.3f}"


def _rel(a, b, ok) -> float:
    return float(np.max(np.abs(a[ok] - b[ok]) / b[ok], initial=0.0))


def clock_cost(n_steps: int = 100) -> None:
    """Mean full / causal RMSE bound of the Section VI vehicles with and without clocks."""
    from crlb import mobile_bounds
    from crlb.vehicular import Scenario, scenario_bounds, simulate

    sc = Scenario(n_steps=n_steps)
    sim = simulate(sc, rng=0)
    graphs = sim.graphs()
    noise = sc.noise_models()
    t, known = timed(scenario_bounds, sim)  # known clocks, the prior fix on the first step
    print(f"Section VI scenario: {sim.n_vehicles} vehicles, {n_steps} steps, "
          f"{sim.mean_satellites_seen():.2f} satellites seen per vehicle and step")  # fmt: skip
    print(f"{'clock':>22} {'full RMSE [m]':>14} {'causal RMSE [m]':>16} {'clock RMSE [m]':>15} "
          f"{'time [s]':>9}")  # fmt: skip
    print(f"{'known':>22} {np.mean(known.full_rmse):14.3f} {np.mean(known.causal_rmse):16.3f} "
          f"{'-':>15} {t:9.2f}")  # fmt: skip
    pseudo = []
    for G in graphs:  # step 0 carries the coarse first fix as prior_sigma, as in scenario_bounds
        H = G.copy()
        for *_, d in H.edges(data=True):
            if d.get("link_class") == "sat":
                d["modality"] = "pseudorange"
        pseudo.append(H)
    for drift in (0.01, 0.1, 1.0, 10.0):
        t, pos = timed(mobile_bounds, pseudo, noise, sigma_ins=sc.sigma_ins, dt=sc.dt,
                       clock_drift_sigma=drift)  # fmt: skip
        clock = pos.full_clock_rmse[~np.isnan(pos.full_clock_rmse)]
        print(f"{f'random walk {drift:g} m/step':>22} {np.mean(pos.full_rmse):14.3f} "
              f"{np.mean(pos.causal_rmse):16.3f} {np.mean(clock):15.3f} "
              f"{t:9.2f}")  # fmt: skip


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes only")
    parser.add_argument("--clock-cost", action="store_true", help="the Section VI clock cost")
    args = parser.parse_args(argv)
    if args.clock_cost:
        clock_cost(20 if args.quick else 100)
        return
    sizes = [1000, 4000] if args.quick else [1000, 2000, 10_000, 100_000]
    noise = Gaussian(1.0)
    threads = os.environ["OPENBLAS_NUM_THREADS"], os.environ["NUMBA_NUM_THREADS"]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; "
          f"CPU seconds, BLAS/numba threads {threads[0]}/{threads[1]}")  # fmt: skip
    network_bounds(network(300), noise, sparse=True, allow_singular=True)  # compile
    print(
        f"{'N':>7} {'route':>6} {'clocks':>6} {'unc.':>4} | {'nuisance: build':>15} {'bounds':>7} "
        f"{'total':>7} | {'plain: build':>12} {'bounds':>7} {'total':>7} | {'ratio':>5}"
    )
    target = {}
    for n in sizes:
        reps = 2 if n <= 10_000 else 1
        results = {}
        for route, build in (("arrays", arrays), ("graph", network)):
            # without nuisance first, and not kept: both builds see the same live heap (the
            # garbage collector's passes grow with it: a graph kept alive slows the next build)
            pb, pt, _, _ = end_to_end(lambda n, build=build: build(n, nuisance=False), n, noise,
                                      reps)  # fmt: skip
            gc.collect()
            nb, nt, b, net = end_to_end(build, n, noise, reps)
            results[route] = (b, net)
            target[route] = nb + nt
            n_clock = int(np.count_nonzero(~np.isnan(b.clock_rmse)))
            print(
                f"{n:7d} {route:>6} {n_clock / n:6.1%} {len(b.uncertain_anchors):4d} | "
                f"{nb:15.3f} {nt:7.3f} {nb + nt:7.3f} | {pb:12.3f} {pt:7.3f} {pb + pt:7.3f} | "
                f"{(nb + nt) / (pb + pt):5.2f}",
                flush=True,
            )
        (b, net), (bg, G) = results["arrays"], results["graph"]
        ok = b.localizable
        notes = [
            f"arrays vs graph: same localizable {bool((ok == bg.localizable).all())}, "
            f"max rel. diff of the RMSE {_rel(b.rmse, bg.rmse, ok):.1e}",
            f"{ok.mean():.1%} localizable",
            "stages (arrays): " + stages(net, noise, reps),
        ]
        F, inside, apart = layouts(net, noise)
        t_in, _ = timed(inverse_diagonal_blocks, F, inside, repeat=reps)
        t_sep, _ = timed(inverse_diagonal_blocks, F, apart, repeat=reps)
        notes.append(f"selected inversion, clock in its agent's block {t_in:.3f} / apart "
                     f"{t_sep:.3f}")  # fmt: skip
        if n <= 2000:
            t_dense, rmse = dense_route(G, noise)
            notes.append(f"dense Schur complement + inv {t_dense:.3f} (max rel. diff of the RMSE "
                         f"vs dense {_rel(b.rmse, rmse, ok):.1e})")  # fmt: skip
        print("        " + "; ".join(notes), flush=True)
    n = sizes[-1]
    print(f"target: N = {n} with clocks and 5% uncertain anchors, end to end: "
          f"{target['arrays']:.2f} s as arrays, {target['graph']:.2f} s as a graph "
          f"(issue 12: < 10 s); peak RSS {peak_rss_gb():.2f} GB")  # fmt: skip


if __name__ == "__main__":
    main()
