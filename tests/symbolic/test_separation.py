"""The separation principle derived symbolically (crlb.symbolic.separation), the
derivation registry (crlb.symbolic.derive), g of the mixtures at the ends of alpha
against the numeric core, and the symbolic separation paper check."""

import math

import mpmath
import networkx as nx
import numpy as np
import pytest
import sympy as sp

import crlb
from crlb.errors import InvalidParameterError
from crlb.paper import symbolic_row
from crlb.paper.checks import check_symbolic_separation
from crlb.symbolic import noise as symnoise
from crlb.symbolic.derive import THEOREMS, Derivation, derive
from crlb.symbolic.separation import (
    boundary_terms,
    derive_separation,
    expectation_steps,
    independent_expectation,
    mixture_information_limit,
    score_mean_derivation,
)


def test_generic_derivation_verifies_every_step():
    d = derive_separation(n_links=3, n_params=2)
    assert d.checks and all(d.checks.values()), d.checks
    g = d.values["g"][None]
    F, FG = d.values["F"], d.values["F_G"][None]
    assert (F - g * FG).applyfunc(sp.expand).is_zero_matrix
    assert d.values["E[s]"] == 0
    assert str(d.result) == "g*F_G"


def test_expectation_rules_drop_cross_terms_and_keep_squares():
    s = sp.Function("s")
    n1, n2 = sp.symbols("n_1 n_2", real=True)
    a, b, g = sp.symbols("a b g")
    table = {s(n1): 0, s(n2): 0, s(n1) ** 2: g, s(n2) ** 2: g}
    expr = (a * s(n1) + b * s(n2)) ** 2
    assert independent_expectation(expr, [n1, n2], lambda v, h: table[h]) == sp.expand(
        g * (a**2 + b**2)
    )
    linear, factored = expectation_steps(expr, [n1, n2])
    assert linear.has(sp.Function("E")(s(n1) * s(n2)))
    assert factored.has(sp.Function("E")(s(n1)) * sp.Function("E")(s(n2)))


def test_expectation_refuses_a_factor_of_two_variables():
    x, y = sp.symbols("x y")
    with pytest.raises(InvalidParameterError, match="depends on several independent variables"):
        independent_expectation(sp.exp(x * y), [x, y], lambda v, h: h)


def test_score_mean_is_the_boundary_difference():
    steps = score_mean_derivation()
    p = sp.Function("p")
    LL, UL = sp.symbols("LL UL", real=True)
    assert steps[2][1].rhs == p(UL) - p(LL)
    assert steps[0][1].rhs != steps[1][1].rhs  # the cancellation is a visible step
    # the same identity on a concrete density: E[p'/p] = 0 for N(0, sigma^2) on the real line
    dens = symnoise.gaussian_density()
    n = symnoise.n
    assert sp.integrate(sp.diff(dens, n), (n, -sp.oo, sp.oo)) == 0


def test_boundary_terms_and_the_uniform_counterexample():
    b = boundary_terms()
    p, h = sp.Function("p"), sp.Function("h")
    LL, UL = sp.symbols("LL UL", real=True)
    eta = sp.Symbol("eta", real=True)
    f = sp.Function("f")(eta)
    assert sp.simplify(b.subs({p(UL): 0, p(LL): 0})) == 0
    # h = 1: the paper's condition p(UL) = p(LL) is enough
    assert sp.simplify(b.replace(h, sp.Lambda(sp.Symbol("x"), 1)).subs(p(UL), p(LL))) == 0
    d = derive_separation()
    assert d.values["uniform boundary"] == sp.Derivative(f, eta)


def test_heterogeneous_classes():
    d = derive_separation(3, 2, classes=("veh", "sat", "veh"))
    assert all(d.checks.values())
    gs, FG = d.values["g"], d.values["F_G"]
    assert (d.values["F"] - gs["veh"] * FG["veh"] - gs["sat"] * FG["sat"]).expand().is_zero_matrix
    with pytest.raises(InvalidParameterError, match="one label per link"):
        derive_separation(3, 2, classes=("veh",))


def test_on_a_network_the_score_gives_the_geometry_matrix():
    G = nx.Graph()
    G.add_node(1, pos=(0.0, 0.0))
    G.add_node(2, pos=(3.0, 1.0))
    G.add_node("a", pos=(1.0, 4.0), anchor=True)
    G.add_edge(1, 2, link_class="veh")
    G.add_edge(1, "a", link_class="sat", modality="bearing")
    G.add_edge(2, "a", link_class="veh", modality="rss", path_loss_exponent=2.5)
    d = derive_separation(graph=G)
    assert all(d.checks.values()), d.checks
    assert "F_G^sat = crlb.symbolic.geometry_matrix(G, link_class='sat')" in d.checks
    # numerically: sum_c g_c F_G^c at the graph's positions is crlb.fisher_matrix
    noise = {"veh": crlb.Gaussian(0.5), "sat": crlb.Gaussian(2.0)}
    pos = crlb.symbolic.position_symbols(G)
    at = {s: v for a in (1, 2) for s, v in zip(pos[a], G.nodes[a]["pos"])}
    total = sum(
        (
            crlb.fisher_information(noise[c]) * d.values["F_G"][c].subs(d.values["gradients"])
            for c in ("veh", "sat")
        ),
        sp.zeros(4, 4),
    )
    got = np.array(total.subs(at).evalf(), dtype=float)
    # float64 evaluation of the same closed forms: rounding only
    np.testing.assert_allclose(got, crlb.fisher_matrix(G, noise), rtol=1e-12, atol=1e-14)


