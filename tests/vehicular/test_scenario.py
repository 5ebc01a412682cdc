"""Tests of the Section VI scenario (crlb.vehicular)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import crlb
from crlb.errors import InvalidParameterError
from crlb.gnss import PAPER_WEEK, azimuth_elevation, gps_nominal, mean_visible_count
from crlb.mobile import mobile_bounds
from crlb.vehicular import MPH, Scenario, scenario_from_mapping, simulate

FULL = os.environ.get("CRLB_FULL") == "1"
ALMANAC = "/work/shared/almanacs/gps_yuma_week1011.alm"


def _v2v(sim, t=None):
    sel = ~sim.is_satellite_link()
    if t is not None:
        sl = np.zeros(sel.size, dtype=bool)
        sl[sim.links(t)] = True
        sel &= sl
    return sim.link_a[sel], sim.link_b[sel], sel


def _min_image_distance(sim, t, a, b):
    d = sim.truth[t, a] - sim.truth[t, b]
    L = sim.scenario.road_length
    d[..., 0] -= L * np.round(d[..., 0] / L)
    return np.hypot(d[..., 0], d[..., 1])


# -------------------------------------------------------------------------------- geometry


def test_road_geometry_lanes_directions_speeds():
    sc = Scenario(n_steps=50, speed_spread=0.0)
    sim = simulate(sc, rng=1)
    assert sim.n_vehicles == 32
    # lanes of 4 m, 8 vehicles each, centred at 2, 6, 10, 14 m; y never changes (no lane change)
    np.testing.assert_array_equal(np.bincount(sim.lane), [8, 8, 8, 8])
    np.testing.assert_allclose(sim.truth[:, :, 1], np.broadcast_to(2.0 + 4.0 * sim.lane,
                                                                   (50, 32)))  # fmt: skip
    # two adjacent lanes one way, the other two the other way, all at 30 mph
    np.testing.assert_allclose(sim.velocity, np.where(sim.lane < 2, 1.0, -1.0) * 30 * MPH)
    np.testing.assert_allclose(
        np.diff(sim.truth[:, :, 0], axis=0), sim.velocity * sc.dt * np.ones((49, 1))
    )
    # evenly spaced within +-jitter around slots 12.5 m apart
    x0 = np.sort(sim.truth[0, sim.lane == 0, 0])
    assert np.all(np.abs(np.diff(x0) - 12.5) <= 2 * sc.position_jitter + 1e-12)


def test_speed_spread_is_per_vehicle_and_small():
    sim = simulate(Scenario(n_steps=2, speed_spread=0.5, vehicles_per_lane=200), rng=2)
    speed = np.abs(sim.velocity)
    # 800 vehicles: mean within 4 standard errors (0.5 / sqrt(800) = 0.018 m/s)
    assert abs(speed.mean() - 30 * MPH) < 4 * 0.5 / math.sqrt(800)
    assert 0.45 < speed.std() < 0.55  # std of 800 normals: relative SE 2.5 %, band 4 SE


def test_v2v_links_are_exactly_the_pairs_within_the_radius_on_the_ring():
    """Brute force over all pairs, minimum image along the 100 m ring."""
    for radius in (10.0, 30.0, 50.0):
        sim = simulate(Scenario(n_steps=5, radius=radius), rng=3)
        for t in range(5):
            a, b, sel = _v2v(sim, t)
            ia, ib = np.triu_indices(32, 1)
            d = _min_image_distance(sim, t, ia, ib)
            expect = set(zip(ia[d <= radius].tolist(), ib[d <= radius].tolist()))
            assert set(zip(a.tolist(), b.tolist())) == expect
            np.testing.assert_allclose(sim.link_true[sel], _min_image_distance(sim, t, a, b))
    # the ring wraps: some links join vehicles more than 50 m apart in unwrapped x
    a, b, _ = _v2v(sim, 0)
    assert np.any(np.abs(sim.truth[0, a, 0] - sim.truth[0, b, 0]) > 50.0)


def test_ten_metre_radius_gives_about_five_neighbours():
    """The paper's caption: radius 10 m ~ 5 neighbours (32 vehicles on 100 m x 16 m)."""
    sim = simulate(Scenario(n_steps=50, radius=10.0), rng=4)
    assert 3.5 < sim.mean_neighbours() < 6.5


