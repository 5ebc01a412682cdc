"""The mobile bound with random-walk receiver clocks and priors (crlb.mobile_bounds)."""

import warnings

import networkx as nx
import numpy as np
import pytest

from crlb import Gaussian, fisher_matrix, mobile_bounds, network_bounds
from crlb.errors import InvalidNetworkError, InvalidParameterError
from crlb.fisher import add_diagonal_blocks, assemble, link_gradients, link_weights
from crlb.linalg import dense_inverse_blocks, filtered_information, smoothed_information
from crlb.mobile import block_tridiagonal_bounds, mobile_fisher
from crlb.mobile_clock import mobile_clock_bounds
from crlb.network import extract_links
from crlb.nuisance import clock_entries, clock_owners, joint_fisher_matrix


def _step(rng, pseudo=True, n_sat=4):
    """Two cars linked by a range, a roadside anchor (range), satellites (pseudoranges)."""
    G = nx.Graph()
    G.add_node("car", pos=tuple(rng.uniform(0, 50, 2)))
    G.add_node("bus", pos=tuple(rng.uniform(0, 50, 2)))
    G.add_node("mast", pos=(25.0, -30.0), anchor=True)
    G.add_edges_from([("car", "bus"), ("car", "mast"), ("bus", "mast")])
    for i in range(n_sat):
        az, el = rng.uniform(0, 2 * np.pi), rng.uniform(0.3, 1.4)
        u = np.array([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)])
        G.add_node(f"s{i}", pos=tuple(2e7 * u), anchor=True)
        G.add_edge("car", f"s{i}", modality="pseudorange" if pseudo else "range")
    return G


def _bounds(graphs, noise, **kw):
    return mobile_bounds(graphs, noise, **kw)


def _dense_reference(graphs, noise, sigma, drift):
    """Invert the whole (T (d+1) N)-matrix: steps' joint F plus the random-walk couplings."""
    blocks = [joint_fisher_matrix(G, noise)[0] for G in graphs]
    N, d = 2, 2
    n = (d + 1) * N
    T = len(graphs)
    F = np.zeros((T * n, T * n))
    q = np.array([1 / sigma**2] * (d * N) + [1 / drift**2, 1.0])  # the bus: no clock
    for t, B in enumerate(blocks):
        full = np.zeros((n, n))
        full[: B.shape[0], : B.shape[0]] = B  # the car's clock is row d N, the bus has none
        full[n - 1, n - 1] = 1.0
        F[t * n : (t + 1) * n, t * n : (t + 1) * n] += full
    for t in range(T - 1):
        a, b = slice(t * n, (t + 1) * n), slice((t + 1) * n, (t + 2) * n)
        F[a, a] += np.diag(q)
        F[b, b] += np.diag(q)
        F[a, b] -= np.diag(q)
        F[b, a] -= np.diag(q)
    return F, n


@pytest.mark.parametrize("drift", [0.05, 3.0])
def test_full_and_causal_equal_the_dense_inverse(drift):
    rng = np.random.default_rng(1)
    graphs = [_step(rng) for _ in range(4)]
    sigma = 0.4
    b = _bounds(graphs, Gaussian(1.0), sigma_displacement=sigma, clock_drift_sigma=drift)
    F, n = _dense_reference(graphs, Gaussian(1.0), sigma, drift)
    inv = np.linalg.inv(F)
    for t in range(4):
        o = t * n
        car = [o + 0, o + 2]
        # dense inverses of a matrix with condition number ~1e6: 1e-9 relative
        np.testing.assert_allclose(b.full_cov[t, 0], inv[np.ix_(car, car)], rtol=1e-8)
        assert b.full_clock_rmse[t, 0] == pytest.approx(np.sqrt(inv[o + 4, o + 4]), rel=1e-8)
        # the causal bound has the measurements up to t: the matrix of steps 1..t
        Ft = F[: (t + 1) * n, : (t + 1) * n].copy()
        if t < 3:  # the link to step t + 1 is not in the data up to t
            Ft[o : o + n, o : o + n] -= np.diag(np.array([1 / sigma**2] * 4 + [1 / drift**2, 1.0]))
        sub = np.linalg.inv(Ft)
        np.testing.assert_allclose(b.causal_cov[t, 0], sub[np.ix_(car, car)], rtol=1e-8)
        assert b.causal_clock_rmse[t, 0] == pytest.approx(np.sqrt(sub[o + 4, o + 4]), rel=1e-8)
    assert np.all(np.isnan(b.full_clock_rmse[:, 1]))


