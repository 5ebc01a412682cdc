"""The mirror detector's second criterion: the particle spread against the causal CRLB."""

import numpy as np
import pytest

from crlb.errors import CrlbError, InvalidParameterError
from crlb.vehicular import (
    FilterSettings,
    Scenario,
    consistency_flags,
    mirror_locked,
    run_filter,
    scenario_bounds,
    simulate,
)
from crlb.vehicular._filter import _Cloud

SMALL = dict(n_steps=4, vehicles_per_lane=2, radius=30.0)


def test_spread_is_the_weighted_covariance_of_the_particles(monkeypatch):
    # capture each step's particles and weights as the filter weights them, then
    # recompute the spread with numpy's weighted covariance, vehicle by vehicle
    seen = []
    weight = _Cloud.weight

    def spy(self, t):
        out = weight(self, t)
        seen.append((self.px.copy(), self.py.copy(), out[1].copy()))
        return out

    monkeypatch.setattr(_Cloud, "weight", spy)
    sim = simulate(Scenario(**SMALL, prior_sigma=2.0), rng=0)
    res = run_filter(sim, FilterSettings(n_particles=300), rng=1)
    assert len(seen) == sim.n_steps
    for t, (px, py, w) in enumerate(seen):
        for n in range(sim.n_vehicles):
            c = np.cov(np.vstack([px[n], py[n]]), aweights=w[n], bias=True)
            np.testing.assert_allclose(res.spread[t, n], np.sqrt(np.trace(c)), rtol=1e-10)


def test_flag_rate_is_low_with_the_lane_prior():
    sim = simulate(Scenario(**SMALL, prior_sigma=2.0, lane_sigma=0.5), rng=3)
    res = run_filter(sim, FilterSettings(n_particles=300), rng=4)
    flags = consistency_flags(res, scenario_bounds(sim, smoothing=False))
    assert flags.shape == (sim.n_steps, sim.n_vehicles)
    assert flags.mean() <= 0.05
    # the factor is the threshold: factor -> 0 flags every finite-bound vehicle-step
    assert consistency_flags(res, scenario_bounds(sim, smoothing=False), 1e-9).all()


def test_a_mirror_lock_is_flagged_by_the_masses_not_the_spread():
    # the test_mirror scenario: a coarse fix centred on the mirror image, no lane prior
    sim = simulate(Scenario(**SMALL, prior_sigma=4.0), rng=0)
    flipped = sim.prior_mean * [1.0, -1.0] + [0.0, 16.0]
    object.__setattr__(sim, "prior_mean", flipped)
    res = run_filter(sim, FilterSettings(n_particles=500), rng=2)
    locked = mirror_locked(res.mean, sim)
    assert locked[-1].sum() >= 4
    assert res.mirror[1:][locked[1:]].all()  # the mass criterion, as before (a heading from t = 1)
    # the locked clouds are as tight as the bound allows: the spread criterion cannot see
    # a lock, only a posterior far wider than the bound (the two are complementary)
    flags = consistency_flags(res, scenario_bounds(sim, smoothing=False))
    assert not flags[locked].any()
    assert np.all(res.spread < 2.0 * scenario_bounds(sim, smoothing=False).causal_rmse)


def test_reference_given_as_an_array():
    sim = simulate(Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0), rng=0)
    res = run_filter(sim, FilterSettings(n_particles=100), rng=1)
    ref = np.full(res.spread.shape, np.inf)
    assert not consistency_flags(res, ref).any()  # not identifiable never flags
    ref[0, 0] = 0.5 * res.spread[0, 0]
    flags = consistency_flags(res, ref, factor=1.0)
    assert flags[0, 0] and flags.sum() == 1


def test_bad_input():
    sim = simulate(Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0), rng=0)
    res = run_filter(sim, FilterSettings(n_particles=100), rng=1)
    ref = np.ones(res.spread.shape)
    with pytest.raises(InvalidParameterError, match=r"bounds must have the filter result's shape"):
        consistency_flags(res, ref[:2])
    for bad in (0.0, -1.0, np.inf):
        with pytest.raises(InvalidParameterError, match="factor must be"):
            consistency_flags(res, ref, bad)
    with pytest.raises(CrlbError, match="no causal bound"):
        consistency_flags(res, scenario_bounds(sim, causal=False))
    with pytest.raises(InvalidParameterError, match="RMSE values >= 0"):
        consistency_flags(res, -ref)
    with pytest.raises(InvalidParameterError, match="array of RMSE values"):
        consistency_flags(res, np.full(ref.shape, "a"))
    with pytest.raises(InvalidParameterError, match="spread_factor must be > 0"):
        FilterSettings(spread_factor=0.0)
