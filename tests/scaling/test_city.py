"""The deployment study task: one random network's exact bounds per unit, through the sweep."""

import numpy as np
import pytest

import crlb
from crlb.errors import InvalidParameterError
from crlb.scaling import deployment_bounds_task
from crlb.sweep import run_sweep


def test_task_equals_the_direct_computation():
    out = deployment_bounds_task({"n_agents": 300, "degree": 12.0}, np.random.default_rng(3))
    m = 15
    radius = float(np.sqrt(12.0 / (np.pi * 315)))
    G = crlb.random_network(300, m, radius=radius, size=1.0, rng=np.random.default_rng(3))
    b = crlb.network_bounds(G, crlb.Gaussian(0.01), sparse=True, allow_singular=True)
    ok = np.asarray(b.localizable)
    assert out["n_localizable"] == int(ok.sum())
    assert out["n_links"] == G.number_of_edges()
    # the same links summed in another order: a few ulps
    assert out["mean_rmse_localizable"] == pytest.approx(float(np.mean(b.rmse[ok])), rel=1e-12)


def test_task_through_the_sweep_is_deterministic():
    grid = {"n_agents": [100], "dim": [2, 3]}
    a = run_sweep(deployment_bounds_task, grid, replicates=2, seed=1, quiet=True)
    b = run_sweep(deployment_bounds_task, grid, replicates=2, seed=1, quiet=True, chunk_size=1)
    assert a.drop_attrs().identical(b.drop_attrs())
    assert (a["fraction_localizable"] > 0).all()


def test_unknown_parameter_is_refused():
    with pytest.raises(InvalidParameterError, match="unknown parameter 'agents'"):
        deployment_bounds_task({"n_agents": 10, "agents": 3}, np.random.default_rng(0))