def test_one_step_is_the_static_bound():
    G = _step(np.random.default_rng(2))
    b = _bounds([G], Gaussian(0.7), sigma_displacement=1.0, clock_drift_sigma=0.1)
    s = network_bounds(G, Gaussian(0.7))
    np.testing.assert_allclose(b.full_cov[0], s.covariance, rtol=1e-10)
    np.testing.assert_allclose(b.full_clock_rmse[0, 0], s.clock_rmse[0], rtol=1e-10)
    at = b.at(0)  # the static result type, with its clock_rmse
    np.testing.assert_allclose(at.clock_rmse[0], s.clock_rmse[0], rtol=1e-10)
    assert np.isnan(at.clock_rmse[1]) and np.isnan(s.clock_rmse[1])


def test_without_pseudoranges_it_is_mobile_bounds():
    rng = np.random.default_rng(3)
    graphs = [_step(rng, pseudo=False) for _ in range(3)]
    b = _bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift_sigma=0.1)
    r = mobile_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3)
    np.testing.assert_allclose(b.full_cov, r.full_cov, rtol=1e-10)
    np.testing.assert_allclose(b.causal_cov, r.causal_cov, rtol=1e-10)
    assert np.all(np.isnan(b.full_clock_rmse))


def test_without_nuisance_it_is_todays_bound_bit_for_bit():
    """No pseudorange, no prior: the route of today's mobile_bounds (the paper's F per step,
    block_tridiagonal_bounds), exactly."""
    rng = np.random.default_rng(13)
    graphs = [_step(rng, pseudo=False) for _ in range(5)]
    graphs[2].remove_edge("car", "s1")
    noise = {"default": Gaussian(1.3)}
    b = mobile_bounds(graphs, noise, sigma_ins=1.0, dt=0.1)
    G = np.stack([fisher_matrix(g, noise) for g in graphs])
    ref = block_tridiagonal_bounds(G, 1.0 / (1.0 * 0.1) ** 2, dim=2, agents=("car", "bus"),
                                   check_input=False)  # fmt: skip
    for name in ("full_rmse", "causal_rmse", "full_cov", "causal_cov", "full_localizable",
                 "causal_localizable"):  # fmt: skip
        np.testing.assert_array_equal(getattr(b, name), getattr(ref, name), err_msg=name)
    assert np.isnan(b.full_clock_rmse).all() and b.full_clock_rmse.shape == (5, 2)
    assert "clock_rmse" not in b.to_dict()["full"]  # today's summary, unchanged


