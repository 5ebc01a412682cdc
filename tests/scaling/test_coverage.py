"""Tests of the disk-polygon coverage integrals: closed forms, Monte Carlo, properties."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from crlb.errors import InvalidParameterError
from crlb.scaling import (
    Field,
    anchor_coverage,
    anchor_law_allowance,
    coverage_moments,
    jensen_terms,
    rho_field,
    rho_square,
    rho_torus,
)
from tests.fuzz._profile import fuzz_settings

A = math.sqrt(1e4 / 3)
L_SHAPE = Field.polygon([(0, 0), (2 * A, 0), (2 * A, A), (A, A), (A, 2 * A), (0, 2 * A)])
Z = 4.0  # standard errors
FULL = bool(os.environ.get("CRLB_FULL"))  # full Monte Carlo sizes; CI runs them at 1/4


def test_disk_inside_is_pi_r2_over_a_half_identity():
    Phi = anchor_coverage(np.array([[50.0, 50.0], [40.0, 61.0]]), 30.0, Field.square(100.0))
    ref = math.pi * 900 / 1e4 / 2
    np.testing.assert_allclose(Phi, np.broadcast_to(ref * np.eye(2), Phi.shape), rtol=0, atol=1e-15)


def test_quarter_disk_in_a_corner():
    # the disk around a corner: a quarter; int_0^{pi/2} (R^2/2) cos sin = R^2 / 4
    R = 20.0
    Phi = anchor_coverage(np.zeros((1, 2)), R, Field.square(100.0))[0]
    np.testing.assert_allclose(
        Phi * 1e4, [[math.pi * R * R / 8, R * R / 4], [R * R / 4, math.pi * R * R / 8]], rtol=1e-13
    )


@pytest.mark.parametrize("R", [5.0, 30.0, 50.0, 60.0, 70.0, 100.0])
def test_torus_is_rho_torus_half_identity(R):
    Phi = anchor_coverage(np.array([[3.0, 97.0], [50.0, 0.0]]), R, Field.torus(100.0))
    ref = np.broadcast_to(rho_torus(R, 100.0) / 2 * np.eye(2), Phi.shape)
    np.testing.assert_allclose(Phi, ref, rtol=0, atol=1e-15)  # a closed form, to rounding


def test_infinite_radius_is_the_whole_field():
    m = coverage_moments(np.array([[10.0, 20.0]]), math.inf, L_SHAPE)
    assert m[0, 0] == pytest.approx(1.0, rel=1e-13)
    m2 = coverage_moments(np.array([[10.0, 20.0]]), 1e6, L_SHAPE)
    np.testing.assert_allclose(m, m2, rtol=1e-12, atol=1e-14)


@pytest.mark.slow
@pytest.mark.parametrize(
    "field, R",
    [(Field.square(100.0), 30.0), (Field.rectangle(200.0, 50.0), 45.0), (L_SHAPE, 60.0)],
)
def test_moments_against_monte_carlo(field, R):
    """Every moment within 4 standard errors of 10^6 uniform anchors (2.5 10^5 in CI; seeded;
    63 comparisons, so a 4-s.e. miss by chance has probability ~ 0.004)."""
    rng = np.random.default_rng(11)
    U = field.sample(rng, 6)
    if field is L_SHAPE:  # include the reflex corner and points near it
        U = np.concatenate([U, [[A, A], [A - 1.0, A - 1.0], [0.5, 0.5]]])
    m = coverage_moments(U, R, field)
    n = 1_000_000 if FULL else 250_000
    X = field.sample(rng, n)
    for k, u in enumerate(U):
        d = X - u
        phi = np.arctan2(d[:, 1], d[:, 0])
        inside = np.hypot(d[:, 0], d[:, 1]) <= R
        for j, f in enumerate((None, np.cos, np.sin, np.cos, np.sin)):
            v = inside * (1.0 if f is None else f((2 if j < 3 else 4) * phi))
            assert abs(m[k, j] - v.mean()) <= Z * v.std() / math.sqrt(n) + 1e-12, (k, j)


@pytest.mark.slow
def test_rho_field_closed_forms_and_monte_carlo():
    sq_poly = Field.polygon([(0, 0), (100, 0), (100, 100), (0, 100)])
    for R in (10.0, 30.0, 60.0, 120.0):
        assert rho_field(R, sq_poly) == pytest.approx(rho_square(R, 100.0), abs=5e-6)
    assert rho_field(30.0, Field.square(100.0)) == rho_square(30.0, 100.0)
    assert rho_field(30.0, Field.torus(100.0)) == rho_torus(30.0, 100.0)
    rng = np.random.default_rng(3)
    f = Field.rectangle(200.0, 50.0)
    n = 2_000_000 if FULL else 500_000
    close = np.hypot(*(f.sample(rng, n) - f.sample(rng, n)).T) <= 30.0
    se = close.std() / math.sqrt(n)
    assert abs(rho_field(30.0, f) - close.mean()) <= Z * se


@fuzz_settings(40)
@given(
    angle=st.floats(0.0, 2 * math.pi),
    shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
    R=st.floats(5.0, 200.0),
    mirror=st.booleans(),
)
def test_invariant_under_rigid_motions(angle, shift, R, mirror):
    """Move the field and the agents together: Phi turns with them (Phi' = Q Phi Q^T)."""
    c, s = math.cos(angle), math.sin(angle)
    Q = np.array([[c, -s], [s, c]]) @ (np.diag([1.0, -1.0]) if mirror else np.eye(2))
    U = np.array([[10.0, 10.0], [A, A], [0.3 * A, 1.7 * A], [1.9 * A, 0.1 * A]])
    f2 = Field.polygon(L_SHAPE.vertices @ Q.T + shift)
    Phi = anchor_coverage(U, R, L_SHAPE)
    Phi2 = anchor_coverage(U @ Q.T + shift, R, f2)
    np.testing.assert_allclose(Phi2, Q @ Phi @ Q.T, rtol=1e-9, atol=1e-12 * np.abs(Phi).max())


@fuzz_settings(40)
@given(
    u=st.tuples(st.floats(0.0, 2 * A), st.floats(0.0, 2 * A)),
    R=st.floats(1.0, 300.0),
)
def test_psd_monotone_in_radius_and_bounded(u, R):
    U = np.array([u])
    Phi = anchor_coverage(U, R, L_SHAPE)[0]
    Phi2 = anchor_coverage(U, R * 1.3, L_SHAPE)[0]
    assert np.linalg.eigvalsh(Phi)[0] >= -1e-15
    assert np.linalg.eigvalsh(Phi2 - Phi)[0] >= -1e-14  # a larger disk covers more
    # tr Phi = |A ∩ B| / |A| <= min(pi R^2 / |A|, 1)
    assert np.trace(Phi) <= min(math.pi * R * R / L_SHAPE.area, 1.0) + 1e-12


def test_allowance_reduces_to_the_torus_allowance():
    m = rho_torus(30.0, 100.0) * np.array([10.0, 100.0, 1e4])
    a = anchor_law_allowance(np.zeros((2, 2)), 30.0, Field.torus(100.0), m / rho_torus(30, 100))
    np.testing.assert_allclose(a, 2 / m + 7 / m**2, rtol=1e-12)
    sq = anchor_law_allowance(Field.square(100.0).sample(np.random.default_rng(0), 50), 30.0,
                              Field.square(100.0), [100])  # fmt: skip
    torus = anchor_law_allowance(np.zeros((1, 2)), 30.0, Field.torus(100.0), [100])
    assert sq[0] > torus[0]  # boundary agents see fewer anchors, from fewer directions


def test_errors():
    with pytest.raises(InvalidParameterError, match="Field"):
        anchor_coverage(np.zeros((1, 2)), 1.0, "square")
    with pytest.raises(InvalidParameterError, match="radius"):
        anchor_coverage(np.zeros((1, 2)), 0.0, Field.square(1.0))
    with pytest.raises(InvalidParameterError, match="agents"):
        anchor_coverage(np.zeros((1, 3)), 1.0, Field.square(1.0))
    with pytest.raises(InvalidParameterError, match="coverage"):  # an agent far outside
        anchor_law_allowance(np.array([[50.0, 50.0]]), 1.0, Field.square(10.0), [10])
    with pytest.raises(InvalidParameterError, match="> 0"):
        anchor_law_allowance(np.array([[5.0, 5.0]]), 1.0, Field.square(10.0), [0])


def test_anchor_coverage_and_jensen_terms_take_the_moments_once_computed():
    rng = np.random.default_rng(3)
    P, f = rng.uniform(0, 100, (7, 2)), Field.square(100.0)
    m = coverage_moments(P, 30.0, f)
    assert np.array_equal(anchor_coverage(P, 30.0, f, moments=m), anchor_coverage(P, 30.0, f))
    for got, want in zip(jensen_terms(P, 30.0, f, moments=m), jensen_terms(P, 30.0, f)):
        assert np.array_equal(got, want)
    with pytest.raises(InvalidParameterError, match=r"moments must have shape \(7, 5\)"):
        anchor_coverage(P, 30.0, f, moments=m[:3])
