"""The persistent-state bound of a simulation: the i.i.d. limit, PSD, the genie, the runs."""

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.noise import ExGaussian, Gaussian
from crlb.persistence import genie_information
from crlb.vehicular import (
    Scenario,
    link_runs,
    persistent_bounds,
    scenario_bounds,
    simulate,
    split_bounds,
)
from crlb.vehicular._persistent import persistent_information

SMALL = dict(n_steps=6, vehicles_per_lane=2, radius=30.0)


def test_independent_states_give_the_iid_bound_exactly():
    sim = simulate(Scenario(**SMALL), rng=0)
    b = persistent_bounds(sim, causal=True)
    iid = scenario_bounds(sim)
    np.testing.assert_allclose(b.full_rmse, iid.full_rmse, rtol=1e-9)
    np.testing.assert_allclose(b.causal_rmse, iid.causal_rmse, rtol=1e-9)
    assert persistent_bounds(sim).causal_rmse is None
    s = split_bounds(sim)
    np.testing.assert_allclose(b.full_cm, s["full_cm"], rtol=1e-9)
    np.testing.assert_allclose(b.full_rel, s["full_rel"], rtol=1e-7)


def test_persistent_information_is_psd_and_below_the_genie():
    sim = simulate(Scenario(**SMALL, los_persistence=0.9), rng=1)
    b = persistent_bounds(sim, n_sequences=20000, causal=True, rng=2)
    assert np.all(b.full_rmse <= b.causal_rmse * (1 + 1e-9))  # smoothing can only help
    F = persistent_information(sim, b.tables)
    np.testing.assert_allclose(F, F.T, rtol=0, atol=1e-12 * np.abs(F).max())
    assert np.linalg.eigvalsh(F).min() > 0.0  # PD: the prior and the INS on top of PSD links
    # the genie knows every state: c = genie I for every link class
    sc = sim.scenario
    veh = genie_information(Gaussian(sc.sigma_r), ExGaussian(sc.sigma_r, tau=sc.tau),
                            alpha=sc.alpha)  # fmt: skip
    sat = genie_information(Gaussian(sc.sigma_sat), ExGaussian(sc.sigma_sat, tau=sc.tau_sat),
                            alpha=sc.satellite_alpha)  # fmt: skip

    class _Genie:
        def __init__(self, g):
            self.g = g

        def matrix(self, n):
            return self.g * np.eye(n)

    Fg = persistent_information(sim, {"veh": _Genie(veh), "sat": _Genie(sat)})
    L = np.linalg.cholesky(Fg)
    W = np.linalg.solve(L, np.linalg.solve(L, F).T)  # L^-1 F L^-T
    # F <= F_genie up to the Monte Carlo error of c (about 1 % at 20000 sequences)
    assert np.linalg.eigvalsh(0.5 * (W + W.T)).max() <= 1.02


def test_link_runs_partition_the_readings_into_consecutive_steps():
    sim = simulate(Scenario(**SMALL, mask_deg=(10.0, 85.0)), rng=3)
    runs = link_runs(sim)
    seen = np.concatenate([idx for *_, idx in runs])
    assert np.array_equal(np.sort(seen), np.arange(sim.link_a.size))
    step = np.repeat(np.arange(sim.n_steps), np.diff(sim.offsets))
    for a, b, start, idx in runs:
        assert np.array_equal(step[idx], start + np.arange(idx.size))
        assert np.all(sim.link_a[idx] == a) and np.all(sim.link_b[idx] == b)
    assert any(idx.size < sim.n_steps for *_, idx in runs)  # satellites come and go


def test_tables_are_reused():
    sim = simulate(Scenario(**SMALL, los_persistence=0.5), rng=4)
    b = persistent_bounds(sim, n_sequences=2000, rng=5)
    again = persistent_bounds(sim, tables=b.tables)
    np.testing.assert_array_equal(again.full_rmse, b.full_rmse)


def test_too_large_is_refused():
    sim = simulate(Scenario(n_steps=200, vehicles_per_lane=8, radius=5.0), rng=0)
    with pytest.raises(InvalidParameterError, match="2 N T = 12800"):
        persistent_bounds(sim)
