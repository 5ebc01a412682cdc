"""Theorem 1 (separation principle), derived symbolically.

Claim (Section V, Theorem 1 and its proof): for independent measurement noise
of density p, differentiable on its support [LL, UL] with p(UL) = p(LL), the
Fisher matrix is F = g(p) F_G with g(p) = E[(d/dn ln p)^2], where F_G depends
only on the geometry; its range entries are sum_i cos^2(phi_ki) on the
diagonal, -cos^2(phi_km) off it and sin cos on the cross blocks; with two
link classes F = g_veh F_G^veh + g_sat F_G^sat.

:func:`crlb.symbolic.separation.derive_separation` derives F from the
log-likelihood with explicit expectation rules (E[s] = p(UL) - p(LL) by
integration, E[s^2] = g, independence). The check compares, exactly:

* E[p'/p] with the paper's 0, and F with g F_G (generic f_l, and a small
  network with range, bearing and RSS links in two classes);
* the proof's angle formulas with the symbolic F_G of a 4-node network;
* g of the Gaussian and of the mixtures at alpha = 1;
* the regularity assumption: Leibniz's rule shows the Cramer-Rao argument
  needs p(LL) = p(UL) = 0, and the paper's example of a density meeting the
  assumption, the uniform, gives Cov(theta, score) = 0 instead of f'.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import sympy as sp

from crlb.paper import CheckResult, check_main, symbolic_row
from crlb.symbolic import noise as symnoise
from crlb.symbolic.geometry import geometry_matrix, paper_geometry_matrix, position_symbols
from crlb.symbolic.separation import derive_separation, mixture_information_limit

NAME = "check_symbolic_separation"
CLAIM = "Theorem 1: F = g(p) F_G, g = E[(ln p)'^2], under p(UL) = p(LL)"


def _network() -> nx.Graph:
    """Two agents, two anchors; range, bearing and RSS links; classes veh and sat."""
    G = nx.Graph()
    G.add_node(1, pos=(0.0, 0.0))
    G.add_node(2, pos=(3.0, 1.0))
    G.add_node("a", pos=(1.0, 4.0), anchor=True)
    G.add_node("b", pos=(-2.0, 1.0), anchor=True)
    G.add_edge(1, 2, link_class="veh")
    G.add_edge(1, "a", link_class="sat")
    G.add_edge(2, "a", link_class="sat", modality="bearing")
    G.add_edge(2, "b", link_class="veh", modality="rss", path_loss_exponent=3.0)
    return G


def main(quick: bool = False, out: str | Path | None = None) -> CheckResult:
    """Run the check (``quick`` is accepted for the common interface; it is always fast)."""
    result = CheckResult(NAME, CLAIM)
    rows = result.rows
    d = derive_separation()
    at = {v: sp.Rational(i + 2, 7) for i, v in enumerate(d.values["gradients"])}
    g = d.values["g"][None]
    at[g] = 3
    rows.append(
        symbolic_row("E[p'/p] under p(UL) = p(LL) (proof of Theorem 1)", 0, d.values["E[s]"], at=at)
    )
    rows.append(
        symbolic_row(
            "F = g F_G, L = 2 generic links, 2 parameters (Theorem 1)",
            g * d.values["F_G"][None],
            d.values["F"],
            at=at,
        )
    )
    het = derive_separation(3, 2, classes=("veh", "sat", "sat"))
    at_h = {v: sp.Rational(i + 1, 5) for i, v in enumerate(het.values["gradients"])}
    gs = het.values["g"]
    at_h.update({gs["veh"]: 2, gs["sat"]: 5})
    rows.append(
        symbolic_row(
            "F = g_veh F_G^veh + g_sat F_G^sat (two link classes)",
            gs["veh"] * het.values["F_G"]["veh"] + gs["sat"] * het.values["F_G"]["sat"],
            het.values["F"],
            at=at_h,
        )
    )
    G = _network()
    net = derive_separation(graph=G)
    pos = position_symbols(G)
    at_g = {s: sp.Rational(repr(v)) for n in (1, 2) for s, v in zip(pos[n], G.nodes[n]["pos"])}
    for c in ("veh", "sat"):
        rows.append(
            symbolic_row(
                f"F_G^{c} from the score = crlb.symbolic.geometry_matrix (range/bearing/RSS)",
                net.values["F_G"][c].subs(net.values["gradients"]),
                geometry_matrix(G, link_class=c),
                at=at_g,
            )
        )
    A = nx.Graph()
    A.add_nodes_from([(1, {"pos": (0.0, 0.0)}), (2, {"pos": (2.0, 1.0)})])
    A.add_nodes_from([("a", {"pos": (0.0, 3.0), "anchor": True})])
    A.add_nodes_from([("b", {"pos": (3.0, -1.0), "anchor": True})])
    A.add_edges_from([(1, 2), (1, "a"), (2, "a"), (2, "b")])
    FA = geometry_matrix(A, form="angles")
    at_a = {s: sp.Rational(i + 1, 3) for i, s in enumerate(sorted(FA.free_symbols, key=str))}
    rows.append(
        symbolic_row(
            "proof of Theorem 1: F_G entries sum cos^2 phi_ki, -cos^2 phi_km, sin cos",
            paper_geometry_matrix(A),
            FA,
            at=at_a,
        )
    )
    s, t = symnoise.sigma, symnoise.tau
    rows.append(
        symbolic_row(
            "g(N(0, sigma^2)) = 1/sigma^2",
            1 / s**2,
            symnoise.gaussian_fisher_information(),
            at={s: 2},
        )
    )
    for nlos in ("exgaussian", "gaussian"):
        rows.append(
            symbolic_row(
                f"1/g -> sigma^2 as alpha -> 1 (Fig. 5, {nlos} NLOS)",
                s**2,
                1 / mixture_information_limit(1, nlos=nlos),
                at={s: 2, t: 3},
            )
        )
    fprime = sp.Derivative(
        sp.Function("f")(sp.Symbol("eta", real=True)), sp.Symbol("eta", real=True)
    )
    rows.append(
        symbolic_row(
            "Theorem 1's assumption p(UL) = p(LL) makes the CRLB valid (the paper: it holds "
            "for the uniform): boundary term of dE[theta]/d(eta), uniform noise",
            0,
            d.values["uniform boundary"],
            at={fprime: 1},
            erratum=(
                "Leibniz's rule gives d/d(eta) E[h(theta)] = E[h score] + f' (h(UL+f) p(UL) - "
                "h(LL+f) p(LL)); the Cramer-Rao inequality needs the boundary term to vanish "
                "for every unbiased estimator h, i.e. p(LL) = p(UL) = 0. p(UL) = p(LL) only "
                "gives E[score] = 0; for uniform noise (p(UL) = p(LL) = 1/(2a)) and h = theta "
                "the term is f'(eta) (shown here for f' = 1), so Cov(theta, score) = 0 and the "
                "paper's formula would give g = 0; crlb raises IrregularDensityError"
            ),
        )
    )
    if out is not None:
        result.artifacts += d.write(out, NAME)
    return result.finish()  # prints the table; the derivation holds the files


if __name__ == "__main__":  # pragma: no cover
    check_main(main)
