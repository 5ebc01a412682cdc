"""The mobile bound with random-walk receiver clocks (crlb.mobile_clock)."""

import networkx as nx
import numpy as np
import pytest

from crlb import Gaussian, mobile_bounds, network_bounds
from crlb.errors import InvalidNetworkError, InvalidParameterError
from crlb.mobile_clock import mobile_clock_bounds
from crlb.nuisance import joint_fisher_matrix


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
    b = mobile_clock_bounds(graphs, Gaussian(1.0), sigma_displacement=sigma, clock_drift=drift)
    F, n = _dense_reference(graphs, Gaussian(1.0), sigma, drift)
    inv = np.linalg.inv(F)
    for t in range(4):
        o = t * n
        car = [o + 0, o + 2]
        # dense inverses of a matrix with condition number ~1e6: 1e-9 relative
        np.testing.assert_allclose(b.positions.full_cov[t, 0], inv[np.ix_(car, car)], rtol=1e-8)
        assert b.full_clock_rmse[t, 0] == pytest.approx(np.sqrt(inv[o + 4, o + 4]), rel=1e-8)
        sub = np.linalg.inv(F[: (t + 1) * n, : (t + 1) * n])  # data up to step t only
        # the causal bound has the measurements up to t: the matrix of steps 1..t
        Ft = F[: (t + 1) * n, : (t + 1) * n].copy()
        if t < 3:  # the link to step t + 1 is not in the data up to t
            Ft[o : o + n, o : o + n] -= np.diag(np.array([1 / sigma**2] * 4 + [1 / drift**2, 1.0]))
        sub = np.linalg.inv(Ft)
        np.testing.assert_allclose(b.positions.causal_cov[t, 0], sub[np.ix_(car, car)], rtol=1e-8)
        assert b.causal_clock_rmse[t, 0] == pytest.approx(np.sqrt(sub[o + 4, o + 4]), rel=1e-8)
    assert np.all(np.isnan(b.full_clock_rmse[:, 1]))


def test_one_step_is_the_static_bound():
    G = _step(np.random.default_rng(2))
    b = mobile_clock_bounds([G], Gaussian(0.7), sigma_displacement=1.0, clock_drift=0.1)
    s = network_bounds(G, Gaussian(0.7))
    np.testing.assert_allclose(b.positions.full_cov[0], s.covariance, rtol=1e-10)
    np.testing.assert_allclose(b.full_clock_rmse[0, 0], s.clock_rmse[0], rtol=1e-10)


def test_without_pseudoranges_it_is_mobile_bounds():
    rng = np.random.default_rng(3)
    graphs = [_step(rng, pseudo=False) for _ in range(3)]
    b = mobile_clock_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.1)
    r = mobile_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3)
    np.testing.assert_allclose(b.positions.full_cov, r.full_cov, rtol=1e-10)
    np.testing.assert_allclose(b.positions.causal_cov, r.causal_cov, rtol=1e-10)
    assert np.all(np.isnan(b.full_clock_rmse))


def test_a_clock_not_yet_seen_does_not_hide_a_ranged_position():
    rng = np.random.default_rng(4)
    first = _step(rng)
    for e in list(first.edges):
        if first.edges[e].get("modality") == "pseudorange":
            first.remove_edge(*e)
    first.add_node("mast2", pos=(-30.0, 25.0), anchor=True)
    first.add_edges_from([("car", "mast2"), ("bus", "mast2")])  # ranges fix both positions
    graphs = [first, _step(rng)]
    b = mobile_clock_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.1)
    assert b.positions.causal_localizable[0].all()
    assert b.causal_clock_rmse[0, 0] == np.inf and np.isfinite(b.causal_clock_rmse[1, 0])
    assert np.isfinite(b.full_clock_rmse[0, 0])  # the smoother carries it back


def test_the_clock_costs_position_accuracy():
    rng = np.random.default_rng(5)
    graphs = [_step(rng) for _ in range(5)]
    b = mobile_clock_bounds(graphs, Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.2)
    r = mobile_bounds(
        [_as_range(G) for G in graphs],
        Gaussian(1.0),
        sigma_displacement=0.3,
    )
    assert np.all(b.positions.full_rmse >= r.full_rmse * (1 - 1e-12))


def _as_range(G):
    H = G.copy()
    for e in H.edges:
        H.edges[e]["modality"] = "range"
    return H


def test_bad_input():
    G = _step(np.random.default_rng(6))
    with pytest.raises(InvalidParameterError, match="clock_drift"):
        mobile_clock_bounds([G], Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.0)
    H = G.copy()
    H.nodes["mast"]["pos_sigma"] = 1.0
    with pytest.raises(InvalidNetworkError, match=r"graphs\[1\].*\(pos_sigma\)"):
        mobile_clock_bounds([G, H], Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.1)
    with pytest.raises(InvalidParameterError, match="single graph"):
        mobile_clock_bounds(G, Gaussian(1.0), sigma_displacement=0.3, clock_drift=0.1)


def test_a_prior_on_the_first_step_is_the_scenario_prior():
    from crlb.vehicular import Scenario, scenario_bounds, simulate

    sc = Scenario(n_steps=4, vehicles_per_lane=2, radius=30.0)
    sim = simulate(sc, rng=0)
    graphs = sim.graphs()
    for v in range(sim.n_vehicles):
        graphs[0].nodes[v]["prior_sigma"] = sc.prior_sigma
    b = mobile_clock_bounds(
        graphs, sc.noise_models(), sigma_ins=sc.sigma_ins, dt=sc.dt, clock_drift=1.0
    )
    r = scenario_bounds(sim)
    # no pseudorange: the vehicular route (its own prior blocks) to round-off
    np.testing.assert_allclose(b.positions.full_rmse, r.full_rmse, rtol=1e-9)
    np.testing.assert_allclose(b.positions.causal_rmse, r.causal_rmse, rtol=1e-9)
