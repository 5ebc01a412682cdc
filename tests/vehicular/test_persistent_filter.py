"""The particle filter at persistent LOS/NLOS states against the valid bound."""

import numpy as np
import pytest

from crlb.paper.figures.fig_persistence import filter_runs


def test_filter_runs_against_the_bounds_small():
    size = {"sequences": 2000, "particles": 100, "replicates": 1}
    r = filter_runs({"n_steps": 5, "vehicles_per_lane": 1, "radius": 30.0}, 0.9, size)
    assert np.isfinite(r["rmse"]).all() and np.isfinite(r["persistent_full"]).all()
    assert r["persistent_full"][0] <= r["persistent_causal"][0]
    assert r["iid_full"][0] <= r["iid_causal"][0]
    # same geometry and prior: the persistence moves the full bound by a few per cent at most
    assert abs(r["persistent_full"][0] / r["iid_full"][0] - 1.0) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("rho", [0.5, 0.9])
def test_filter_mse_above_the_persistent_bound(rho):
    # a bound on the MSE over replicates: one replicate's common translation is one draw of
    # the prior, so compare the replicate mean of the MSE, with 3 standard errors
    size = {"sequences": 20000, "particles": 500, "replicates": 8}
    r = filter_runs({"n_steps": 20, "vehicles_per_lane": 4}, rho, size)
    mse, bound = np.asarray(r["rmse"]) ** 2, np.asarray(r["persistent_causal"]) ** 2
    se = mse.std(ddof=1) / np.sqrt(mse.size)
    assert mse.mean() + 3.0 * se >= bound.mean()
