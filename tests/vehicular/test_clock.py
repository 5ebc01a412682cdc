"""Pseudorange satellites in the Section VI scenario, the first-step prior as a node attribute,
and the configuration's JSON form of infinity."""

import json
import math

import numpy as np
import pytest

from crlb import fisher_matrix, mobile_bounds
from crlb.errors import InvalidParameterError
from crlb.linalg import filtered_information, smoothed_information
from crlb.mobile import block_tridiagonal_bounds, mobile_fisher
from crlb.vehicular import (
    FilterSettings,
    Scenario,
    config_from_mapping,
    persistent_bounds,
    run,
    run_filter,
    save_run,
    scenario_bounds,
    simulate,
    split_bounds,
)
from crlb.vehicular._bounds import bounds_and_split
from crlb.vehicular._gps_receiver import ls_track

SMALL = dict(n_steps=5, vehicles_per_lane=2, radius=30.0)
OPEN_SKY = dict(mask_deg=(10.0, 10.0))  # several satellites per vehicle and step


def _pseudo(**kw):
    return Scenario(**{**SMALL, **kw, "satellite_links": "pseudorange", "clock_drift_sigma": 0.5})


# ------------------------------------------------------------------ the prior on the first step


def _todays_bounds(sim):
    """The former route of scenario_bounds: the paper's F per step, I / prior_sigma^2 added to
    the first step's block and the lane prior to every y, then block_tridiagonal_bounds."""
    sc = sim.scenario
    F = np.stack([fisher_matrix(G, sc.noise_models()) for G in sim.graphs(prior=False)])
    if math.isfinite(sc.prior_sigma):
        F[0] += np.eye(F.shape[1]) / sc.prior_sigma**2
    if sc.lane_sigma is not None:
        N = sim.n_vehicles
        F[:, N:, N:][:, np.arange(N), np.arange(N)] += 1.0 / sc.lane_sigma**2
    b = block_tridiagonal_bounds(F, 1.0 / sc.sigma_displacement**2, dim=2, check_input=False)
    return F, b


def _todays_split(sim, F):
    """The former split_bounds, on the blocks of _todays_bounds."""
    T, n, _ = F.shape
    N = n // 2
    q = 1.0 / sim.scenario.sigma_displacement**2
    Y = filtered_information(F, q)
    out = {}
    for name, info in (("causal", Y), ("full", smoothed_information(F, q, Y))):
        ones = np.zeros((n, 2))
        ones[:N, 0] = ones[N:, 1] = 1.0
        cm2, tr = np.full(T, np.nan), np.full(T, np.nan)
        for t in range(T):
            L = np.linalg.cholesky(info[t])
            w = np.linalg.solve(L, ones)
            cm2[t] = np.sum(w * w) / N**2
            Li = np.linalg.solve(L, np.eye(n))
            tr[t] = np.sum(Li * Li) / N
        out[f"{name}_cm"] = np.sqrt(cm2)
        out[f"{name}_rel"] = np.sqrt(np.maximum(tr - cm2, 0.0))
    return out


@pytest.mark.parametrize("extra", [{}, {"prior_sigma": 3.0}, {"lane_sigma": 0.5}])
def test_the_prior_as_a_node_attribute_gives_todays_numbers(extra):
    sim = simulate(Scenario(**SMALL, **extra), rng=4)
    F, ref = _todays_bounds(sim)
    b = scenario_bounds(sim)
    # the prior's 1/sigma^2 now comes through a Cholesky factor of sigma^2 I: round-off only
    for name in ("full_rmse", "causal_rmse", "full_cov", "causal_cov"):
        np.testing.assert_allclose(getattr(b, name), getattr(ref, name), rtol=1e-12)
    split, ref_split = split_bounds(sim), _todays_split(sim, F)
    for key in ref_split:
        np.testing.assert_allclose(split[key], ref_split[key], rtol=1e-11)
    both, split2 = bounds_and_split(sim)
    np.testing.assert_array_equal(both.full_rmse, b.full_rmse)
    np.testing.assert_array_equal(split2["full_cm"], split["full_cm"])


def test_the_first_graph_carries_the_prior():
    sim = simulate(Scenario(**SMALL, prior_sigma=3.0), rng=0)
    assert all(sim.graph(0).nodes[k]["prior_sigma"] == 3.0 for k in range(sim.n_vehicles))
    assert "prior_sigma" not in sim.graph(1).nodes[0]
    assert "prior_sigma" not in sim.graph(0, prior=False).nodes[0]
    none = simulate(Scenario(**SMALL, prior_sigma=math.inf), rng=0)
    assert "prior_sigma" not in none.graph(0).nodes[0]


# ------------------------------------------------------------------ pseudorange satellites


def test_pseudorange_readings_hold_a_random_walk_clock_and_leave_the_rest_unchanged():
    kw = dict(alpha_sat=1.0, sigma_sat=1e-3, **OPEN_SKY)
    plain = simulate(Scenario(**SMALL, **kw), rng=3)
    sim = simulate(_pseudo(**kw), rng=3)
    for name in ("truth", "ins", "prior_mean", "mask", "link_a", "link_b", "link_los"):
        np.testing.assert_array_equal(getattr(sim, name), getattr(plain, name), err_msg=name)
    sat = sim.is_satellite_link()
    np.testing.assert_array_equal(sim.link_range[~sat], plain.link_range[~sat])
    assert plain.clock is None and sim.clock.shape == (5, sim.n_vehicles)
    assert np.all(sim.clock[0] == 0.0)
    step = np.repeat(np.arange(sim.n_steps), np.diff(sim.offsets))
    bias = sim.clock[step[sat], sim.link_a[sat]]
    # the readings' LOS noise is N(0, (1 mm)^2): 10 mm is 10 sigma
    np.testing.assert_allclose(sim.link_range[sat] - sim.link_true[sat], bias, atol=1e-2)
    assert np.std(np.diff(sim.clock, axis=0)) == pytest.approx(0.5, rel=0.3)  # 32 x 4 draws
    mods = {m for *_, m in sim.graph(1).edges(data="modality")}
    assert mods == {None, "pseudorange"}  # V2V ranges keep the default modality


