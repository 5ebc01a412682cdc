r"""Check of the heterogeneous-noise separation ``F = g(p^veh) F_G^veh + g(p^sat) F_G^sat``.

Claim (Section V, after Theorem 1). When inter-vehicle and satellite readings
have different noise statistics, "one can easily show that the Fisher Matrix
can be written as ``F = g(p_NOISE^veh) F_G^veh + g(p_NOISE^sat) F_G^sat``,
wherein ``F_G^veh`` is the Fisher Matrix derived by only using the
inter-vehicular measurements and ``F_G^sat`` is derived by only considering
the satellite-vehicle measurements".

What this script computes: 4 vehicles (2-D) ranging to each other (1 m LOS
noise, ex-Gaussian NLOS of mean 3 m) and to 4 satellites (3-D anchors, 10 m
LOS noise, ex-Gaussian NLOS of mean 5 m, as in Section VI), both with alpha =
0.5. ``E[s s^T]`` by Monte Carlo of the score (finite differences of the
simulated log-likelihood, as in ``check_separation``, through
:mod:`crlb.sweep`), then:

* ``g_veh`` by least squares of ``E[s s^T]`` on ``(F_G^veh, F_G^sat)``, and
  ``g_sat`` from the common translations ``u`` of all vehicles, which
  vehicle-vehicle ranges do not see (``F_G^veh u = 0``), so that
  ``E[(u.s)^2] = g_sat u^T F_G^sat u`` (both per simulated data set, so each
  gets a standard error), against :func:`crlb.fisher_information`;
* the largest entrywise deviation of ``E[s s^T]`` from the two-class
  formula, in standard errors (tolerance 5, as in ``check_separation``);
* the same for the best single-g model ``F = g F_G``: it is rejected (the
  homogeneous separation does not hold across link classes).

Run ``python paper_checks/check_heterogeneous.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np

from crlb.fisher import fisher_matrix, geometry_matrix
from crlb.information import fisher_information
from crlb.noise import ExGaussian, Gaussian, los_nlos
from crlb.paper import CheckResult, Row, check_main
from crlb.sweep import task as sweep_task

from .check_separation import Z_ENTRY, Z_SCALAR, score_moments, score_study

NOISE = {
    "veh": los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=3.0)),  # m
    "sat": los_nlos(0.5, Gaussian(10.0), ExGaussian(10.0, tau=5.0)),  # m
}


def network() -> nx.Graph:
    """4 vehicles on a 40 m patch, 4 satellites 20 km up at different azimuths."""
    G = nx.Graph()
    cars = {0: (0.0, 0.0), 1: (30.0, 5.0), 2: (12.0, 25.0), 3: (40.0, 32.0)}
    for k, p in cars.items():
        G.add_node(k, pos=p)
    for i, az in enumerate(np.radians([20.0, 110.0, 200.0, 290.0])):
        el = np.radians(50.0 + 8.0 * i)
        r = 2.0e4
        p = (r * np.cos(el) * np.sin(az), r * np.cos(el) * np.cos(az), r * np.sin(el))
        G.add_node(f"sat{i}", pos=tuple(float(v) for v in p), anchor=True)
    G.add_edges_from([(0, 1), (0, 2), (1, 3), (2, 3), (1, 2)], link_class="veh")
    sats = [(0, 0), (0, 1), (1, 1), (1, 2), (2, 2), (2, 3), (3, 3), (3, 0), (0, 2)]
    G.add_edges_from([(k, f"sat{s}") for k, s in sats], link_class="sat")
    return G


@sweep_task("paper_checks.check_heterogeneous:heterogeneous_task")  # its name in crlb 0.1
def heterogeneous_task(params, rng) -> dict[str, np.ndarray]:
    """Sweep task: :func:`~paper_checks.check_separation.score_moments` of :func:`network`."""
    return score_moments(network(), NOISE, params["samples"], rng)


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Monte Carlo of the score against the two-class and the one-class separation.

    Parameters
    ----------
    quick : bool
        8000 simulated data sets instead of 80000.
    out : path, optional
        Directory for ``check_heterogeneous.md`` and ``.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    S = 8000 if quick else 80000
    G = network()
    A = geometry_matrix(G, link_class="veh")
    B = geometry_matrix(G, link_class="sat")
    g = {k: fisher_information(v) for k, v in NOISE.items()}
    F = fisher_matrix(G, NOISE)
    (mom,) = score_study(heterogeneous_task, [{}], S, seed=20240602, quick=quick)
    # least squares of s s^T on (A, B), one data set at a time: a linear map of s s^T
    gram = np.array([[np.sum(A * A), np.sum(A * B)], [np.sum(B * A), np.sum(B * B)]])
    c = np.linalg.solve(gram, [1.0, 0.0])  # g_veh = c . (<s s^T, A>, <s s^T, B>)
    # g_sat from the common translations u of all vehicles: vehicle-vehicle ranges do not
    # change under them (F_G^veh u = 0), so (u . s)^2 sees only the satellite links
    N = A.shape[0] // 2
    U = np.kron(np.eye(2), np.ones((N, 1)))  # (2N, 2): translate along x, along y
    weights = (c[0] * A + c[1] * B, U @ U.T / np.trace(U.T @ B @ U))
    rows: list[Row] = []
    for j, name in enumerate(("veh", "sat")):
        est, se = mom.linear(weights[j])
        how = "least squares on (F_G^veh, F_G^sat)" if j == 0 else "translations of all vehicles"
        rows.append(
            Row(
                f"g_{name} from E[s s^T] ({how}) vs g(p_NOISE^{name})",
                g[name],
                float(est),
                se=float(se),
                tol=Z_SCALAR * float(se) / abs(float(est)),
                note=f"{name}: alpha = 0.5, LOS sigma = {NOISE[name].components[0].sigma:g} m, "
                f"NLOS tau = {NOISE[name].components[1].tau:g} m",
            )
        )
    assert_free = float(np.abs(A @ U).max())
    rows.append(
        Row(
            "F_G^veh u = 0 for the common translations u (used for g_sat)",
            assert_free,
            0.0,
            tol=1e-12,
        )
    )
    two = mom.compare(F)
    rows.append(
        Row(
            "largest |E[s s^T] - (g_veh F_G^veh + g_sat F_G^sat)| over the entries, in s.e.",
            two["max_z"],
            0.0,
            tol=Z_ENTRY,
            note="the paper/law column holds max |z| (absolute gap)",
        )
    )
    FG = A + B
    g_single = float(np.sum(two["est"] * FG) / np.sum(FG * FG))
    one = mom.compare(g_single * FG)
    rejected = one["max_z"] > Z_ENTRY
    rows.append(
        Row(
            "single-g model F = g F_G rejected (largest entry deviation > 5 s.e.)",
            one["max_z"],
            0.0,
            tol=np.inf,
            verdict="PASS" if rejected else "FAIL",
            note=f"best single g = {g_single:.4g} 1/m^2 vs g_veh = {g['veh']:.4g}, g_sat = "
            f"{g['sat']:.4g}: the classes need their own g",
        )
    )
    result = CheckResult(
        name="check_heterogeneous",
        claim="F = g(p^veh) F_G^veh + g(p^sat) F_G^sat for two link classes with different noise",
        rows=rows,
    )
    return result.finish(out)


if __name__ == "__main__":
    check_main(main)
