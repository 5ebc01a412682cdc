r"""Check of Theorem 1 (separation principle): ``F = g(p_NOISE) F_G``.

Claim (paper's notation). For i.i.d. measurement noise with density
``p_NOISE``, differentiable on its support with equal values at both ends,

    F = g(p_NOISE) F_G,   g(p) = E[(d/dn ln p(n))^2],

where ``F_G`` depends only on the node locations and the connectivity graph;
"the derivation extends to the general case" of other modalities (TOA range,
RSS, angle of arrival: Section III).

What this script computes, for range, bearing and RSS networks (3 agents, 3
anchors, 8 links), each with a LOS/NLOS mixture noise:

* ``F`` by Monte Carlo of the score outer product ``E[s s^T]``: noise is
  simulated, and the score ``s = d ln p(Theta | eta) / d eta`` is taken by
  central finite differences of the simulated log-likelihood, which uses only
  the measurement functions ``f`` and the log-density -- independent of
  crlb's analytic gradients and of its quadrature for ``g``; the data sets are
  simulated in units of :data:`SAMPLES_PER_UNIT` through :mod:`crlb.sweep`,
  each unit returning the sums of ``vec(s s^T)`` and of its outer product
  (:class:`ScoreMoments` pools them into means and standard errors);
* ``g F_G`` from :func:`crlb.geometry_matrix` and :func:`crlb.fisher_information`.

Rows per modality: the Monte Carlo estimate of ``g`` (projection of
``E[s s^T]`` on ``F_G``), of ``Tr F``, and the largest entrywise deviation in
standard errors. Tolerances: 4 standard errors for the scalars; 5 for the
largest of the 21 entries (each |z| > 5 has probability 6e-7, so 21 of them
1.2e-5).

Run ``python paper_checks/check_separation.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
import numpy as np

from crlb.fisher import geometry_matrix
from crlb.information import fisher_information
from crlb.measurements import default_modalities
from crlb.network import agents
from crlb.noise import ExGaussian, Gaussian, los_nlos
from crlb.paper import CheckResult, Row, check_main
from crlb.sweep import run_sweep
from crlb.sweep import task as sweep_task

Z_SCALAR = 4.0  # standard errors allowed on a scalar Monte Carlo comparison
Z_ENTRY = 5.0  # on the largest of the matrix entries (see the module docstring)

NOISE = {
    "range": los_nlos(0.5, Gaussian(0.5), ExGaussian(0.5, tau=2.0)),  # m
    "bearing": los_nlos(0.7, Gaussian(0.02), ExGaussian(0.02, tau=0.05)),  # rad
    "rss": los_nlos(0.6, Gaussian(2.0), ExGaussian(2.0, tau=4.0)),  # dB
}


def network(modality: str) -> nx.MultiGraph:
    """3 agents, 3 anchors, 8 links of one modality (positions in m)."""
    G = nx.MultiGraph()
    for k, p in {0: (0.3, 0.2), 1: (4.1, 1.0), 2: (2.2, 3.9)}.items():
        G.add_node(k, pos=p)
    for k, p in {"A": (-3.0, -1.0), "B": (6.0, -2.0), "C": (1.0, 7.0)}.items():
        G.add_node(k, pos=p, anchor=True)
    pairs = [(0, "A"), (0, 1), (1, "B"), (1, 2), (2, "C"), (0, 2), (2, "A"), (1, "C")]
    for u, v in pairs:
        extra = {"path_loss_exponent": 3.0} if modality == "rss" else {}
        G.add_edge(u, v, modality=modality, link_class=modality, **extra)
    return G


def score_samples(G: nx.Graph, noise: Mapping, n_samples: int, rng=None, h: float = 1e-5):
    """Scores ``d ln p(Theta | eta) / d eta`` of simulated data, shape (n_samples, dN).

    Parameters
    ----------
    G : networkx graph
        Agents with 2-D ``pos``; anchors 2-D or 3-D; edge attributes
        ``modality``, ``link_class`` (key of ``noise``), ``path_loss_exponent``.
    noise : dict
        ``{link_class: noise model}``.
    n_samples : int
        Number of simulated data sets.
    rng : seed or Generator
        Spawned into one stream per link.
    h : float
        Finite-difference step [m].

    Notes
    -----
    Parameters in the paper's order ``[x_1..x_N, y_1..y_N]``. Bearing
    residuals are wrapped to (-pi, pi]. Only ``Modality.value`` and
    ``NoiseModel.logpdf`` are used.
    """
    reg = default_modalities()
    ag = agents(G)
    N = len(ag)
    index = {a: i for i, a in enumerate(ag)}
    pos = {n: np.asarray(d["pos"], float) for n, d in G.nodes(data=True)}
    edges = list(G.edges(data=True))
    x0 = np.array([pos[a] for a in ag])

    def point(node, x):
        p = x[index[node]] if node in index else pos[node]
        return p

    def f_values(x):
        out = np.empty(len(edges))
        for i, (u, v, d) in enumerate(edges):
            pu, pv = point(u, x), point(v, x)
            D = max(pu.size, pv.size)
            diff = np.pad(pu, (0, D - pu.size)) - np.pad(pv, (0, D - pv.size))
            mod = d.get("modality", "range")
            kw = {"path_loss_exponent": d.get("path_loss_exponent", 2.0)} if mod == "rss" else {}
            out[i] = float(reg[mod].value(diff[None], **kw)[0])
        return out

    gens = np.random.default_rng(rng).spawn(len(edges))
    f0 = f_values(x0)
    theta = np.stack(
        [
            f0[i] + noise[d["link_class"]].sample(n_samples, rng=gens[i])
            for i, (_, _, d) in enumerate(edges)
        ]
    )  # (L, S)

    def loglik(x):
        res = theta - f_values(x)[:, None]
        total = np.zeros(n_samples)
        for i, (_, _, d) in enumerate(edges):
            bearing = d.get("modality", "range") == "bearing"
            r = np.angle(np.exp(1j * res[i])) if bearing else res[i]
            total += noise[d.get("link_class", "default")].logpdf(r)
        return total

    scores = np.empty((n_samples, 2 * N))
    for j in range(2 * N):  # parameter j = coordinate c of agent k
        c, k = divmod(j, N)
        e = np.zeros_like(x0)
        e[k, c] = h
        scores[:, j] = (loglik(x0 + e) - loglik(x0 - e)) / (2 * h)
    return scores


SAMPLES_PER_UNIT = 2000  # simulated data sets per sweep unit (about 20 ms)


def score_moments(G: nx.Graph, noise: Mapping, n_samples: int, rng) -> dict[str, np.ndarray]:
    """One sweep unit: sums over ``n_samples`` data sets of ``P = vec(s s^T)`` and ``P P^T``.

    ``s`` from :func:`score_samples`; ``n`` is the number of data sets.
    """
    scores = score_samples(G, noise, n_samples, rng=rng)
    P = (scores[:, :, None] * scores[:, None, :]).reshape(n_samples, -1)
    return {"n": n_samples, "p_sum": P.sum(axis=0), "pp_sum": P.T @ P}


@sweep_task("paper_checks.check_separation:score_task")  # its name in crlb 0.1
def score_task(params, rng) -> dict[str, np.ndarray]:
    """Sweep task: :func:`score_moments` of the network of ``params["modality"]``."""
    m = params["modality"]
    return score_moments(network(m), {m: NOISE[m]}, params["samples"], rng)


@dataclass(frozen=True)
class ScoreMoments:
    """Pooled sums of ``P = vec(s s^T)`` (shape (d d,)) and ``P P^T`` over ``n`` data sets."""

    n: int
    p: np.ndarray
    pp: np.ndarray

    @property
    def mean(self) -> np.ndarray:
        """The Monte Carlo ``E[s s^T]``, (d, d)."""
        d = math.isqrt(self.p.size)
        return (self.p / self.n).reshape(d, d)

    def linear(self, W: np.ndarray) -> tuple[float, float]:
        """Mean and standard error of ``<s s^T, W>`` over the data sets (ddof = 1)."""
        w = np.asarray(W, dtype=float).ravel()
        m = float(w @ self.p) / self.n
        var = (float(w @ self.pp @ w) - self.n * m * m) / (self.n - 1)
        return m, math.sqrt(max(var, 0.0) / self.n)

    def compare(self, F: np.ndarray) -> dict:
        """Entrywise z-scores of the Monte Carlo ``E[s s^T]`` against ``F``."""
        est = self.mean
        var = (np.diag(self.pp) - self.n * est.ravel() ** 2) / (self.n - 1)
        se = np.sqrt(np.maximum(var, 0.0) / self.n).reshape(est.shape)
        iu = np.triu_indices(F.shape[0])
        z = np.abs(est - F)[iu] / se[iu]
        return {"est": est, "max_z": float(z.max())}


def score_study(
    task, points: Sequence[Mapping], n_samples: int, *, seed: int, quick: bool
) -> list[ScoreMoments]:
    """Run a :func:`score_moments` task at each point through crlb.sweep (in-process when
    ``quick``, else on every core), ``n_samples`` data sets each."""
    ds = run_sweep(
        task,
        [{**p, "samples": SAMPLES_PER_UNIT} for p in points],
        replicates=math.ceil(n_samples / SAMPLES_PER_UNIT),
        seed=seed,
        workers=1 if quick else None,
        quiet=quick,
    )
    return [
        ScoreMoments(
            int(ds["n"].values[i].sum()),
            ds["p_sum"].values[i].sum(axis=0),
            ds["pp_sum"].values[i].sum(axis=0),
        )
        for i in range(len(points))
    ]


def _describe(noise) -> str:
    (w, los), (_, nlos) = noise.active()
    return (
        f"alpha = {w:g}, LOS N(0, {los.sigma:g}^2), NLOS ex-Gaussian(sigma = {nlos.sigma:g}, "
        f"tau = {nlos.tau:g})"
    )


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Monte Carlo of the score against ``g F_G`` for three modalities.

    Parameters
    ----------
    quick : bool
        6000 simulated data sets per modality instead of 60000.
    out : path, optional
        Directory for ``check_separation.md`` and ``.json``.

    Returns
    -------
    crlb.paper.CheckResult
    """
    S = 6000 if quick else 60000
    rows: list[Row] = []
    moments = score_study(
        score_task, [{"modality": m} for m in NOISE], S, seed=20240601, quick=quick
    )
    for (modality, noise), mom in zip(NOISE.items(), moments):
        G = network(modality)
        FG = geometry_matrix(G)
        g = fisher_information(noise)
        # g estimate: <s s^T, F_G> / <F_G, F_G> per sample, then its mean and s.e.
        g_hat, g_se = mom.linear(FG / np.sum(FG * FG))
        rows.append(
            Row(
                f"{modality}: g from E[s s^T] projected on F_G vs g(p_NOISE)",
                g,
                float(g_hat),
                se=float(g_se),
                tol=Z_SCALAR * float(g_se) / abs(g_hat),
                note=_describe(noise),
            )
        )
        tr, tr_se = mom.linear(np.eye(FG.shape[0]))  # |s|^2 per sample
        rows.append(
            Row(
                f"{modality}: Tr F = E[|s|^2] vs g Tr F_G",
                g * float(np.trace(FG)),
                tr,
                se=tr_se,
                tol=Z_SCALAR * tr_se / tr,
            )
        )
        cmp = mom.compare(g * FG)
        rows.append(
            Row(
                f"{modality}: largest |E[s s^T] - g F_G| over the 21 entries, in s.e.",
                cmp["max_z"],
                0.0,
                tol=Z_ENTRY,
                note="the paper/law column holds max |z| (the gap is absolute); every entry, "
                "not only the projection on F_G",
            )
        )
    result = CheckResult(
        name="check_separation",
        claim="Theorem 1: F = g(p_NOISE) F_G for range, bearing and RSS links with mixture noise",
        rows=rows,
    )
    return result.finish(out)


if __name__ == "__main__":
    check_main(main)
