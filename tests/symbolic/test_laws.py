"""The scaling laws' limits derived symbolically (crlb.symbolic.laws): moments, the
Appendix A and B blocks and expectations, the exact Schur-complement expectation
checked by Monte Carlo and against the numeric core, and the paper checks."""

import networkx as nx
import numpy as np
import pytest
import sympy as sp

import crlb
from crlb.errors import InvalidParameterError
from crlb.paper.checks import check_symbolic_agent_law, check_symbolic_anchor_law
from crlb.symbolic.laws import (
    K,
    M,
    N,
    agent_law_blocks,
    angle_expectation,
    angle_moment,
    derive_agent_law,
    derive_anchor_law,
    exact_agent_increment,
    finite_radius_increment,
    neighbour_fraction,
    paper_agent_increment,
    translation_eigenvalues,
    uniform_moments,
)


def _grid_mean(f, n=64):
    """Mean over U(0, 2 pi) by the periodic trapezoid rule: exact for trig polynomials
    of degree < n, an independent route to the sympy integrals."""
    phi = 2 * np.pi * np.arange(n) / n
    return float(np.mean(f(phi)))


def test_moments_by_integration_and_by_the_trapezoid_rule():
    m = uniform_moments()
    expected = {
        "E[cos^2]": 0.5,
        "E[sin^2]": 0.5,
        "E[cos sin]": 0,
        "E[cos^4]": 3 / 8,
        "E[cos^2 sin^2]": 1 / 8,
        "E[cos^3 sin]": 0,
        "E[cos sin^3]": 0,
    }
    assert {k: sp.nsimplify(v) for k, v in m.items()} == {
        k: sp.nsimplify(v) for k, v in expected.items()
    }
    for a in range(5):
        for b in range(5):
            grid = _grid_mean(lambda p, a=a, b=b: np.cos(p) ** a * np.sin(p) ** b)
            assert float(angle_moment(a, b)) == pytest.approx(grid, abs=1e-15)
    with pytest.raises(InvalidParameterError, match="a must be an integer >= 0"):
        angle_moment(-1, 0)


def test_angle_expectation_of_two_independent_angles():
    a, b = sp.symbols("a b", real=True)
    expr = (sp.cos(a) ** 2 * sp.cos(b) ** 2 + sp.sin(2 * a) * sp.sin(b)) ** 2
    n = 32
    p = 2 * np.pi * np.arange(n) / n
    A, B = np.meshgrid(p, p)
    grid = np.mean((np.cos(A) ** 2 * np.cos(B) ** 2 + np.sin(2 * A) * np.sin(B)) ** 2)
    assert float(angle_expectation(expr, [a, b])) == pytest.approx(grid, abs=1e-14)


def test_neighbour_fraction_by_monte_carlo():
    assert neighbour_fraction() == sp.pi * sp.Symbol("R", positive=True) ** 2 / sp.Symbol(
        "A", positive=True
    )
    gen = np.random.default_rng(5)
    R, side, n = 0.1, 1.0, 400_000
    x = gen.uniform(0, side, (n, 2))
    d = np.abs(x - 0.5)
    inside = np.hypot(d[:, 0], d[:, 1]) <= R
    p = np.pi * R**2 / side**2
    se = np.sqrt(p * (1 - p) / n)
    assert abs(inside.mean() - p) < 5 * se  # 5 standard errors: false alarm rate ~6e-7


def test_anchor_law_derivation_checks():
    for n_agents, n_new in ((1, 1), (2, 2), (3, 1)):
        d = derive_anchor_law(n_agents, n_new)
        assert all(d.checks.values()), d.checks
        assert (
            d.values["E[increment]"] - sp.Rational(n_new, 2) * sp.eye(2 * n_agents)
        ).is_zero_matrix


@pytest.mark.parametrize(("n_agents", "n_anchors", "n_new"), [(2, 1, 2), (3, 0, 1), (1, 2, 1)])
def test_agent_law_derivation_checks(n_agents, n_anchors, n_new):
    d = derive_agent_law(n_agents, n_anchors, n_new)
    assert all(d.checks.values()), d.checks