def _reference_clock_bounds(graphs, noise, sigma, drift, rtol=1e-10):
    """The algorithm of the former crlb.mobile_clock.mobile_clock_bounds, kept as the reference:
    one clock row per agent (a decoupled unit placeholder for an agent without clock)."""
    steps = [extract_links(G, None, nuisance=True) for G in graphs]
    N, d = steps[0].n_agents, steps[0].dim
    owners = np.zeros(N, dtype=bool)
    for links in steps:
        owners |= clock_owners(links)
    n = (d + 1) * N
    clock_index = d * N + np.arange(N)
    info = np.zeros((len(steps), n, n))
    for t, links in enumerate(steps):
        grads, w = link_gradients(links), link_weights(links, noise)
        info[t, : d * N, : d * N] = assemble(links, grads, w)
        if links.prior is not None:
            add_diagonal_blocks(info[t, : d * N, : d * N], links.prior,
                                out=info[t, : d * N, : d * N])  # fmt: skip
        rows, cols, vals = clock_entries(links, grads, w, clock_index)
        np.add.at(info[t], (rows, cols), vals)
        info[t, clock_index[~owners], clock_index[~owners]] = 1.0
    q = np.concatenate([np.full(d * N, 1.0 / sigma**2), np.where(owners, 1.0 / drift**2, 1.0)])
    Q = np.broadcast_to(np.diag(q), (len(steps) - 1, n, n))
    Y = filtered_information(info, Q)
    J = smoothed_information(info, Q, filtered=Y)
    out = {}
    pos_blocks = np.arange(N)[:, None] + N * np.arange(d)[None, :]
    clock_blocks = (d * N + np.arange(N))[:, None]
    for name, X in (("causal", Y), ("full", J)):
        cov, ok, clock = np.empty((len(steps), N, d, d)), np.empty((len(steps), N), bool), []
        for t in range(len(steps)):
            s = np.sqrt(np.where(np.diag(X[t]) > 0, np.diag(X[t]), 1.0))
            A = X[t] / s[:, None] / s[None, :]
            c, ok[t] = dense_inverse_blocks(A, pos_blocks, rtol)
            cov[t] = c / s[pos_blocks][:, :, None] / s[pos_blocks][:, None, :]
            v, okc = dense_inverse_blocks(A, clock_blocks, rtol)
            clock.append(np.where(okc, v[:, 0, 0] / s[clock_blocks[:, 0]] ** 2, np.inf))
        cov[~ok] = np.inf
        out[name] = (cov, ok, np.where(owners, np.sqrt(np.array(clock)), np.nan))
    return out


@pytest.mark.parametrize("seed", [7, 8, 9])
def test_same_result_as_the_former_mobile_clock_bounds(seed):
    rng = np.random.default_rng(seed)
    graphs = [_step(rng, n_sat=int(rng.integers(0, 5))) for _ in range(6)]
    graphs[0].nodes["bus"]["prior_sigma"] = 4.0
    graphs[3].nodes["car"]["prior_sigma"] = [[2.0, 0.3], [0.3, 1.0]]
    sigma, drift = 0.3, float(rng.choice([0.02, 0.5, 5.0]))
    b = mobile_bounds(graphs, Gaussian(1.0), sigma_displacement=sigma, clock_drift_sigma=drift)
    ref = _reference_clock_bounds(graphs, Gaussian(1.0), sigma, drift)
    for which in ("full", "causal"):
        cov, ok, clock = ref[which]
        np.testing.assert_array_equal(getattr(b, f"{which}_localizable"), ok)
        # the same recursions on one fewer (decoupled) row: round-off only
        np.testing.assert_allclose(getattr(b, f"{which}_cov"), cov, rtol=1e-12, atol=0)
        np.testing.assert_allclose(getattr(b, f"{which}_clock_rmse"), clock, rtol=1e-12)


def test_the_deprecated_alias_is_mobile_bounds():
    rng = np.random.default_rng(10)
    graphs = [_step(rng) for _ in range(3)]
    with pytest.warns(DeprecationWarning, match="clock_drift_sigma"):
        a = mobile_clock_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.2)
    b = mobile_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift_sigma=0.2)
    np.testing.assert_array_equal(a.positions.full_cov, b.full_cov)
    np.testing.assert_array_equal(a.full_clock_rmse, b.full_clock_rmse)
    np.testing.assert_array_equal(a.causal_clock_rmse, b.causal_clock_rmse)
    np.testing.assert_array_equal(a.full_clock_rmse_mean, np.nanmean(b.full_clock_rmse, axis=1))


def test_mobile_fisher_with_clocks_inverts_to_the_bounds():
    rng = np.random.default_rng(11)
    graphs = [_step(rng) for _ in range(3)]
    graphs[1].nodes["bus"]["prior_sigma"] = 2.0
    F = mobile_fisher(graphs, Gaussian(1.0), sigma_displacement=0.4,
                      clock_drift_sigma=0.7).toarray()  # fmt: skip
    b = mobile_bounds(graphs, Gaussian(1.0), sigma_displacement=0.4, clock_drift_sigma=0.7)
    n = 5  # x_car, x_bus, y_car, y_bus, the car's clock
    assert F.shape == (3 * n, 3 * n)
    inv = np.linalg.inv(F)
    for t in range(3):
        o = t * n
        bus = [o + 1, o + 3]
        np.testing.assert_allclose(b.full_cov[t, 1], inv[np.ix_(bus, bus)], rtol=1e-8)
        assert b.full_clock_rmse[t, 0] == pytest.approx(np.sqrt(inv[o + 4, o + 4]), rel=1e-8)