def test_graphs_follow_the_core_conventions_and_feed_mobile_bounds():
    sim = simulate(Scenario(n_steps=3), rng=5)
    G = sim.graph(1)
    assert G.graph["torus"] == (100.0, math.inf)
    assert crlb.agents(G) == list(range(32))
    sl = sim.links(1)
    assert G.number_of_edges() == sl.stop - sl.start
    sats = crlb.anchors(G)
    assert all(len(G.nodes[s]["pos"]) == 3 for s in sats)
    classes = {c for _, _, c in G.edges(data="link_class")}
    assert classes <= {"veh", "sat"}
    for _, _, d in G.edges(data=True):
        assert d["range"] in sim.link_range[sl]
    b = mobile_bounds(sim.graphs(), sim.scenario.noise_models(), sigma_ins=1.0, dt=0.1)
    assert b.full_rmse.shape == (3, 32)


# --------------------------------------------------------------------- LOS/NLOS Markov chain


@pytest.mark.slow
def test_markov_chain_stationary_distribution_and_persistence():
    """Every pair linked at every step (radius 60 m > 51.4 m), alpha = 0.3, rho = 0.6.

    LOS fraction = alpha and lag-1 autocorrelation = rho, within 4 standard
    errors: the indicator is an AR(1)-like chain, so the mean of n = 496 * T
    values has variance alpha (1 - alpha) (1 + rho) / ((1 - rho) n) (pairs
    independent); the autocorrelation estimate has standard error about
    sqrt((1 - rho^2) / n).
    """
    alpha, rho, T = 0.3, 0.6, 200 if not FULL else 2000
    sim = simulate(Scenario(n_steps=T, radius=60.0, alpha=alpha, los_persistence=rho,
                            mask_deg=(90.0, 90.0)), rng=6)  # fmt: skip
    z = sim.link_los.reshape(T, 496).astype(float)
    n = z.size
    se_mean = math.sqrt(alpha * (1 - alpha) * (1 + rho) / ((1 - rho) * n))
    assert abs(z.mean() - alpha) < 4 * se_mean
    c = z - z.mean()
    acf = np.sum(c[1:] * c[:-1]) / np.sum(c * c)
    assert abs(acf - rho) < 4 * math.sqrt((1 - rho**2) / n)


@pytest.mark.slow
def test_new_links_start_from_the_stationary_distribution():
    """With rho = 0.9 a link that (re)appears is LOS with probability alpha whatever its state
    when it was last seen: P(LOS | last LOS) = P(LOS | last NLOS) = alpha, within 4 binomial
    standard errors. Satellite links flicker with the random mask (a satellite near 69 deg
    is seen at about half the steps), so most gaps are one or two steps long, where a chain
    that kept running while the link was absent would give P(LOS | last LOS) ~ 0.9."""
    alpha = 0.3
    sim = simulate(Scenario(n_steps=300, radius=0.01, alpha=alpha, los_persistence=0.9),
                   rng=7)  # fmt: skip
    prev: set = set()
    last_state: dict = {}
    after: dict = {True: [], False: []}
    for t in range(sim.n_steps):
        sl = sim.links(t)
        pairs = list(zip(sim.link_a[sl].tolist(), sim.link_b[sl].tolist()))
        for p, z in zip(pairs, sim.link_los[sl].tolist()):
            if p not in prev and p in last_state:
                after[last_state[p]].append(z)
            last_state[p] = z
        prev = set(pairs)
    for last, states in after.items():
        n = len(states)
        assert n > 400, (last, n)
        assert abs(np.mean(states) - alpha) < 4 * math.sqrt(alpha * (1 - alpha) / n), last


