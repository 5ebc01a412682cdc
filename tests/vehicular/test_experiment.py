"""Tests of crlb.vehicular (one experiment, configuration, bounds, sweeps) and the LS GPS
baseline (the Section VI figure scripts: tests/paper/test_figures.py)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.sparse as sp

import crlb
from crlb.errors import InvalidParameterError
from crlb.mobile import mobile_bounds, mobile_fisher
from crlb.vehicular import (
    FIX_OK,
    NO_FIX_FEW_SATELLITES,
    NO_FIX_SINGULAR,
    RunConfig,
    Scenario,
    config_from_mapping,
    config_from_params,
    load_config,
    ls_fixes,
    ls_track,
    merge_config,
    parse_overrides,
    reduce_steps,
    reduce_sweep,
    run,
    run_section6_sweep,
    save_run,
    scenario_bounds,
    section6_task,
    simulate,
    split_bounds,
    split_errors,
)

SMALL = {"n_steps": 4, "vehicles_per_lane": 2, "radius": 20.0}
ALMANAC = "/work/shared/almanacs/gps_yuma_week1011.alm"


# ------------------------------------------------------------------------------- run()


def test_run_returns_json_ready_metrics():
    m = run({"seed": 3, "burn_in": 1, "scenario": SMALL, "filter": {"n_particles": 100},
             "keep_errors": True})  # fmt: skip
    text = json.dumps(m, allow_nan=False)  # no NaN/inf anywhere: None instead
    assert json.loads(text)["summary"]["n_vehicles"] == 8
    s = m["summary"]
    for key in ("mean_error", "p90_error", "rmse", "bound_full_rms", "bound_causal_rms",
                "neff_mean", "resampling_count", "diverged_fraction", "ls_fix_rate"):  # fmt: skip
        assert key in s
    assert s["bound_full_rms"] <= s["bound_causal_rms"] + 1e-12  # smoothing can only help
    assert len(m["errors"]) == 3 * 8
    assert all(len(v) == 4 for v in m["per_step"].values())
    assert m["runtime"]["total"] > 0


def test_run_is_reproducible_from_the_seed():
    cfg = {"seed": 5, "burn_in": 1, "scenario": SMALL, "filter": {"n_particles": 100}}
    a, b = run(cfg), run(cfg)
    assert a["summary"]["mean_error"] == b["summary"]["mean_error"]
    c = run({**cfg, "seed": 6})
    assert c["summary"]["mean_error"] != a["summary"]["mean_error"]


# ------------------------------------------------------------------------ configuration


@pytest.mark.parametrize(
    ("spec", "match"),
    [({"sed": 1}, "unknown key 'sed'"),
     ({"scenario": {"sigma_R": 1.0}}, r"scenario\.sigma_R: unknown key"),
     ({"filter": {"particles": 10}}, r"filter\.particles: unknown key"),
     ({"scenario": {"sigma_r": -1.0}}, r"scenario\.sigma_r must be > 0"),
     ({"scenario": {"alpha": 1.5}}, r"scenario\.alpha must be in \[0, 1\]"),
     ({"scenario": {"radius": 0}}, r"scenario\.radius must be > 0"),
     ({"scenario": {"n_lanes": 1, "vehicles_per_lane": 1}}, "at least 2 vehicles"),
     ({"filter": {"n_particles": 0}}, r"filter\.n_particles"),
     ({"burn_in": 200}, "burn_in=200 leaves no step"),
     ({"seed": -1}, "seed must be")],
)  # fmt: skip
def test_config_errors_name_the_key(spec, match):
    with pytest.raises(InvalidParameterError, match=match):
        config_from_mapping(spec)


def test_toml_configuration_file(tmp_path):
    p = tmp_path / "run.toml"
    p.write_text('seed = 2\nburn_in = 1\n[scenario]\nsigma_r = 2.0\nmask_deg = [50.0, 60.0]\n'
                 'n_steps = 3\n[filter]\nn_particles = 50\n')  # fmt: skip
    cfg = load_config(p)
    assert cfg.scenario.sigma_r == 2.0 and cfg.scenario.mask_deg == (50.0, 60.0)
    assert cfg.filter.n_particles == 50 and cfg.seed == 2
    assert config_from_mapping(cfg.to_dict()) == cfg  # round trip
    m = run(p)
    assert m["config"]["scenario"]["sigma_r"] == 2.0


def test_malformed_files_give_the_line(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("seed = 1\n[scenario\nsigma_r = 2\n")
    with pytest.raises(InvalidParameterError, match=r"bad\.toml.*line 2"):
        load_config(p)
    q = tmp_path / "unknown.toml"
    q.write_text("[scenario]\nsigmaR = 2\n")
    with pytest.raises(InvalidParameterError, match=r"unknown\.toml: scenario\.sigmaR"):
        load_config(q)
    alm = tmp_path / "bad.alm"
    alm.write_text(open(ALMANAC).read().replace("ID:                         01", "ID: x", 1))
    r = tmp_path / "alm.toml"
    r.write_text(f'[scenario]\nconstellation = "{alm}"\n')
    with pytest.raises(
        InvalidParameterError, match=r"alm\.toml: scenario\.constellation: .*bad\.alm, line 2"
    ):
        load_config(r)


def test_yaml_configuration_file(tmp_path):
    pytest.importorskip("yaml")
    p = tmp_path / "run.yaml"
    p.write_text("seed: 2\nscenario:\n  alpha: 0.7\n  mask_deg: [55, 85]\n")
    assert load_config(p).scenario.alpha == 0.7
    p.write_text("scenario:\n  alpha: [0.7\n")
    with pytest.raises(InvalidParameterError, match="line"):
        load_config(p)


def test_sweep_parameters():
    cfg = config_from_params({"mask": 30.0, "sigma_ins": 5.0, "n_particles": 10, "burn_in": 0})
    assert cfg.scenario.mask_deg == (30.0, 30.0) and cfg.filter.n_particles == 10
    assert config_from_params({"mask_low": 40.0}).scenario.mask_deg == (40.0, 85.0)
    with pytest.raises(InvalidParameterError, match="unknown sweep parameter 'sigma'"):
        config_from_params({"sigma": 1.0})


# -------------------------------------------------------------------------------- bounds


def test_bounds_without_prior_are_mobile_bounds():
    sim = simulate(Scenario(n_steps=5, prior_sigma=math.inf, mask_deg=(0.0, 0.0)), rng=1)
    a = scenario_bounds(sim)
    b = mobile_bounds(sim.graphs(), sim.scenario.noise_models(), sigma_ins=1.0, dt=0.1)
    np.testing.assert_array_equal(a.full_rmse, b.full_rmse)
    np.testing.assert_array_equal(a.causal_rmse, b.causal_rmse)


def test_bounds_with_prior_match_dense_inversion():
    """Independent route: the whole Fisher matrix (crlb.mobile.mobile_fisher) plus the prior on
    step 1, inverted densely. Full bound = diagonal blocks of F^-1; causal bound at t = the
    last block of the inverse of the Fisher matrix of steps 1..t. rtol 1e-9: both are
    exact up to the conditioning of F (about 1e5 here)."""
    sc = Scenario(n_steps=4, vehicles_per_lane=2, radius=20.0, prior_sigma=3.0,
                  mask_deg=(50.0, 60.0))  # fmt: skip
    sim = simulate(sc, rng=2)
    b = scenario_bounds(sim)
    split = split_bounds(sim)
    N, T = sim.n_vehicles, sim.n_steps
    graphs = sim.graphs(prior=False)  # the prior is added below, by hand
    F = mobile_fisher(graphs, sc.noise_models(), sigma_ins=sc.sigma_ins, dt=sc.dt)
    F = F.toarray() + sp.block_diag([np.eye(2 * N) / 9.0] + [np.zeros((2 * N, 2 * N))] * (T - 1)
                                    ).toarray()  # fmt: skip
    n = 2 * N
    C = np.linalg.inv(F)
    for t in range(T):
        blk = C[t * n : (t + 1) * n, t * n : (t + 1) * n]
        full = np.sqrt(np.diag(blk)[:N] + np.diag(blk)[N:])
        np.testing.assert_allclose(b.full_rmse[t], full, rtol=1e-9)
        # causal: the readings of steps 1..t only; the INS reading into step t+1 is excluded
        q = 1.0 / sc.sigma_displacement**2
        Ft = F[: (t + 1) * n, : (t + 1) * n].copy()
        if t < T - 1:
            Ft[t * n :, t * n :] -= q * np.eye(n)
        Ct = np.linalg.inv(Ft)[t * n :, t * n :]
        causal = np.sqrt(np.diag(Ct)[:N] + np.diag(Ct)[N:])
        np.testing.assert_allclose(b.causal_rmse[t], causal, rtol=1e-9)
        # the split into the network's translation and the relative geometry
        for name, cov in (("full", blk), ("causal", Ct)):
            cm2 = (cov[:N, :N].sum() + cov[N:, N:].sum()) / N**2
            assert split[f"{name}_cm"][t] == pytest.approx(math.sqrt(cm2), rel=1e-9)
            rel2 = np.trace(cov) / N - cm2
            assert split[f"{name}_rel"][t] == pytest.approx(math.sqrt(rel2), rel=1e-8)


def test_split_errors_add_up():
    """|e_k|^2 averaged over k = |mean e|^2 + mean |e_k - mean e|^2 (Pythagoras)."""
    d = np.random.default_rng(4).normal(size=(5, 7, 2)) + np.array([3.0, -1.0])
    cm, rel = split_errors(d)
    np.testing.assert_allclose(cm**2 + np.mean(rel**2, axis=1), np.mean(np.sum(d**2, -1), 1))


def test_bounds_without_prior_and_a_singular_step_give_no_number():
    """No prior, no satellite: the translation is not identifiable; the split is NaN, never a
    number from a singular matrix, while the marginal bounds are inf."""
    sim = simulate(Scenario(n_steps=3, vehicles_per_lane=2, radius=20.0, prior_sigma=math.inf,
                            mask_deg=(90.0, 90.0)), rng=5)  # fmt: skip
    split = split_bounds(sim)
    assert np.all(np.isnan(split["causal_cm"])) and np.all(np.isnan(split["full_rel"]))
    assert np.all(np.isinf(scenario_bounds(sim).causal_rmse))


# ------------------------------------------------------------------------- LS baseline


def test_ls_fix_is_exact_with_noiseless_ranges():
    """Four satellites of the nominal constellation, noiseless ranges, 2 m height known:
    Gauss-Newton from 1 km away lands within 1 micrometre."""
    rng = np.random.default_rng(3)
    sats = np.array([[2.0e7, 1.0e6, 1.2e7], [-1.5e7, 5.0e6, 1.8e7], [3.0e6, -2.0e7, 1.4e7],
                     [1.0e6, 1.0e6, 2.0e7]])  # fmt: skip
    truth = rng.uniform(-50, 50, (6, 2))
    rho = np.linalg.norm(sats[None] - np.c_[truth, np.full(6, 2.0)][:, None], axis=2)
    fix = ls_fixes(np.broadcast_to(sats, (6, 4, 3)), rho, np.ones((6, 4), bool),
                   truth + 1000.0, height=2.0)  # fmt: skip
    assert np.all(fix.status == FIX_OK)
    np.testing.assert_allclose(fix.position, truth, atol=1e-6)


def test_ls_no_fix_with_fewer_than_two_satellites_or_singular_geometry():
    sats = np.array([[[2.0e7, 0.0, 1.5e7], [0.0, 2.0e7, 1.5e7]]] * 3)
    used = np.array([[True, False], [False, False], [True, True]])
    rho = np.linalg.norm(sats[0], axis=1)[None].repeat(3, 0)
    fix = ls_fixes(sats, rho, used, np.zeros((3, 2)))
    assert fix.status.tolist() == [NO_FIX_FEW_SATELLITES, NO_FIX_FEW_SATELLITES, FIX_OK]
    assert np.isnan(fix.position[:2]).all() and fix.n_satellites.tolist() == [1, 0, 2]
    # two satellites at the same azimuth: the horizontal geometry is singular
    same = np.array([[[2.0e7, 0.0, 1.5e7], [1.0e7, 0.0, 2.0e7]]])
    bad = ls_fixes(same, np.linalg.norm(same[0], axis=1)[None], np.ones((1, 2), bool),
                   np.zeros((1, 2)))  # fmt: skip
    assert bad.status.tolist() == [NO_FIX_SINGULAR]
    assert fix.counts() == {"fix": 1, "too_few_satellites": 2, "singular_geometry": 0,
                            "not_converged": 0}  # fmt: skip


def test_ls_track_on_the_scenario():
    sim = simulate(Scenario(n_steps=3, vehicles_per_lane=2, mask_deg=(10.0, 10.0),
                            alpha=1.0, sigma_sat=1e-3), rng=4)  # fmt: skip
    track = ls_track(sim)
    assert track.has_fix.all()
    # 1 mm satellite noise, LOS: the fixes are within a few cm of the truth (HDOP < 10)
    assert np.max(np.abs(track.position - sim.truth)) < 0.05


# -------------------------------------------------------------------------------- sweeps


def test_section6_task_through_the_sweep_engine():
    grid = {"sigma_r": [1.0, 3.0]}
    ds = run_section6_sweep(grid, quick=True, seed=1)
    r = reduce_sweep(ds, "sigma_r")
    assert r["x"].tolist() == [1.0, 3.0]
    assert np.all(np.isfinite(r["bound_causal_rms"])) and np.all(r["rmse"] >= r["mean_error"])
    # the task is pure: the same unit gives the same numbers
    from crlb.sweep import unit_seed

    params = {k: ds[k].values[0].item() for k in ds.coords if k in ds.dims and k != "replicate"}
    params["sigma_r"] = 1.0
    rng = np.random.default_rng(unit_seed(params, 0, seed=1, common_random_numbers=True))
    again = section6_task(params, rng)
    assert again["mean_error"] == pytest.approx(
        float(ds["mean_error"].sel(sigma_r=1.0).values.ravel()[0]), rel=1e-12
    )
    steps = reduce_steps(run_section6_sweep({"burn_in": [0]}, quick=True))
    assert steps["mean_error"].shape == (12,)


def test_run_config_rejects_wrong_types():
    with pytest.raises(InvalidParameterError, match="scenario must be a Scenario"):
        RunConfig(scenario={"sigma_r": 1.0})
    with pytest.raises(InvalidParameterError, match="lost_error"):
        RunConfig(lost_error=0.0)


def test_package_exports_are_importable():
    assert crlb.ExGaussian(1.0, tau=5.0).mean == 5.0


def test_command_line_overrides_and_saved_run(tmp_path):
    o = parse_overrides(["scenario.sigma_r=2", "scenario.mask_deg=[50, 60]", "seed=3",
                         "scenario.constellation=gps+galileo"])  # fmt: skip
    assert o == {"scenario": {"sigma_r": 2, "mask_deg": [50, 60],
                              "constellation": "gps+galileo"}, "seed": 3}  # fmt: skip
    with pytest.raises(InvalidParameterError, match="expected KEY=VALUE"):
        parse_overrides(["sigma_r"])
    cfg = merge_config({"scenario": {**SMALL, "sigma_r": 1.0}, "burn_in": 1},
                       {"scenario": {"sigma_r": 2.0}, "filter": {"n_particles": 50}})  # fmt: skip
    assert cfg["scenario"]["radius"] == 20.0 and cfg["scenario"]["sigma_r"] == 2.0
    paths = save_run(run(cfg), tmp_path)
    assert json.loads(paths[0].read_text())["config"]["scenario"]["sigma_r"] == 2.0
    assert all(p.exists() for p in paths)


def test_reductions_name_a_dimension_the_sweep_does_not_have():
    grid = {"sigma_r": [1.0, 3.0], "n_steps": [3], "vehicles_per_lane": [1],
            "n_particles": [50], "burn_in": [0]}  # fmt: skip
    ds = run_section6_sweep(grid, quick=True)
    for reduce in (reduce_sweep, reduce_steps):
        with pytest.raises(InvalidParameterError, match="'sigma_R' is not a swept parameter"):
            reduce(ds, "sigma_R")
