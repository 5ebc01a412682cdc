"""The vehicular results compare by identity, hash, and return read-only arrays."""

import dataclasses

import numpy as np
import pytest

from crlb.vehicular import FilterSettings, Scenario, experiment, ls_track, run_filter, simulate

SMALL = Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0)


def array_fields(obj):
    return [f.name for f in dataclasses.fields(obj) if isinstance(getattr(obj, f.name), np.ndarray)]


def test_results_are_hashable_identity_equal_and_read_only():
    sim = simulate(SMALL, rng=0)
    res = run_filter(sim, FilterSettings(n_particles=50), rng=1)
    ex = experiment({"seed": 0, "burn_in": 1, "scenario": {"n_steps": 3, "vehicles_per_lane": 1},
                     "filter": {"n_particles": 50}})  # fmt: skip
    for obj in (sim, res, ls_track(sim), ex):
        assert obj == obj and hash(obj) == hash(obj)
        names = array_fields(obj)
        assert names, type(obj).__name__
        for name in names:
            with pytest.raises(ValueError, match="read-only"):
                getattr(obj, name).flat[0] = 1
    assert run_filter(sim, FilterSettings(n_particles=50), rng=1) != res  # no field-wise ==
    for v in ex.split.values():
        with pytest.raises(ValueError, match="read-only"):
            v[0] = 1.0


def test_reading_results_still_works():
    sim = simulate(SMALL, rng=0)
    res = run_filter(sim, FilterSettings(n_particles=50), rng=1)
    assert np.array_equal(res.diverged, res.divergence != 0)
    assert sim.graph(1).number_of_nodes() >= sim.n_vehicles