def test_agent_law_blocks_reassemble_the_graph_matrix():
    b = agent_law_blocks(2, 1, 2)
    top = (b["F_G"] + b["Delta11"]).row_join(b["Delta12"])
    whole = top.col_join(b["Delta12"].T.row_join(b["Delta22"]))
    assert (whole - b["F~_G"]).is_zero_matrix


def test_exact_and_paper_increments_in_closed_form():
    diag_p, off_p = paper_agent_increment()
    c = exact_agent_increment()
    assert sp.simplify(diag_p - c * (1 - 1 / K)) == 0  # the diagonals agree exactly
    assert sp.simplify(off_p + c / K - (-1 / (2 * K * (K - 1)))) == 0
    # large K: the paper's entries are the first order in 1/K of the exact ones
    x = sp.Symbol("x", positive=True)
    assert sp.series((off_p + c / K).subs(K, 1 / x), x, 0, 2).removeO() == 0
    lam_p, lam_e = translation_eigenvalues()
    assert lam_p.subs({N: 3, M: 0}) == sp.Rational(-1, 6) and lam_e.subs({N: 3, M: 0}) == 0


def _star_schur(phis):
    """Schur increment of one new agent linked to K nodes at angles phis (B, K); the first
    n_agents are agents. Direct numpy linear algebra from the definition."""
    u = np.stack([np.cos(phis), np.sin(phis)], -1)  # (B, K, 2)
    gram = np.einsum("bki,bkj->bij", u, u)
    h = np.einsum("bki,bij,blj->bkl", u, np.linalg.inv(gram), u)
    return u, h


@pytest.mark.parametrize(("n_agents", "n_anchors"), [(2, 1), (3, 0), (3, 2)])
def test_exact_expectation_by_monte_carlo(n_agents, n_anchors):
    """E[S] for i.i.d. uniform angles against (K-2)/(2(K-1)) (I - J/K); the paper's eqn (H)
    off-diagonal differs by 1/(2K(K-1)), hundreds of standard errors."""
    Kv = n_agents + n_anchors
    B = 200_000
    gen = np.random.default_rng(17 + Kv)
    u, h = _star_schur(gen.uniform(0, 2 * np.pi, (B, Kv)))
    ua = u[:, :n_agents]
    # xx block of S = A - b Delta22^-1 b^T: delta_kl c_k^2 - h_kl c_k c_l (and the xy block)
    hxx = h[:, :n_agents, :n_agents]
    Sxx = np.einsum("bk,kl->bkl", ua[..., 0] ** 2, np.eye(n_agents)) - hxx * (
        ua[:, :, None, 0] * ua[:, None, :, 0]
    )
    Sxy = np.einsum("bk,kl->bkl", ua[..., 0] * ua[..., 1], np.eye(n_agents)) - hxx * (
        ua[:, :, None, 0] * ua[:, None, :, 1]
    )
    exact = np.array(exact_agent_increment(n_agents).subs(K, Kv), dtype=float)
    paper = np.array(paper_agent_increment(n_agents).subs(K, Kv), dtype=float)
    mean, se = Sxx.mean(0), Sxx.std(0) / np.sqrt(B)
    # 5 standard errors per entry: a false alarm has probability below 1e-5 over the entries
    assert np.all(np.abs(mean - exact[:n_agents, :n_agents]) < 5 * se + 1e-12)
    assert np.all(np.abs(Sxy.mean(0)) < 5 * Sxy.std(0) / np.sqrt(B) + 1e-12)
    off = ~np.eye(n_agents, dtype=bool)
    assert np.all(np.abs(mean - paper[:n_agents, :n_agents])[off] > 50 * se[off])


