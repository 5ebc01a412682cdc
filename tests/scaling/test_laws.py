"""Tests of crlb.scaling: rho, the anchor and agent laws, validity, Schur complements."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from crlb.errors import InvalidParameterError, NotLocalizableError
from crlb.scaling import (
    LawNotApplicableError,
    agent_law,
    agent_law_corollary,
    agent_law_correction,
    agent_law_eigenvalues,
    agent_law_trace,
    anchor_law,
    is_information_matrix,
    rho_disk,
    rho_square,
    rho_torus,
    schur_complement,
)


def _spd(n: int, rng, cond: float = 100.0) -> np.ndarray:
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return (Q * np.geomspace(1.0, cond, n)) @ Q.T


# ------------------------------------------------------------------------ rho


def test_rho_disk_is_pi_r2_over_a_and_refuses_non_probabilities():
    assert rho_disk(3.0, 100.0) == pytest.approx(math.pi * 9 / 100, rel=1e-15)
    with pytest.raises(InvalidParameterError, match=r"pi R\^2 / A = 3\.142 > 1"):
        rho_disk(1.0, 1.0)
    with pytest.raises(InvalidParameterError, match="radius must be a positive"):
        rho_disk(-1.0, 1.0)


def _square_cdf_quadrature(r: float) -> float:
    """4 int int (1-x)(1-y) over {x^2 + y^2 <= r^2} in [0,1]^2, by nested adaptive quadrature."""

    def inner(x):
        top = min(1.0, math.sqrt(max(r * r - x * x, 0.0)))
        return (1 - x) * (top - top * top / 2)

    val, _ = quad(inner, 0.0, min(r, 1.0), points=[math.sqrt(max(r * r - 1, 0.0))], limit=200)
    return 4.0 * val


@pytest.mark.parametrize("r", [0.05, 0.3, 0.7, 1.0, 1.1, 1.3, 1.4])
def test_rho_square_matches_the_distance_cdf_by_quadrature(r):
    # the closed form against an independent numerical integration (1e-10 absolute:
    # quad's estimate on a smooth 1-D integrand)
    assert rho_square(r * 7.0, 7.0) == pytest.approx(_square_cdf_quadrature(r), abs=1e-10)


def test_rho_square_and_torus_by_monte_carlo():
    rng = np.random.default_rng(0)
    n = 400_000
    a, b = rng.uniform(0, 1, (n, 2)), rng.uniform(0, 1, (n, 2))
    d = a - b
    for R in (0.2, 0.45, 0.6, 0.69):
        p_sq = np.mean(np.hypot(*d.T) <= R)
        dt = d - np.round(d)
        p_t = np.mean(np.hypot(*dt.T) <= R)
        for p, exact in ((p_sq, rho_square(R, 1.0)), (p_t, rho_torus(R, 1.0))):
            se = math.sqrt(exact * (1 - exact) / n)
            assert abs(p - exact) < 5 * se  # binomial standard error, 5 s.e.


def test_rho_continuity_and_limits():
    assert rho_torus(0.5, 1.0) == pytest.approx(rho_disk(0.5, 1.0), rel=1e-15)
    assert rho_torus(0.5 + 1e-12, 1.0) == pytest.approx(rho_disk(0.5, 1.0), rel=1e-9)
    assert rho_torus(math.sqrt(0.5) - 1e-12, 1.0) == pytest.approx(1.0, abs=1e-9)
    assert rho_square(1.0 + 1e-12, 1.0) == pytest.approx(rho_square(1.0, 1.0), abs=1e-9)
    assert rho_square(math.sqrt(2) - 1e-12, 1.0) == pytest.approx(1.0, abs=1e-9)
    assert rho_square(math.inf, 1.0) == rho_torus(math.inf, 1.0) == 1.0
    # the square loses area at the boundary
    assert rho_square(0.2, 1.0) < rho_torus(0.2, 1.0)


# ------------------------------------------------------------------ anchor law


def test_anchor_law_equals_trace_of_shifted_inverse():
    rng = np.random.default_rng(1)
    F = _spd(8, rng)
    for m in (0, 3, 50):
        direct = np.trace(np.linalg.inv(F + 0.5 * 0.3 * m * np.eye(8))) / 2.0
        assert anchor_law(F, m, 0.3, g=2.0) == pytest.approx(direct, rel=1e-12)


def test_anchor_law_broadcasts_over_stacks_and_levels():
    rng = np.random.default_rng(2)
    F = np.stack([_spd(6, rng) for _ in range(3)])
    out = anchor_law(F, [1, 10], 0.5)
    assert out.shape == (3, 2)
    assert out[2, 1] == pytest.approx(anchor_law(F[2], 10, 0.5), rel=1e-14)


def test_anchor_law_refuses_singular_f_and_bad_rho():
    F = np.diag([1.0, 0.0])
    with pytest.raises(LawNotApplicableError, match="full rank") as info:
        anchor_law(F, 10, 0.1)
    assert info.value.condition == "F_G full rank"
    with pytest.raises(InvalidParameterError, match=r"probability .* not pi R\^2"):
        anchor_law(np.eye(2), 10, math.pi * 30.0**2)
    with pytest.raises(InvalidParameterError, match="not symmetric"):
        anchor_law(np.array([[1.0, 0.5], [0.0, 1.0]]), 1, 0.5)
    with pytest.raises(InvalidParameterError, match="n_new_anchors"):
        anchor_law(np.eye(2), 1.5, 0.5)


# ------------------------------------------------------------------- agent law


@pytest.mark.parametrize("N, M, rho", [(5, 3, 1.0), (10, 40, 0.5), (3, 1, 1.0)])
def test_correction_eigenvalues_closed_form(N, M, rho):
    C = agent_law_correction(N, M, 7, rho)
    lam = np.linalg.eigvalsh(C)
    bulk, trans = agent_law_eigenvalues(N, M, 7, rho)
    np.testing.assert_allclose(lam[:2], trans, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lam[2:], bulk, rtol=1e-12)
    # the translation directions carry the smallest eigenvalue
    v = np.concatenate([np.ones(N), np.zeros(N)]) / math.sqrt(N)
    assert v @ C @ v == pytest.approx(float(trans), rel=1e-12, abs=1e-12)


def test_correction_invalid_below_n_plus_one_and_psd_at_the_boundary():
    with pytest.raises(LawNotApplicableError, match=r"rho \(N \+ M\) = .* < N \+ 1 = 21") as e:
        agent_law_correction(20, 4, 10, 0.3)
    assert e.value.condition == "rho (N + M) >= N + 1"
    assert e.value.values["K"] == pytest.approx(7.2)
    with pytest.raises(LawNotApplicableError, match="translation invariance"):
        agent_law_correction(5, 0, 1, 1.0)
    C = agent_law_correction(5, 1, 10, 1.0)  # K = N + 1 exactly: PSD and singular
    assert np.linalg.eigvalsh(C)[0] == pytest.approx(0.0, abs=1e-12)
    assert is_information_matrix(C)
    # no new agents: nothing to validate
    assert not agent_law_correction(5, 0, 0, 1.0).any()


@settings(max_examples=25, deadline=None)
@given(
    N=st.integers(2, 8),
    M=st.integers(2, 30),
    n_new=st.integers(0, 500),
    g=st.floats(0.01, 100.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_agent_law_trace_woodbury_equals_direct_inverse(N, M, n_new, g, seed):
    rng = np.random.default_rng(seed)
    F = _spd(2 * N, rng)
    rho = 1.0
    C = agent_law_correction(N, M, n_new, rho)
    direct = np.trace(np.linalg.inv(F + C)) / g
    assert agent_law_trace(F, N, M, n_new, rho, g) == pytest.approx(direct, rel=1e-9)


def test_agent_law_matrix_trace_and_stack():
    rng = np.random.default_rng(3)
    F = _spd(8, rng)
    law = agent_law(F, 4, 6, 100, 1.0, g=4.0)
    C = agent_law_correction(4, 6, 100, 1.0)
    np.testing.assert_allclose(law.matrix, 4.0 * (F + C), rtol=1e-14)
    assert law.trace == pytest.approx(np.trace(np.linalg.inv(law.matrix)), rel=1e-10)
    stack = np.stack([F, 2 * F])
    out = agent_law_trace(stack, 4, 6, [10, 100], 1.0)
    assert out.shape == (2, 2)
    assert out[0, 1] == pytest.approx(law.trace * 4.0, rel=1e-10)
    with pytest.raises(InvalidParameterError, match="needs 2N = 10"):
        agent_law_trace(F, 5, 6, 10, 1.0)


def test_agent_law_singular_base_is_fine_when_c_fills_it():
    F = np.zeros((4, 4))  # nothing known: C alone (K > N + 1) is positive definite
    tr = agent_law_trace(F, 2, 3, 10, 1.0)
    C = agent_law_correction(2, 3, 10, 1.0)
    assert tr == pytest.approx(np.trace(np.linalg.inv(C)), rel=1e-10)
    with pytest.raises(NotLocalizableError, match="singular"):
        agent_law_trace(F, 2, 3, 0, 1.0)


def test_corollary_is_the_anchor_law_with_new_agents():
    rng = np.random.default_rng(4)
    F = _spd(6, rng)
    assert agent_law_corollary(F, 40, 0.2, g=3.0) == pytest.approx(
        anchor_law(F, 40, 0.2, g=3.0), rel=1e-15
    )
    with pytest.raises(LawNotApplicableError, match="corollary"):
        agent_law_corollary(np.zeros((2, 2)), 5, 1.0)


# ------------------------------------------------------------ Schur complement


def test_schur_complement_inverse_is_the_kept_block_of_the_inverse():
    rng = np.random.default_rng(5)
    F = _spd(9, rng, cond=1e4)
    keep = [7, 2, 4]
    S = schur_complement(F, keep)
    np.testing.assert_allclose(np.linalg.inv(S), np.linalg.inv(F)[np.ix_(keep, keep)], rtol=1e-9)
    mask = np.zeros(9, dtype=bool)
    mask[[2, 4, 7]] = True
    np.testing.assert_allclose(schur_complement(F, mask), schur_complement(F, [2, 4, 7]))
    np.testing.assert_allclose(schur_complement(F, list(range(9))), F)


def test_schur_complement_sparse_equals_dense():
    rng = np.random.default_rng(6)
    A = sp.random_array((40, 40), density=0.08, random_state=7)
    F = (A @ A.T + sp.eye_array(40)).tocsr()
    keep = rng.choice(40, 6, replace=False)
    np.testing.assert_allclose(
        schur_complement(F, keep), schur_complement(F.toarray(), keep), rtol=1e-10, atol=1e-12
    )


def test_schur_complement_singular_block_raise_and_generalized():
    # parameter 2 has no information at all; parameter 1 is tied to 0 only
    F = np.array([[2.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    with pytest.raises(NotLocalizableError, match="zero diagonal") as e:
        schur_complement(F, [0])
    assert e.value.agents == (2,)
    np.testing.assert_allclose(schur_complement(F, [0], singular="generalized"), [[1.0]])
    # rank-deficient (not zero-diagonal) eliminated block
    G = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]) + np.diag([1.0, 0.0, 0.0])
    with pytest.raises(NotLocalizableError, match="not identifiable") as e:
        schur_complement(G, [0])
    assert set(e.value.agents) == {1, 2}
    # generalized = min over z of the quadratic form = limit of a vanishing prior on z
    S = schur_complement(G, [0], singular="generalized")
    for eps in (1e-6, 1e-8):
        Ge = G + eps * np.diag([0.0, 1.0, 1.0])
        assert schur_complement(Ge, [0])[0, 0] == pytest.approx(S[0, 0], abs=10 * eps)
    assert S[0, 0] == pytest.approx(1.0, abs=1e-12)
    # sparse input takes the same route
    np.testing.assert_allclose(schur_complement(sp.csr_array(G), [0], singular="generalized"), S)


def test_single_link_new_agent_contributes_nothing():
    # agent u (x, y), new agent z (x, y), one range link along x
    F = np.array(
        [
            [1.0, 0.0, -1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [-1.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
        ]
    )
    np.testing.assert_allclose(schur_complement(F, [0, 1], singular="generalized"), 0.0, atol=1e-15)


def test_schur_complement_input_errors():
    with pytest.raises(InvalidParameterError, match="singular must be"):
        schur_complement(np.eye(2), [0], singular="pinv")
    with pytest.raises(InvalidParameterError, match="repeated"):
        schur_complement(np.eye(2), [0, 0])
    with pytest.raises(InvalidParameterError, match="out of range"):
        schur_complement(np.eye(2), [5])
    with pytest.raises(InvalidParameterError, match="not symmetric"):
        schur_complement(np.array([[1.0, 2.0], [0.0, 1.0]]), [0])
    with pytest.raises(InvalidParameterError, match="not positive semidefinite"):
        schur_complement(np.array([[1.0, 0.0], [0.0, -1.0]]), [0], singular="generalized")
    with pytest.raises(InvalidParameterError, match="not positive semidefinite"):
        # the kept parameter couples to a direction the eliminated block does not inform
        schur_complement(np.array([[1.0, 1.0], [1.0, 0.0]]), [0], singular="generalized")


def test_is_information_matrix():
    assert is_information_matrix(np.zeros((3, 3)))
    assert not is_information_matrix(np.array([[0.0, 1.0], [1.0, 1.0]]))
    assert not is_information_matrix(np.array([[1.0, 0.0], [1.0, 1.0]]))