def test_a_prior_is_information_at_its_step():
    rng = np.random.default_rng(12)
    graphs = [_step(rng, pseudo=False) for _ in range(3)]
    with_prior = [G.copy() for G in graphs]
    with_prior[1].nodes["car"]["prior_sigma"] = 0.5
    b = mobile_bounds(with_prior, Gaussian(1.0), sigma_displacement=0.3)
    G = np.stack([fisher_matrix(g, Gaussian(1.0)) for g in graphs])
    G[1][[0, 2], [0, 2]] += 4.0  # the car's x and y at step 2
    ref = block_tridiagonal_bounds(G, 1.0 / 0.09, dim=2)
    # 1/0.25 computed through a Cholesky factor of the covariance: round-off
    np.testing.assert_allclose(b.full_cov, ref.full_cov, rtol=1e-13)
    np.testing.assert_allclose(b.causal_cov, ref.causal_cov, rtol=1e-13)
    plain = mobile_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3)
    assert np.all(b.full_rmse <= plain.full_rmse * (1 + 1e-12))  # a prior never hurts


def test_a_clock_not_yet_seen_does_not_hide_a_ranged_position():
    rng = np.random.default_rng(4)
    first = _step(rng)
    for e in list(first.edges):
        if first.edges[e].get("modality") == "pseudorange":
            first.remove_edge(*e)
    first.add_node("mast2", pos=(-30.0, 25.0), anchor=True)
    first.add_edges_from([("car", "mast2"), ("bus", "mast2")])  # ranges fix both positions
    graphs = [first, _step(rng)]
    b = _bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift_sigma=0.1)
    assert b.causal_localizable[0].all()
    assert b.causal_clock_rmse[0, 0] == np.inf and np.isfinite(b.causal_clock_rmse[1, 0])
    assert np.isfinite(b.full_clock_rmse[0, 0])  # the smoother carries it back
    assert b.to_dict()["causal"]["clock_rmse"][0] == [None, None]  # inf, NaN: no number


def test_the_clock_costs_position_accuracy():
    rng = np.random.default_rng(5)
    graphs = [_step(rng) for _ in range(5)]
    b = _bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift_sigma=0.2)
    r = mobile_bounds(
        [_as_range(G) for G in graphs],
        Gaussian(1.0),
        sigma_displacement=0.3,
    )
    assert np.all(b.full_rmse >= r.full_rmse * (1 - 1e-12))


def _as_range(G):
    H = G.copy()
    for e in H.edges:
        H.edges[e]["modality"] = "range"
    return H


def test_bad_input():
    G = _step(np.random.default_rng(6))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(InvalidParameterError, match="clock_drift"):
            mobile_clock_bounds([G], Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.0)
    with pytest.raises(InvalidParameterError, match="clock_drift_sigma"):
        mobile_bounds([G], Gaussian(1.0), sigma_displacement=0.3, clock_drift_sigma=0.0)
    with pytest.raises(InvalidParameterError, match=r"agents 'car'.*give clock_drift_sigma"):
        mobile_bounds([G], Gaussian(1.0), sigma_displacement=0.3)
    with pytest.raises(InvalidParameterError, match="clock_drift_sigma"):
        mobile_fisher([G], Gaussian(1.0), sigma_displacement=0.3)
    H = G.copy()
    H.nodes["mast"]["pos_sigma"] = 1.0
    with pytest.raises(InvalidNetworkError, match=r"graphs\[1\].*\(pos_sigma\).*couples all"):
        _bounds([G, H], Gaussian(1.0), sigma_displacement=0.3, clock_drift_sigma=0.1)
    with pytest.raises(InvalidParameterError, match="single graph"):
        _bounds(G, Gaussian(1.0), sigma_displacement=0.3, clock_drift_sigma=0.1)