def test_schur_increment_from_the_numeric_core():
    """The numpy construction above is the numeric core's Schur complement."""
    gen = np.random.default_rng(8)
    for _ in range(3):
        phis = gen.uniform(0, 2 * np.pi, 4)
        G = nx.Graph()
        G.add_node("z", pos=(0.0, 0.0))
        for k, p in enumerate(phis[:3]):
            G.add_node(k, pos=(2.0 * np.cos(p), 2.0 * np.sin(p)))
        G.add_node("a", pos=(3.0 * np.cos(phis[3]), 3.0 * np.sin(phis[3])), anchor=True)
        G.add_edges_from([("z", 0), ("z", 1), ("z", 2), ("z", "a")])
        F = crlb.geometry_matrix(G)  # agents z, 0, 1, 2 -> [x_z, x_0.., y_z, y_0..]
        keep = [1, 2, 3, 5, 6, 7]
        drop = [0, 4]
        S = F[np.ix_(keep, keep)] - F[np.ix_(keep, drop)] @ np.linalg.solve(
            F[np.ix_(drop, drop)], F[np.ix_(drop, keep)]
        )
        u, h = _star_schur(phis[None, :])
        c = u[0, :3, 0]
        Sxx = np.diag(c**2) - h[0, :3, :3] * np.outer(c, c)
        np.testing.assert_allclose(S[:3, :3], Sxx, atol=1e-12)  # rounding of a 2x2 solve


def test_paper_increment_is_indefinite_without_anchors():
    Nn = 3
    paper = np.array(paper_agent_increment(Nn).subs(K, Nn), dtype=float)
    exact = np.array(exact_agent_increment(Nn).subs(K, Nn), dtype=float)
    assert np.linalg.eigvalsh(paper).min() == pytest.approx(-1 / (2 * Nn))
    assert np.linalg.eigvalsh(exact).min() == pytest.approx(0, abs=1e-15)


def test_finite_radius_pairs_without_a_shared_neighbour_get_nothing():
    S, zero = finite_radius_increment()
    assert zero
    assert S[0, 1] != 0  # agents 1 and 2 share the new agent


def test_jensen_gap_of_the_anchor_law():
    """E tr (sum_a u u^T)^-1 exceeds the law 4/M~ and matches (4/M~)(1 + 1/M~) better."""
    Mt, B = 20, 100_000
    gen = np.random.default_rng(21)
    phis = gen.uniform(0, 2 * np.pi, (B, Mt))
    uu = np.stack([np.cos(phis), np.sin(phis)], -1)
    tr = np.trace(np.linalg.inv(np.einsum("bki,bkj->bij", uu, uu)), axis1=1, axis2=2)
    mean, se = tr.mean(), tr.std() / np.sqrt(B)
    law, second = 4 / Mt, 4 / Mt * (1 + 1 / Mt)
    assert mean > law + 5 * se
    assert abs(mean - second) < abs(mean - law)


def test_agent_law_input_errors():
    with pytest.raises(InvalidParameterError, match="at least 2 links"):
        derive_agent_law(1, 0, 1)
    with pytest.raises(InvalidParameterError, match="n_new must be an integer >= 1"):
        derive_agent_law(2, 1, 0)


def test_anchor_paper_check():
    r = check_symbolic_anchor_law.main(quick=True)
    assert r.passed and r.verdict == "ERRATUM"
    errata = {row.claim.split(":")[0] for row in r.rows if row.verdict == "ERRATUM"}
    assert errata == {"Theorem 2", "Appendix A", "proof sketch of Theorem 2"}
    assert all(row.kind == "symbolic" for row in r.rows)


def test_agent_paper_check(tmp_path):
    r = check_symbolic_agent_law.main(quick=True, out=tmp_path)
    assert r.passed and r.verdict == "ERRATUM"
    errata = [row.claim for row in r.rows if row.verdict == "ERRATUM"]
    assert len(errata) == 6
    assert any("off-diagonal" in c for c in errata) and any("1/g" in c for c in errata)
    off = next(row for row in r.rows if "off-diagonal entry" in row.claim)
    assert (off.paper, off.exact) == (pytest.approx(-1 / 6), pytest.approx(-1 / 12))
    assert len(r.artifacts) == 2
