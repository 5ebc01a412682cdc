"""Tests of agent_increment: the expected Schur increment of one new agent, by quadrature."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.scaling import Field, agent_increment, new_agent_gain

A = math.sqrt(1e4 / 3)
L_SHAPE = Field.polygon([(0, 0), (2 * A, 0), (2 * A, A), (A, A), (A, 2 * A), (0, 2 * A)])
Z = 4.0
FULL = bool(os.environ.get("CRLB_FULL"))
N_MC = 200_000 if FULL else 60_000  # new agents of the Monte Carlo (CI: its small size)


def _monte_carlo(P, Q, R, f, n, rng):
    """Mean and s.e. of S(w) over n uniform new agents (each its own 'deployment')."""
    L = f.size if f.is_torus else None
    acc = np.zeros((2 * len(P),) * 2)
    acc2 = np.zeros_like(acc)
    for _ in range(n // 20_000):
        w = f.sample(rng, 20_000)
        S = new_agent_gain(
            np.broadcast_to(P, (len(w), *P.shape)), np.broadcast_to(Q, (len(w), *Q.shape)),
            w[:, None, :], R, torus=L,
        )  # fmt: skip
        acc += S.sum(0)
        acc2 += (S * S).sum(0)
    mean = acc / n
    return mean, np.sqrt(np.maximum(acc2 / n - mean**2, 0.0) / n)


@pytest.mark.slow
@pytest.mark.parametrize(
    "field, R",
    [
        (Field.square(100.0), 35.0),
        (Field.torus(100.0), 35.0),
        (L_SHAPE, 35.0),
        (Field.square(100.0), math.inf),
    ],
)
def test_against_monte_carlo(field, R):
    """Every entry within 4 s.e. (plus the rule's ~5e-4 relative error) of N_MC new agents
    (2 10^5 with CRLB_FULL=1, 6 10^4 in CI)."""
    rng = np.random.default_rng(4)
    P, Q = field.sample(rng, 8), field.sample(rng, 3)
    G = agent_increment(P, Q, R, field)
    mean, se = _monte_carlo(P, Q, R, field, N_MC, rng)
    scale = np.abs(G).max()
    assert np.all(np.abs(G - mean) <= Z * se + 1e-3 * scale)


def test_quadrature_converges():
    rng = np.random.default_rng(5)
    f = L_SHAPE
    P, Q = f.sample(rng, 10), f.sample(rng, 3)
    ref = agent_increment(P, Q, 35.0, f, n_angles=2048, n_gauss=6)
    errs = [
        np.abs(agent_increment(P, Q, 35.0, f, n_angles=n) - ref).max() / np.abs(ref).max()
        for n in (64, 256)
    ]
    assert errs[1] < errs[0] and errs[1] < 2e-3  # measured: ~5e-4 at the default 256


def test_psd_support_and_no_information_without_three_links():
    rng = np.random.default_rng(6)
    f = Field.square(100.0)
    P = np.concatenate([f.sample(rng, 6), [[5.0, 5.0], [95.0, 95.0]]])
    G = agent_increment(P, f.sample(rng, 2), 30.0, f, n_angles=64)
    assert np.linalg.eigvalsh(G)[0] >= -1e-13 * np.abs(G).max()  # PSD to eigvalsh rounding
    N = len(P)
    # agents 6 and 7 are 127 m > 2R apart: never both within R of a new agent
    assert G[6, 7] == G[6, N + 7] == G[N + 6, N + 7] == 0.0
    # a lone agent with no node within 2R: a new agent sees at most itself and one more
    lone = agent_increment(np.array([[50.0, 50.0]]), None, 10.0, f, n_angles=32)
    np.testing.assert_allclose(lone, 0.0, atol=1e-16)  # one link: S(w) = 0 up to rounding


def test_rigid_motion_invariance():
    rng = np.random.default_rng(7)
    P, Q = L_SHAPE.sample(rng, 6), L_SHAPE.sample(rng, 2)
    th = 0.7
    Rm = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    shift = np.array([300.0, -40.0])
    G = agent_increment(P, Q, 40.0, L_SHAPE, n_angles=128)
    G2 = agent_increment(
        P @ Rm.T + shift, Q @ Rm.T + shift, 40.0, Field.polygon(L_SHAPE.vertices @ Rm.T + shift),
        n_angles=128,
    )  # fmt: skip
    N = len(P)
    T = np.kron(Rm, np.eye(N))  # paper ordering: x block then y block
    np.testing.assert_allclose(G2, T @ G @ T.T, atol=2e-3 * np.abs(G).max())


def test_batched_and_errors():
    rng = np.random.default_rng(8)
    f = Field.torus(100.0)
    P, Q = f.sample(rng, 5), f.sample(rng, 2)
    one = agent_increment(P, Q, 30.0, f, n_angles=32)
    two = agent_increment(np.stack([P, P]), np.stack([Q, Q]), 30.0, f, n_angles=32)
    np.testing.assert_allclose(two, np.stack([one, one]), rtol=0, atol=0)
    with pytest.raises(InvalidParameterError, match="L/2"):
        agent_increment(P, Q, 60.0, f)
    with pytest.raises(InvalidParameterError, match="deployments"):
        agent_increment(np.stack([P, P, P]), np.stack([Q, Q]), 30.0, f)