def test_clocks_with_a_motion_model_are_refused():
    from crlb.motion import constant_velocity

    G = _step(np.random.default_rng(14))
    motion = constant_velocity(1.0, dt=0.1, dim=2)
    with pytest.raises(InvalidParameterError, match="motion model"):
        mobile_bounds([G, G], Gaussian(1.0), motion=motion, clock_drift_sigma=0.1)
    H = _as_range(G)
    H.nodes["car"]["prior_sigma"] = 3.0  # a prior is position information: fine with motion
    b = mobile_bounds([H, _as_range(G)], Gaussian(1.0), motion=motion)
    assert b.full_rmse.shape == (2, 2)


def test_a_prior_on_the_first_step_is_the_scenario_prior():
    from crlb.vehicular import Scenario, scenario_bounds, simulate

    sc = Scenario(n_steps=4, vehicles_per_lane=2, radius=30.0)
    sim = simulate(sc, rng=0)
    graphs = sim.graphs()
    for v in range(sim.n_vehicles):
        graphs[0].nodes[v]["prior_sigma"] = sc.prior_sigma
    b = _bounds(graphs, sc.noise_models(), sigma_ins=sc.sigma_ins, dt=sc.dt, clock_drift_sigma=1.0)
    r = scenario_bounds(sim)
    # no pseudorange: the vehicular route (its own prior blocks) to round-off
    np.testing.assert_allclose(b.full_rmse, r.full_rmse, rtol=1e-9)
    np.testing.assert_allclose(b.causal_rmse, r.causal_rmse, rtol=1e-9)


def test_mobile_takes_pseudoranges_and_refuses_uncertain_anchors():
    """Moved from tests/test_nuisance.py (test_mobile_refuses_nuisance_until_supported): the
    pseudorange is supported now and needs clock_drift_sigma; pos_sigma is still refused."""
    G = nx.Graph()
    G.add_node("u", pos=(0.0, 0.0))
    G.add_node("v", pos=(1.0, 1.0))
    G.add_node("a", pos=(1.0, 0.0), anchor=True)
    G.add_node("b", pos=(0.0, 1.0), anchor=True)
    G.add_edges_from([("u", "a"), ("u", "b"), ("v", "a"), ("v", "b")])
    H = G.copy()
    G.edges["u", "a"]["modality"] = "pseudorange"
    with pytest.raises(InvalidParameterError, match=r"pseudorange links \(agents 'u'\)"):
        mobile_bounds([G, G], Gaussian(1.0), sigma_displacement=0.1)
    b = mobile_bounds([G, G], Gaussian(1.0), sigma_displacement=0.1, clock_drift_sigma=0.1)
    assert not b.full_localizable[:, 0].any()  # one pseudorange per step: the clock takes x
    assert b.full_localizable[:, 1].all() and np.isnan(b.full_clock_rmse[:, 1]).all()
    H.nodes["a"]["pos_sigma"] = 0.1
    with pytest.raises(InvalidNetworkError, match="not supported by the mobile"):
        mobile_bounds([H], Gaussian(1.0), sigma_displacement=0.1)


def test_the_clock_cost_benchmark_runs_small(capsys):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_mobile_clock.py"
    spec = importlib.util.spec_from_file_location("bench_mobile_clock", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    out = bench.main(["--steps", "3"])
    assert "CPU time of the bound with clocks" in capsys.readouterr().out
    for rows in (out["paper"], out["mask30"], out["mask10"]):
        known, clocks = rows[0], rows[1:]
        # a clock to estimate never helps; an unknown clock is better than no satellite
        assert all(r["full"] >= known["full"] * (1 - 1e-12) for r in clocks)
    none = out["paper"][-1]
    assert none["satellites"] == 0.0
    assert all(r["full"] <= none["full"] * (1 + 1e-12) for r in out["paper"][1:-1])
