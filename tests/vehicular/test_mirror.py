"""The lane prior and the mirror detector of the particle filter."""

import math

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.vehicular import (
    FilterSettings,
    Scenario,
    mirror_locked,
    run_filter,
    scenario_bounds,
    simulate,
)
from crlb.vehicular._filter import _Cloud

SMALL = dict(n_steps=4, vehicles_per_lane=2, radius=30.0)


def _cloud(sim, py, w=None):
    cloud = _Cloud(sim, FilterSettings(n_particles=py.shape[1]), np.random.default_rng(0))
    cloud.py = np.asarray(py, dtype=float)
    K = py.shape[1]
    return cloud, np.full(py.shape, 1.0 / K) if w is None else w


def test_mirror_masses_from_the_particles():
    sim = simulate(Scenario(**SMALL), rng=0)
    N = sim.n_vehicles
    y_true = sim.truth[0, :, 1]
    mirrored = 16.0 - y_true
    py = np.column_stack([np.repeat(y_true[:, None], 3, 1), np.repeat(mirrored[:, None], 1, 1)])
    cloud, w = _cloud(sim, py)
    axis, wrong = cloud.mirror_masses(1, w)
    np.testing.assert_allclose(axis, 0.25)  # one particle of four across the axis
    np.testing.assert_allclose(wrong, 0.25)  # ... in a lane of the other direction
    _, wrong0 = cloud.mirror_masses(0, w)
    np.testing.assert_array_equal(wrong0, np.zeros(N))  # no INS heading yet at t = 0


def test_a_filter_started_in_the_mirror_lanes_is_flagged():
    sc = Scenario(**SMALL, prior_sigma=0.5)
    sim = simulate(sc, rng=1)
    width = sc.n_lanes * sc.lane_width
    flipped = sim.prior_mean * [1.0, -1.0] + [0.0, width]
    object.__setattr__(sim, "prior_mean", flipped)  # a start on the wrong side of the road
    res = run_filter(sim, FilterSettings(n_particles=200), rng=2)
    outer = np.isin(sim.lane, [0, sc.n_lanes - 1])
    assert res.mirror[1:, outer].all()
    assert mirror_locked(res.mean, sim)[1:, outer].all()
    assert res.wrong_side_mass[1:, outer].min() > 0.9


def test_detector_quiet_on_a_good_run():
    sim = simulate(Scenario(**SMALL, prior_sigma=0.5), rng=3)
    res = run_filter(sim, FilterSettings(n_particles=200), rng=4)
    assert not res.mirror.any()
    assert not mirror_locked(res.mean, sim).any()


@pytest.mark.parametrize("seed", [0, 1])
def test_lane_prior_pulls_the_filter_back_to_its_lane(seed):
    # a coarse fix (4 m) centred on the mirror image: without the lane prior the filter
    # locks there (and the detector sees it); with it, every vehicle ends in its lane
    out = {}
    for lane in (None, 0.5):
        sim = simulate(Scenario(**SMALL, prior_sigma=4.0, lane_sigma=lane), rng=seed)
        flipped = sim.prior_mean * [1.0, -1.0] + [0.0, 16.0]
        object.__setattr__(sim, "prior_mean", flipped)
        res = run_filter(sim, FilterSettings(n_particles=500), rng=2)
        out[lane] = mirror_locked(res.mean, sim)[-1], res.mirror[-1]
    locked, flagged = out[None]
    assert locked.sum() >= 4 and flagged[locked].all()
    assert not out[0.5][0].any() and not out[0.5][1].any()


def test_lane_prior_is_off_by_default_and_enters_the_bounds():
    assert Scenario().lane_sigma is None
    assert Scenario(lane_sigma=math.inf).lane_sigma is None
    sim = simulate(Scenario(**SMALL), rng=5)
    sim_lane = simulate(Scenario(**SMALL, lane_sigma=0.5), rng=5)
    b, b_lane = scenario_bounds(sim), scenario_bounds(sim_lane)
    assert np.all(b_lane.full_rmse < b.full_rmse)
    # the lane adds 1/0.25 on y: the y bound is below 0.5 m at every step
    assert np.all(np.sqrt(b_lane.full_cov[..., 1, 1]) < 0.5)
    with pytest.raises(InvalidParameterError, match="lane_sigma must be > 0"):
        Scenario(lane_sigma=0.0)
    with pytest.raises(InvalidParameterError, match="mirror_threshold"):
        FilterSettings(mirror_threshold=1.5)