def test_range_noise_models():
    """LOS residuals ~ N(0, sigma_R^2); NLOS residuals have mean tau (ex-Gaussian); satellite
    readings are exact 3-D distances plus noise. 4-standard-error bands."""
    sim = simulate(Scenario(n_steps=40, sigma_r=2.0, tau=5.0), rng=8)
    v2v = ~sim.is_satellite_link()
    res = sim.link_range - sim.link_true
    los = res[v2v & sim.link_los]
    nlos = res[v2v & ~sim.link_los]
    assert abs(los.mean()) < 4 * 2.0 / math.sqrt(los.size)
    assert abs(los.std() - 2.0) < 4 * 2.0 / math.sqrt(2 * los.size)
    sd = math.sqrt(4.0 + 25.0)
    assert abs(nlos.mean() - 5.0) < 4 * sd / math.sqrt(nlos.size)
    sat = sim.is_satellite_link()
    t = np.searchsorted(sim.offsets, np.flatnonzero(sat), side="right") - 1
    a, s = sim.link_a[sat], sim.link_b[sat] - sim.n_vehicles
    pos = np.concatenate([sim.truth[t, a], np.zeros((a.size, 1))], axis=1)
    np.testing.assert_allclose(sim.link_true[sat], np.linalg.norm(sim.sat_enu[t, s] - pos, axis=1))


# ------------------------------------------------------------------------------ satellites


@pytest.mark.slow
def test_visibility_rate_matches_the_satellites_statistic():
    """[55, 85] deg masks at the default epoch: satellites seen per vehicle and step =
    mean_visible_count of the elevations (crlb.gnss), within 4 standard errors
    (per vehicle-step counts are independent given the geometry: variance
    sum p (1 - p))."""
    sc = Scenario(n_steps=100 if not FULL else 1000)
    sim = simulate(sc, rng=9)
    gps = gps_nominal(week=PAPER_WEEK)
    _, el = azimuth_elevation(gps, PAPER_WEEK, sc.tow + np.arange(sc.n_steps) * sc.dt, 0.0, 0.0)
    p = np.clip((np.degrees(el) - 55.0) / 30.0, 0, 1)
    expected = float(mean_visible_count(el, (55.0, 85.0)).mean())
    var = float((p * (1 - p)).sum(axis=1).mean())
    n = sc.n_steps * sim.n_vehicles
    assert abs(sim.mean_satellites_seen() - expected) < 4 * math.sqrt(var / n)
    # the paper's "one satellite over every two time instants"
    assert 0.4 < expected < 0.6


def test_fixed_mask_and_galileo():
    sim = simulate(Scenario(n_steps=2, mask_deg=(0.0, 0.0), constellation="gps+galileo"), rng=10)
    assert sim.n_satellites == 48
    assert sim.sat_names[0].startswith("GPS") and sim.sat_names[-1].startswith("Galileo")
    # everything above the horizon is seen by everyone
    assert sim.mean_satellites_seen() == pytest.approx(np.sum(sim.sat_enu[0, :, 2] > 0), abs=0.5)


def test_any_yuma_almanac_is_accepted():
    sim = simulate(Scenario(n_steps=2, constellation=ALMANAC, mask_deg=(0.0, 0.0)), rng=11)
    assert sim.n_satellites == 31
    assert sim.mean_satellites_seen() > 5


def test_malformed_almanac_names_the_file_line(tmp_path):
    text = open(ALMANAC).read().replace("Eccentricity:               0.8266448975E-002",
                                        "Eccentricity:               zero", 1)  # fmt: skip
    bad = tmp_path / "bad.alm"
    bad.write_text(text)
    with pytest.raises(InvalidParameterError, match=r"constellation: .*bad\.alm.*line 4"):
        Scenario(constellation=str(bad))
    with pytest.raises(InvalidParameterError, match="neither 'gps', 'galileo' nor an almanac"):
        Scenario(constellation="glonass")


# ------------------------------------------------------------------------------------ INS


def test_ins_noise_level():
    """std of (reading - true displacement) = sigma_INS dt per coordinate, within 4 SE."""
    sim = simulate(Scenario(n_steps=200, sigma_ins=2.0), rng=12)
    w = sim.ins[1:] - np.diff(sim.truth, axis=0)
    n = w.size
    assert abs(w.std() - 0.2) < 4 * 0.2 / math.sqrt(2 * n)
    assert abs(w.mean()) < 4 * 0.2 / math.sqrt(n)
    assert np.all(sim.ins[0] == 0)