def test_gaussian_g_matches_numeric_core():
    s = symnoise.sigma
    for sd in (0.1, 2.0, 30.0):
        exact = float(symnoise.gaussian_fisher_information().subs(s, sd))
        assert crlb.fisher_information(crlb.Gaussian(sd)) == pytest.approx(exact, rel=1e-15)


@pytest.mark.parametrize(("sd", "tau"), [(1.0, 3.0), (10.0, 5.0), (0.5, 0.05)])
def test_mixture_limits_match_numeric_core(sd, tau):
    s, t = symnoise.sigma, symnoise.tau
    los, exg = crlb.Gaussian(sd), crlb.ExGaussian(sd, tau=tau)
    gauss_nlos = crlb.Gaussian(math.sqrt(sd**2 + tau**2), loc=tau)
    one = float(mixture_information_limit(1).subs(s, sd))
    # at alpha = 1 the core returns the closed form of the LOS Gaussian: equal to rounding
    assert crlb.los_nlos_information(1.0, los, exg) == pytest.approx(one, rel=1e-14)
    zero_g = float(mixture_information_limit(0, nlos="gaussian").subs({s: sd, t: tau}))
    assert crlb.los_nlos_information(0.0, los, gauss_nlos) == pytest.approx(zero_g, rel=1e-14)
    # continuity at alpha -> 0 through the quadrature path: |g(a) - g(0)| <= a |dg/da| + O(a^2);
    # with a = 1e-9 and the core's documented 1e-8 quadrature accuracy, 1e-7 is safe.
    near = crlb.los_nlos_information(1e-9, los, gauss_nlos)
    assert near == pytest.approx(zero_g, rel=1e-7)
    # ex-Gaussian at alpha = 0: the symbolic integrand, integrated by mpmath at 30 digits
    integrand = symnoise.numeric_integrands("mpmath").g_integrand
    with mpmath.workdps(30):
        pts = [-40 * sd, -8 * sd, 0, 8 * sd, 8 * sd + 40 * tau, 8 * sd + 400 * tau]
        ref = mpmath.quad(lambda x: integrand(x, 0, sd, tau), pts)
    # the core documents 1e-8 relative accuracy for its quadrature
    assert crlb.fisher_information(exg) == pytest.approx(float(ref), rel=1e-8)
    integral = mixture_information_limit(0)
    assert isinstance(integral, sp.Integral)


def test_mixture_limit_errors():
    with pytest.raises(InvalidParameterError, match="nlos must be"):
        mixture_information_limit(0, nlos="laplace")
    with pytest.raises(InvalidParameterError, match="at must be 0 or 1"):
        mixture_information_limit(2, nlos="gaussian")


def test_registry_knows_the_four_theorems_and_prints_them():
    assert THEOREMS == ("separation", "anchor-law", "agent-law", "ins")
    d = derive("separation", n_links=2, n_params=1)
    assert isinstance(d, Derivation)
    assert d.seconds > 0
    text, tex = d.text(), d.latex()
    assert text.startswith("Separation principle") and "Verified:" in text
    assert tex.count(r"\item") == len(d.steps) and r"\begin{enumerate}" in tex
    assert "ell" in d.text(use_unicode=False)
    # descriptions are escaped for LaTeX text mode: "w ~ N(0, sigma^2)" keeps its tilde
    assert r"w \textasciitilde{} N(0, sigma\^{}2)" in derive("ins", n_steps=2, dim=1).latex()
    with pytest.raises(InvalidParameterError, match="unknown theorem 'theorem-9'; known: separ"):
        derive("theorem-9")


def test_symbolic_row_verdicts():
    x = sp.Symbol("x")
    assert symbolic_row("same", (x + 1) ** 2, x**2 + 2 * x + 1, at={x: 2}).verdict == "PASS"
    row = symbolic_row("wrong", x, 2 * x, at={x: 3}, erratum="doubled")
    assert (row.verdict, row.paper, row.exact, row.kind) == ("ERRATUM", 3.0, 6.0, "symbolic")
    assert symbolic_row("unknown", x, 2 * x, at={x: 3}).verdict == "FAIL"
    m = symbolic_row("matrix", sp.Matrix([[1, x]]), sp.Matrix([[1, -x]]), at={x: 2}, erratum="s")
    assert (m.paper, m.exact) == (2.0, -2.0) and "entry (0, 1)" in m.note
    with pytest.raises(InvalidParameterError, match="the paper's matrix is"):
        symbolic_row("shape", sp.eye(2), sp.eye(3))


def test_paper_check_runs_and_finds_the_regularity_erratum(tmp_path):
    r = check_symbolic_separation.main(quick=True, out=tmp_path)
    assert r.passed and r.verdict == "ERRATUM"
    assert all(row.kind == "symbolic" for row in r.rows)
    errata = [row for row in r.rows if row.verdict == "ERRATUM"]
    assert len(errata) == 1 and "uniform" in errata[0].claim
    assert all(row.gap == 0 for row in r.rows if row.verdict == "PASS")
    assert (tmp_path / "check_symbolic_separation.tex").read_text().startswith("%")