def test_scenario_bounds_with_clocks_are_mobile_bounds_and_split_adds_up():
    sim = simulate(_pseudo(**OPEN_SKY), rng=1)
    sc = sim.scenario
    b = scenario_bounds(sim)
    r = mobile_bounds(sim.graphs(), sc.noise_models(), sigma_ins=1.0, dt=0.1,
                      clock_drift_sigma=0.5)  # fmt: skip
    np.testing.assert_array_equal(b.full_rmse, r.full_rmse)
    np.testing.assert_array_equal(b.full_clock_rmse, r.full_clock_rmse)
    assert np.isfinite(b.full_clock_rmse).all()  # open sky: every vehicle sees satellites
    known = scenario_bounds(simulate(Scenario(**SMALL, **OPEN_SKY), rng=1))
    assert np.all(b.full_rmse >= known.full_rmse * (1 - 1e-12))  # the clock costs accuracy
    s = split_bounds(sim)
    np.testing.assert_allclose(s["full_cm"] ** 2 + s["full_rel"] ** 2,
                               (b.full_rmse**2).mean(axis=1), rtol=1e-9)  # fmt: skip
    np.testing.assert_allclose(s["causal_cm"] ** 2 + s["causal_rel"] ** 2,
                               (b.causal_rmse**2).mean(axis=1), rtol=1e-9)  # fmt: skip


def test_lane_prior_with_clocks_matches_the_dense_inverse():
    sim = simulate(_pseudo(lane_sigma=0.7, **OPEN_SKY), rng=2)
    sc = sim.scenario
    b = scenario_bounds(sim)
    F = mobile_fisher(sim.graphs(), sc.noise_models(), sigma_ins=1.0, dt=0.1,
                      clock_drift_sigma=0.5).toarray()  # fmt: skip
    N, T = sim.n_vehicles, sim.n_steps
    n = F.shape[0] // T
    for t in range(T):
        y = t * n + N + np.arange(N)
        F[y, y] += 1.0 / 0.7**2
    C = np.linalg.inv(F)
    for t in range(T):
        d = np.diag(C)[t * n : t * n + 2 * N]
        # dense inverse of a matrix with condition number ~1e7: 1e-8 relative
        np.testing.assert_allclose(b.full_rmse[t], np.sqrt(d[:N] + d[N:]), rtol=1e-8)


def test_the_paper_mask_sees_one_satellite_at_most():
    """Under [55, 85] deg a vehicle sees at most one satellite per step: its pseudorange
    cannot tell the clock from the range."""
    sim = simulate(_pseudo(), rng=0)
    sat = sim.is_satellite_link()
    step = np.repeat(np.arange(sim.n_steps), np.diff(sim.offsets))
    counts = np.zeros((sim.n_steps, sim.n_vehicles), int)
    np.add.at(counts, (step[sat], sim.link_a[sat]), 1)
    assert counts.max() <= 1


def test_what_refuses_a_pseudorange_scenario():
    sim = simulate(_pseudo(), rng=0)
    with pytest.raises(InvalidParameterError, match="run_filter does not estimate receiver"):
        run_filter(sim, FilterSettings(n_particles=10), rng=0)
    with pytest.raises(InvalidParameterError, match="persistent_bounds does not model"):
        persistent_bounds(sim)
    with pytest.raises(InvalidParameterError, match="ls_track does not estimate"):
        ls_track(sim)


@pytest.mark.parametrize(
    ("fields", "match"),
    [({"satellite_links": "pseudo"}, "satellite_links must be 'range' or 'pseudorange'"),
     ({"satellite_links": "pseudorange"}, "needs clock_drift_sigma"),
     ({"satellite_links": "pseudorange", "clock_drift_sigma": 0.0}, "clock_drift_sigma"),
     ({"satellite_links": "pseudorange", "clock_drift_sigma": math.inf}, "clock_drift_sigma"),
     ({"clock_drift_sigma": "1"}, "clock_drift_sigma")],
)  # fmt: skip
def test_bad_clock_settings(fields, match):
    with pytest.raises(InvalidParameterError, match=match):
        Scenario(**fields)


# ------------------------------------------------------------------ infinity in the JSON


def test_run_json_with_an_infinite_prior_and_back(tmp_path):
    spec = {"seed": 2, "burn_in": 1, "baseline": False, "lost_error": math.inf,
            "filter": {"n_particles": 50},
            "scenario": {"n_steps": 3, "vehicles_per_lane": 1, "radius": 20.0,
                         "prior_sigma": math.inf}}  # fmt: skip
    m = run(spec)
    assert m["config"]["scenario"]["prior_sigma"] == "inf" and m["config"]["lost_error"] == "inf"
    text = json.dumps(m, allow_nan=False)  # strict JSON: this failed with a float inf
    back = config_from_mapping(json.loads(text)["config"])
    assert back == config_from_mapping(spec)
    assert back.scenario.prior_sigma == math.inf and back.lost_error == math.inf
    assert save_run(m, tmp_path)[0].name == "metrics.json"
    with pytest.raises(InvalidParameterError, match=r"scenario\.sigma_r must be finite"):
        config_from_mapping({"scenario": {"sigma_r": "inf"}})  # inf only where allowed
    with pytest.raises(InvalidParameterError, match="constellation"):
        config_from_mapping({"scenario": {"constellation": "inf"}})  # text fields stay text