# ------------------------------------------------------------------------ seeds and streams


def test_reproducible_from_a_seed():
    a, b = simulate(Scenario(n_steps=5), rng=13), simulate(Scenario(n_steps=5), rng=13)
    for name in ("truth", "ins", "mask", "link_range", "link_los", "prior_mean"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    c = simulate(Scenario(n_steps=5), rng=14)
    assert not np.array_equal(a.link_range, c.link_range)


def test_streams_are_independent():
    """Changing alpha, the radius or a noise level leaves the other streams untouched."""
    base = simulate(Scenario(n_steps=6, radius=30.0), rng=15)
    other = simulate(Scenario(n_steps=6, radius=20.0, alpha=0.8, sigma_ins=3.0), rng=15)
    np.testing.assert_array_equal(base.truth, other.truth)
    np.testing.assert_array_equal(base.mask, other.mask)
    np.testing.assert_array_equal(base.prior_mean, other.prior_mean)
    # the INS noise is scaled, not redrawn
    np.testing.assert_allclose((other.ins - base.ins)[1:],
                               2.0 * (base.ins[1:] - np.diff(base.truth, axis=0)))  # fmt: skip
    # links present in both runs: same Gaussian noise draw (rho = 0), so equal LOS residuals
    key = lambda s: {  # noqa: E731
        (int(np.searchsorted(s.offsets, i, side="right") - 1), a, b): (r, z)
        for i, (a, b, r, z) in enumerate(
            zip(s.link_a, s.link_b, s.link_range - s.link_true, s.link_los)
        )
    }
    kb, ko = key(base), key(other)
    common = [k for k in ko if k in kb and kb[k][1] and ko[k][1]]
    assert len(common) > 100
    assert all(kb[k][0] == pytest.approx(ko[k][0], abs=1e-9) for k in common)


# ----------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("kw", "match"),
    [({"sigma_r": -1.0}, "sigma_r must be > 0"), ({"sigma_sat": 0.0}, "sigma_sat"),
     ({"sigma_ins": -1}, "sigma_ins"), ({"tau": -5.0}, "tau"),
     ({"alpha": 1.5}, r"alpha must be in \[0, 1\]"), ({"alpha": -0.1}, "alpha"),
     ({"radius": 0.0}, "radius must be > 0"), ({"n_lanes": 1, "vehicles_per_lane": 1},
                                               "at least 2 vehicles"),
     ({"los_persistence": 1.0}, "los_persistence"), ({"mask_deg": (60.0, 50.0)}, "mask_deg"),
     ({"lane_directions": (1, 0, 1, 1)}, "lane_directions"), ({"n_steps": 0}, "n_steps"),
     ({"prior_sigma": float("nan")}, "prior_sigma")],
)  # fmt: skip
def test_invalid_settings_name_the_field(kw, match):
    with pytest.raises(InvalidParameterError, match=match):
        Scenario(**kw)


def test_mapping_errors_name_the_key():
    with pytest.raises(InvalidParameterError, match=r"scenario\.sigma_R: unknown key"):
        scenario_from_mapping({"sigma_R": 1.0})
    with pytest.raises(InvalidParameterError, match=r"scenario\.alpha must be in"):
        scenario_from_mapping({"alpha": 2.0})
    assert scenario_from_mapping({"mask_deg": [50, 60]}).mask_deg == (50.0, 60.0)


def test_noise_models_per_link_class():
    m = Scenario(alpha=0.5, sigma_r=2.0, tau=5.0, sigma_sat=10.0).noise_models()
    assert m["veh"] == crlb.los_nlos(0.5, crlb.Gaussian(2.0), crlb.ExGaussian(2.0, tau=5.0))
    assert m["sat"] == crlb.los_nlos(0.5, crlb.Gaussian(10.0), crlb.ExGaussian(10.0, tau=5.0))
    assert Scenario(alpha=0.0).noise_models()["veh"] == crlb.ExGaussian(1.0, tau=5.0)
