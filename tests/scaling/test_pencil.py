"""Tests of the pencil F_G + m D: the bounded-field laws' one factorization for every m."""

from __future__ import annotations

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.linalg import dense_inverse_blocks
from crlb.scaling import (
    Field,
    anchor_coverage,
    anchor_law,
    block_diagonal_increment,
    bounded_agent_law,
    bounded_anchor_law,
    geometry_matrices,
    law_spectrum,
    rho_torus,
    uniform_deployments,
)


def _network(B=3, N=8, M=3, R=40.0, seed=0):
    P, Q = uniform_deployments(B, (N, M), 100.0, rng=seed)
    return P, geometry_matrices(P, Q, R)


def test_trace_and_blocks_equal_a_direct_inverse_at_every_m():
    P, F = _network()
    D = block_diagonal_increment(anchor_coverage(P, 40.0, Field.square(100.0)))
    s = law_spectrum(F, D)
    m = [1, 7, 100, 5000]
    mse = s.agent_mse(m)
    N = P.shape[1]
    for b in range(F.shape[0]):
        for j, mj in enumerate(m):
            inv = np.linalg.inv(F[b] + mj * D[b])
            d = np.diag(inv)
            np.testing.assert_allclose(mse[b, j], d[:N] + d[N:], rtol=1e-10)
    np.testing.assert_allclose(s.trace(m, g=4.0), mse.sum(-1) / 4.0, rtol=1e-14)


def test_torus_reduces_to_theorem_2():
    P, F = _network(B=4)
    D = anchor_coverage(P, 40.0, Field.torus(100.0))
    m = [0, 3, 30, 300]
    ok = np.linalg.eigvalsh(F)[:, 0] > 1e-8
    new = bounded_anchor_law(F[ok], D[ok], m, g=0.25)
    old = anchor_law(F[ok], m, rho=rho_torus(40.0, 100.0), g=0.25)
    np.testing.assert_allclose(new, old, rtol=1e-10)


def test_m_zero_is_the_base_bound_with_the_linalg_rule():
    F = np.diag([1.0, 0.0, 2.0, 3.0])  # agent 0's y... (paper ordering: agent 1's x) is free
    D = np.eye(4) * 0.5
    s = law_spectrum(F, D)
    mse = s.agent_mse([0, 2])
    cov, ok = dense_inverse_blocks(F, np.array([[0, 2], [1, 3]]))
    assert ok.tolist() == [True, False]
    assert mse[0, 0] == pytest.approx(np.trace(cov[0])) and np.isinf(mse[0, 1])
    np.testing.assert_allclose(mse[1], [1 / 2 + 1 / 3, 1 + 1 / 4])


def test_singular_f_and_d_together_are_blind_forever():
    # coordinate 1 informed by neither F nor D: its agent is not identifiable at any m
    F = np.diag([1.0, 0.0, 1.0, 1.0])
    D = np.diag([1.0, 0.0, 1.0, 1.0])
    s = law_spectrum(F, D)
    assert s.blind.tolist() == [False, True]
    mse = s.agent_mse([0, 10, 1000])
    assert np.all(np.isinf(mse[:, 1])) and np.all(np.isfinite(mse[:, 0]))
    np.testing.assert_allclose(mse[1:, 0], [2 / 11, 2 / 1001])


def test_singular_base_network_is_fine_for_m_positive():
    # no anchors: F_G is singular (translations, rotation); anchors make it localizable
    P, Q = uniform_deployments(1, (6, 0), 100.0, rng=3)
    F = geometry_matrices(P, Q, np.inf)
    D = anchor_coverage(P, 30.0, Field.square(100.0))
    law = bounded_anchor_law(F, D, [0, 1, 50])[0]
    assert np.isinf(law[0]) and np.all(np.isfinite(law[1:]))
    direct = np.trace(np.linalg.inv(F[0] + 50 * block_diagonal_increment(D[0])))
    assert law[2] == pytest.approx(direct, rel=1e-10)


def test_information_grows_with_m():
    P, F = _network(B=2, seed=5)
    D = anchor_coverage(P, 40.0, Field.rectangle(200.0, 50.0))
    mse = law_spectrum(F, D).agent_mse(np.arange(1, 200, 7))
    assert np.all(np.diff(mse, axis=1) <= 1e-15)


def test_agent_law_with_a_full_increment():
    rng = np.random.default_rng(2)
    X = rng.standard_normal((6, 6))
    G = X @ X.T
    F = np.diag(np.arange(1.0, 7.0))
    got = bounded_agent_law(F, G, [0, 1, 10])
    ref = [np.trace(np.linalg.inv(F + m * G)) for m in (0, 1, 10)]
    np.testing.assert_allclose(got, ref, rtol=1e-10)


def test_validation():
    with pytest.raises(InvalidParameterError, match="increment"):
        law_spectrum(np.eye(4), np.eye(6))
    with pytest.raises(InvalidParameterError, match="not positive semidefinite"):
        law_spectrum(np.eye(2), -np.eye(2))
    with pytest.raises(InvalidParameterError, match="symmetric"):
        law_spectrum(np.eye(2), np.array([[1.0, 1.0], [0.0, 1.0]]))
    with pytest.raises(InvalidParameterError, match="rtol"):
        law_spectrum(np.eye(2), np.eye(2), rtol=2.0)
    s = law_spectrum(np.eye(2), np.eye(2))
    assert s.t.flags.writeable is False
    with pytest.raises(InvalidParameterError):
        s.agent_mse([-1])


def test_block_increment_takes_one_eigh_and_agrees_with_the_full_matrix_route():
    """Per-agent blocks of a well-conditioned D take the scaled route (one eigh of
    D^-1/2 F D^-1/2); the full matrix takes the Cholesky route: the same pencil."""
    P, F = _network(B=2, N=12)
    Phi = anchor_coverage(P, 40.0, Field.square(100.0))
    m = [0, 1, 7, 100, 5000, 10**7]
    scaled = law_spectrum(F, Phi)
    full = law_spectrum(F, block_diagonal_increment(Phi))
    np.testing.assert_allclose(scaled.agent_mse(m), full.agent_mse(m), rtol=1e-10)
    np.testing.assert_allclose(scaled.t.sum(-1), full.t.sum(-1), rtol=1e-10)


def test_m_values_in_any_order_with_zero_among_them():
    P, F = _network(B=2)
    D = anchor_coverage(P, 40.0, Field.square(100.0))
    s = law_spectrum(F, D)
    both = s.agent_mse([300, 0, 5])
    for j, mj in enumerate([300, 0, 5]):
        # one matrix product for all m: the same sums up to the last bit
        np.testing.assert_allclose(both[:, j], s.agent_mse([mj])[:, 0], rtol=1e-14)
