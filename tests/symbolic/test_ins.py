"""F_INS derived symbolically (crlb.symbolic.ins): both routes, the numeric core
(crlb.mobile), Monte Carlo of the score, the Appendix C errata, and the paper check."""

import importlib

import numpy as np
import pytest
import sympy as sp

from crlb.errors import InvalidParameterError
from crlb.paper.checks import check_symbolic_ins
from crlb.symbolic.ins import derive_ins, ins_information, ins_symbols, paper_ins_information, sigma


@pytest.mark.parametrize(("T", "N", "d"), [(1, 1, 2), (2, 1, 1), (3, 2, 2), (4, 1, 3)])
def test_score_route_equals_hessian_route(T, N, d):
    a = ins_information(T, n_agents=N, dim=d)
    b = ins_information(T, n_agents=N, dim=d, route="hessian")
    assert a.shape == (T * N * d, T * N * d)
    assert (a - b).is_zero_matrix


def test_structure_end_blocks_interior_and_null_space():
    T, N, d = 4, 2, 2
    F = ins_information(T, n_agents=N, dim=d)
    n = N * d
    for t in range(T):
        for i in range(n):
            expected = (1 if t in (0, T - 1) else 2) / sigma**2
            assert F[t * n + i, t * n + i] == expected
            if t + 1 < T:
                assert F[t * n + i, (t + 1) * n + i] == -1 / sigma**2
    # a common translation of all steps (one coordinate of one agent) is not observed
    ones = sp.Matrix([1 if i % n == 0 else 0 for i in range(T * n)])
    assert (F * ones).is_zero_matrix
    assert ins_information(1, dim=2).is_zero_matrix


def test_against_numeric_mobile_core():
    mobile = pytest.importorskip("crlb.mobile", reason="crlb.mobile (numeric F_INS) not present")
    if not hasattr(mobile, "ins_information"):
        pytest.skip("crlb.mobile has no ins_information yet")
    for T, N, d, s in ((3, 2, 2, 0.37), (5, 1, 3, 2.5), (1, 2, 2, 1.0)):
        exact = np.array(ins_information(T, n_agents=N, dim=d).subs(sigma, s), dtype=float)
        numeric = mobile.ins_information(N, T, s, dim=d)
        numeric = numeric.toarray() if hasattr(numeric, "toarray") else np.asarray(numeric)
        # the same rational entries 1/s^2, 2/s^2 in float64: equal to rounding
        np.testing.assert_allclose(numeric, exact, rtol=1e-14, atol=0)


def test_monte_carlo_score_outer_product():
    """Sample the INS readings, form the score of the Gaussian log-likelihood numerically,
    average its outer product: F_INS within 5 Monte Carlo standard errors."""
    T, s, B = 4, 0.5, 200_000
    gen = np.random.default_rng(3)
    w = gen.normal(0.0, s, (B, T - 1))  # one agent, one coordinate
    score = np.zeros((B, T))
    score[:, 1:] += w / s**2  # d/du_t of -(s_t - u_t + u_{t-1})^2 / (2 s^2) = w_t / s^2
    score[:, :-1] -= w / s**2
    outer = score[:, :, None] * score[:, None, :]
    mean, se = outer.mean(0), outer.std(0) / np.sqrt(B)
    exact = np.array(ins_information(T, dim=1).subs(sigma, s), dtype=float)
    assert np.all(np.abs(mean - exact) < 5 * se + 1e-12)


def test_paper_matrix_is_positive_definite_and_double_counts():
    T = 3
    paper = paper_ins_information(T, dim=1)
    F = ins_information(T, dim=1)
    assert (paper - F)[0, 0] == 1 / sigma**2 and (paper - F)[1, 1] == 0
    lam = np.linalg.eigvalsh(np.array(paper.subs(sigma, 1), dtype=float))
    assert lam.min() == pytest.approx(2 - np.sqrt(2))
    assert np.linalg.eigvalsh(np.array(F.subs(sigma, 1), dtype=float)).min() == pytest.approx(
        0, abs=1e-15
    )


def test_derivation_checks_and_symbols():
    d = derive_ins(3, 1, 2)
    assert all(d.checks.values()), d.checks
    assert ins_symbols(2, n_agents=2, dim=1) == list(sp.symbols("x1_1 x2_1 x1_2 x2_2", real=True))
    one = derive_ins(1, 1, 1)
    assert one.result.is_zero_matrix


def test_input_errors():
    with pytest.raises(InvalidParameterError, match="n_steps must be an integer >= 1"):
        ins_information(0)
    with pytest.raises(InvalidParameterError, match="dim must be 1, 2 or 3"):
        ins_information(2, dim=4)
    with pytest.raises(InvalidParameterError, match="route must be"):
        ins_information(2, route="fisher")


def test_paper_check():
    r = check_symbolic_ins.main(quick=True)
    assert r.passed and r.verdict == "ERRATUM"
    verdicts = {row.claim: row.verdict for row in r.rows}
    assert verdicts["Appendix C: F_INS diagonal at t = 1 (and t = T)"] == "ERRATUM"
    assert verdicts["Appendix C: F_INS diagonal, 1 < t < T"] == "PASS"
    if importlib.util.find_spec("crlb.mobile") is not None:
        assert any("crlb.mobile" in c for c in verdicts)
