"""Quantized RSS and proximity links in networks: Fisher matrix, bounds, bad input, files, CLI."""

import json

import mpmath
import networkx as nx
import numpy as np
import pytest
from scipy.stats import norm

import crlb
from crlb.errors import InvalidNetworkError
from crlb.measurements import RSS
from crlb.quantized import quantized_information

from .cli import run

DIGITS = 40
SIGMA = 4.0  # dB
NP = 2.5

ANCHORS = {"a": (0.0, 0.0), "b": (30.0, 0.0), "c": (0.0, 30.0), "d": (30.0, 30.0)}
AGENTS = {"u": (8.0, 11.0), "v": (21.0, 17.0)}
LINKS = [("u", "a"), ("u", "b"), ("u", "c"), ("v", "b"), ("v", "d"), ("v", "c"), ("u", "v")]


def network(kind="qrss", thresholds=(-40.0, -34.0, -28.0), **attrs):
    """Two agents, four anchors, seven links of one modality (NP, SIGMA, p0 = 0)."""
    G = nx.Graph()
    for n, p in ANCHORS.items():
        G.add_node(n, pos=p, anchor=True)
    for n, p in AGENTS.items():
        G.add_node(n, pos=p)
    for u, v in LINKS:
        if kind == "qrss":
            G.add_edge(u, v, modality="qrss", thresholds=list(thresholds), **attrs)
        elif kind == "proximity":
            G.add_edge(u, v, modality="proximity", threshold=thresholds[0], **attrs)
        else:
            G.add_edge(u, v, modality=kind, **attrs)
    return G


def quantized(**kw):
    return network(sigma_db=SIGMA, path_loss_exponent=NP, **kw)


def mixed_network():
    """qrss and proximity links with per-edge sigma, exponent, p0 and different level counts."""
    G = network("range")
    per_edge = [
        {"modality": "qrss", "thresholds": [-45.0, -38.0, -30.0], "sigma_db": 4.0},
        {"modality": "proximity", "threshold": -35.0, "sigma_db": 6.0, "path_loss_exponent": 3.0},
        {"modality": "qrss", "thresholds": [-33.0], "sigma_db": 3.0, "p0": 2.0},
        {"modality": "qrss", "thresholds": [-50.0, -44.0, -41.0, -37.0, -29.0], "sigma_db": 5.0},
        {"modality": "proximity", "threshold": -31.0, "sigma_db": 2.0, "p0": -3.0},
        {"modality": "qrss", "thresholds": [-40.0, -35.0], "path_loss_exponent": 2.2},
        {"modality": "proximity", "threshold": -27.0, "sigma_db": 4.5},
    ]
    for (u, v), attrs in zip(LINKS, per_edge):
        G.edges[u, v].update(attrs)
    return G


# ----------------------------------------------------------------- independent routes


@mpmath.workdps(DIGITS)
def mp_fisher(G):
    """F = sum_links sum_k grad P_k grad P_k^T / P_k, grad P_k by central differences in mpmath.

    The multinomial log-likelihood's information, with the level probabilities
    computed in 40 digits from the positions and differentiated numerically
    (h = 1e-12: truncation ~1e-24, rounding ~1e-28), so neither the closed
    form of the derivative nor the RSS gradient of crlb is used.
    """
    agents = crlb.agents(G)
    N = len(agents)
    x0 = [mpmath.mpf(c) for a in agents for c in G.nodes[a]["pos"]]  # (x_a, y_a) per agent

    def point(n, x):
        if n in agents:
            i = agents.index(n)
            return x[2 * i], x[2 * i + 1]
        return tuple(mpmath.mpf(c) for c in G.nodes[n]["pos"])

    def probs(x, u, v, d):
        (xu, yu), (xv, yv) = point(u, x), point(v, x)
        dist = mpmath.sqrt((xu - xv) ** 2 + (yu - yv) ** 2)
        mu = d.get("p0", 0.0) - 10 * mpmath.mpf(d.get("path_loss_exponent", 2.0)) * mpmath.log10(
            dist
        )
        s = mpmath.mpf(d.get("sigma_db", 6.0))
        tau = d["thresholds"] if d["modality"] == "qrss" else [d["threshold"]]
        c = [mpmath.mpf(0)] + [mpmath.ncdf((mpmath.mpf(t) - mu) / s) for t in tau] + [1]
        return [c[k + 1] - c[k] for k in range(len(tau) + 1)]

    h = mpmath.mpf("1e-12")
    F = mpmath.zeros(2 * N, 2 * N)
    for u, v, d in G.edges(data=True):
        p = probs(x0, u, v, d)
        grads = []
        for j in range(2 * N):
            xp, xm = list(x0), list(x0)
            xp[j] += h
            xm[j] -= h
            up, down = probs(xp, u, v, d), probs(xm, u, v, d)
            grads.append([(a - b) / (2 * h) for a, b in zip(up, down)])
        for k in range(len(p)):
            g = [grads[j][k] for j in range(2 * N)]
            for i in range(2 * N):
                for j in range(2 * N):
                    F[i, j] += g[i] * g[j] / p[k]
    # crlb's ordering: [x_1..x_N, y_1..y_N]
    order = [2 * i for i in range(N)] + [2 * i + 1 for i in range(N)]
    return np.array([[float(F[i, j]) for j in order] for i in order])


def test_fisher_matrix_matches_the_multinomial_likelihood_in_mpmath():
    G = mixed_network()
    F = crlb.fisher_matrix(G, None)
    ref = mp_fisher(G)
    # 1e-9 relative to the largest entry: the reference is good to ~1e-20, crlb to ~1e-13
    np.testing.assert_allclose(F, ref, rtol=0.0, atol=1e-9 * np.abs(ref).max())
    np.testing.assert_allclose(F, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())


def test_sparse_path_is_the_dense_one():
    G = mixed_network()
    dense = crlb.fisher_matrix(G, None)
    sparse = crlb.fisher_matrix(G, None, sparse=True).toarray()
    np.testing.assert_allclose(sparse, dense, rtol=1e-15, atol=1e-18)


def score_covariance(G, n_samples, rng):
    """Monte Carlo E[s s^T] of the score of the observed levels, and its standard errors.

    Readings P = mu + sigma z are drawn and quantized with searchsorted; the score of
    level k is (phi(b_{k-1}) - phi(b_k)) / (sigma P_k) grad mu (scipy.stats.norm).
    """
    agents = crlb.agents(G)
    N = len(agents)
    gen = np.random.default_rng(rng)
    S = np.zeros((n_samples, 2 * N))
    for u, v, d in G.edges(data=True):
        pu, pv = np.array(G.nodes[u]["pos"]), np.array(G.nodes[v]["pos"])
        diff = pu - pv
        dist = np.hypot(*diff)
        n_p = d.get("path_loss_exponent", 2.0)
        mu = d.get("p0", 0.0) - 10 * n_p * np.log10(dist)
        s = d.get("sigma_db", 6.0)
        tau = np.array(d["thresholds"] if d["modality"] == "qrss" else [d["threshold"]])
        b = np.concatenate([[-np.inf], (tau - mu) / s, [np.inf]])
        pk = np.diff(norm.cdf(b))
        score_k = (norm.pdf(b[:-1]) - norm.pdf(b[1:])) / (s * pk)
        level = np.searchsorted(tau, mu + s * gen.standard_normal(n_samples), side="right")
        grad_u = -10 * n_p / np.log(10) * diff / dist**2  # d mu / d x_u
        for node, sign in ((u, 1.0), (v, -1.0)):
            if node in agents:
                i = agents.index(node)
                S[:, [i, N + i]] += sign * score_k[level][:, None] * grad_u[None, :]
    prods = S[:, :, None] * S[:, None, :]
    return prods.mean(axis=0), prods.std(axis=0) / np.sqrt(n_samples)


def test_score_covariance_by_monte_carlo():
    G = mixed_network()
    F = crlb.fisher_matrix(G, None)
    est, se = score_covariance(G, 40_000, rng=2026)
    assert np.all(np.abs(est - F) <= 4 * se), (est, F, se)


# ----------------------------------------------------------------- structure


def test_one_threshold_is_proximity_exactly():
    for t in (-45.0, -33.0, -20.0):
        q = crlb.fisher_matrix(quantized(thresholds=[t]), None)
        p = crlb.fisher_matrix(quantized(kind="proximity", thresholds=[t]), None)
        np.testing.assert_array_equal(q, p)


def test_bound_tends_to_the_rss_bound_as_levels_multiply():
    """Uniform levels over the links' means +-6 sigma: the gap shrinks as delta^2 (1/K^2)."""
    rss = crlb.network_bounds(network("rss", path_loss_exponent=NP), crlb.Gaussian(SIGMA)).rmse
    mus = RSS().value(
        np.array([np.subtract(*(np.array((AGENTS | ANCHORS)[n]) for n in e)) for e in LINKS]),
        np.full(len(LINKS), NP),
    )
    lo, hi = mus.min() - 6 * SIGMA, mus.max() + 6 * SIGMA
    gaps, deltas = [], []
    for j in range(2, 10):
        tau = np.linspace(lo, hi, 2**j + 1)  # nested: each grid refines the previous one
        q = crlb.network_bounds(quantized(thresholds=tau.tolist()), None).rmse
        gaps.append(q - rss)
        deltas.append((hi - lo) / 2**j / SIGMA)
    gaps, deltas = np.array(gaps), np.array(deltas)
    assert np.all(gaps > 0) and np.all(np.diff(gaps, axis=0) < 0)  # monotone, per agent
    ratio = gaps[:-1] / gaps[1:]
    np.testing.assert_allclose(ratio[-3:], 4.0, rtol=0.01)  # halving delta quarters the gap
    # leading order: I = (1 - delta^2 / 12) / sigma^2 on every link, so rmse grows by delta^2 / 24
    np.testing.assert_allclose(gaps[-1] / rss, deltas[-1] ** 2 / 24, rtol=0.01)


def scaled(G, c):
    H = G.copy()
    for n, p in H.nodes(data="pos"):
        H.nodes[n]["pos"] = tuple(c * x for x in p)
    return H


def test_no_noise_model_applies_and_no_g_reproduces_a_scaling():
    G = quantized()
    F = crlb.fisher_matrix(G, None)
    np.testing.assert_array_equal(crlb.fisher_matrix(G, crlb.Gaussian(1.0)), F)
    np.testing.assert_array_equal(crlb.fisher_matrix(G, crlb.Gaussian(9.0)), F)
    R = network("rss", path_loss_exponent=NP)
    FR = crlb.fisher_matrix(R, crlb.Gaussian(SIGMA))
    for c in (0.5, 2.0, 10.0):
        # RSS (g times geometry): F(cG) = F(G) / c^2 at every scale
        np.testing.assert_allclose(
            c**2 * crlb.fisher_matrix(scaled(R, c), crlb.Gaussian(SIGMA)), FR, rtol=1e-12
        )
        # quantized: the links' information changes by different factors, so
        # c^2 F(cG) is not a multiple of F(G): no g reproduces it
        Fc = c**2 * crlb.fisher_matrix(scaled(G, c), None)
        g = np.sum(Fc * F) / np.sum(F * F)  # the best single factor
        assert np.linalg.norm(Fc - g * F) > 0.05 * np.linalg.norm(Fc)


def test_noise_dict_needs_no_model_for_quantized_classes():
    G = quantized()
    G.add_edge("u", "d", modality="rss", link_class="rss", path_loss_exponent=NP)
    F = crlb.fisher_matrix(G, {"rss": crlb.Gaussian(SIGMA)})
    only_q = quantized()
    only_rss = network("range")
    only_rss.remove_edges_from(list(only_rss.edges))
    only_rss.add_edge("u", "d", modality="rss", path_loss_exponent=NP)
    expected = crlb.fisher_matrix(only_q, None) + crlb.fisher_matrix(only_rss, crlb.Gaussian(SIGMA))
    np.testing.assert_allclose(F, expected, rtol=1e-14)
    G.edges["u", "d"]["link_class"] = "other"
    with pytest.raises(InvalidNetworkError, match=r"link_class 'other'.*has no noise model"):
        crlb.fisher_matrix(G, {"rss": crlb.Gaussian(SIGMA)})


def test_link_information_is_the_module_function_times_the_rss_gradient():
    G = quantized()
    links = crlb.network.extract_links(G)
    w = crlb.fisher.link_weights(links, None)
    mu = RSS().value(links.diff, links.params["path_loss_exponent"])
    np.testing.assert_array_equal(
        w, quantized_information(mu, links.params["sigma_db"], links.params["thresholds"])
    )
    assert np.all(w <= 1 / SIGMA**2)


def test_far_links_carry_nothing_and_are_reported_unlocalizable():
    # thresholds 50 sigma above every link's mean: the information underflows to 0, not nan
    G = quantized(thresholds=[200.0, 210.0])
    assert not crlb.fisher_matrix(G, None).any()
    with pytest.raises(crlb.errors.NotLocalizableError):
        crlb.network_bounds(G, None)
    b = crlb.network_bounds(G, None, allow_singular=True)
    assert not b.localizable.any()


# ----------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("attrs", "param", "match"),
    [
        ({"thresholds": [-30.0, -40.0]}, "thresholds", r"strictly increasing \[dB\], got \[-30"),
        ({"thresholds": [-40.0, -40.0]}, "thresholds", r"a level that can never occur"),
        ({"thresholds": []}, "thresholds", r"at least one threshold"),
        ({"thresholds": -40.0}, "thresholds", r"thresholds must be a list of numbers"),
        ({"thresholds": "-40"}, "thresholds", r"thresholds must be a list of numbers"),
        ({"thresholds": [-40.0, "-30"]}, "thresholds", r"thresholds must be a number"),
        ({"thresholds": [-40.0, True]}, "thresholds", r"thresholds must be a number, got True"),
        ({"thresholds": [-40.0, np.nan]}, "thresholds", r"thresholds must be finite"),
        ({"thresholds": [-np.inf, -40.0]}, "thresholds", r"thresholds must be finite"),
        ({"thresholds": None}, "thresholds", r"a qrss link needs a 'thresholds' attribute"),
        ({"sigma_db": 0.0}, "sigma_db", r"sigma_db must be > 0 \[dB\]"),
        ({"sigma_db": -2.0}, "sigma_db", r"sigma_db must be > 0"),
        ({"sigma_db": "4"}, "sigma_db", r"sigma_db must be a number"),
        ({"sigma_db": np.inf}, "sigma_db", r"sigma_db must be finite"),
        ({"p0": False}, "p0", r"p0 must be a number"),
        ({"path_loss_exponent": [2.0]}, "path_loss_exponent", r"must be a number"),
    ],
)
def test_bad_qrss_edges_are_refused_naming_the_edge(attrs, param, match):
    G = quantized()
    G.edges["v", "d"].update(attrs)
    if attrs.get("thresholds", 0) is None:
        del G.edges["v", "d"]["thresholds"]
    with pytest.raises(InvalidNetworkError, match=r"edge \('v', 'd'\): .*" + match) as exc:
        crlb.fisher_matrix(G, None)
    assert exc.value.edge == ("v", "d") and exc.value.param == param


@pytest.mark.parametrize(
    ("attrs", "match"),
    [
        ({}, r"a proximity link needs a 'threshold' attribute"),
        ({"threshold": "-40"}, r"threshold must be a number"),
        ({"threshold": np.nan}, r"threshold must be finite"),
        ({"threshold": [-40.0]}, r"threshold must be a number"),
    ],
)
def test_bad_proximity_edges_are_refused(attrs, match):
    G = quantized(kind="proximity")
    del G.edges["u", "b"]["threshold"]
    G.edges["u", "b"].update(attrs)
    with pytest.raises(InvalidNetworkError, match=r"edge \('u', 'b'\): " + match) as exc:
        crlb.fisher_matrix(G, None)
    assert exc.value.param == "threshold"


# ----------------------------------------------------------------- files and the CLI


def test_node_link_file_and_crlb_bound(tmp_path, capsys):
    G = mixed_network()
    path = tmp_path / "net.json"
    crlb.write_network(G, path)
    H = crlb.read_network(path)
    np.testing.assert_array_equal(crlb.fisher_matrix(H, None), crlb.fisher_matrix(G, None))
    code, out, err = run(capsys, "bound", str(path), "--json")
    assert code == 0, err
    data = json.loads(out)
    expected = crlb.network_bounds(G, None).rmse
    np.testing.assert_allclose(data["rmse"], expected, rtol=1e-12)


def test_node_link_file_with_a_bad_attribute_names_it(tmp_path, capsys):
    doc = nx.node_link_data(mixed_network(), edges="edges")
    doc["edges"][1]["sigma_db"] = "6"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InvalidNetworkError, match=r"edges\[1\].*sigma_db must be a number"):
        crlb.read_network(path)
    doc["edges"][1]["sigma_db"] = 6.0
    doc["edges"][0]["thresholds"] = [-30.0, -30.0]
    path.write_text(json.dumps(doc))
    code, _, err = run(capsys, "bound", str(path))
    assert code == 1 and "can never occur" in err and "Traceback" not in err


def test_separable_modalities_keep_their_weights_bit_for_bit():
    """The dispatch leaves g untouched on range, bearing and rss links, next to quantized ones."""
    G = mixed_network()
    G.add_edge("u", "d", modality="range", link_class="r")
    G.add_edge("v", "a", modality="bearing", link_class="b")
    G.add_edge("u", "c", key=None, modality="rss", link_class="s", path_loss_exponent=NP)
    noise = {"r": crlb.Gaussian(0.3), "b": crlb.Gaussian(0.02), "s": crlb.Gaussian(SIGMA)}
    links = crlb.network.extract_links(G)
    w = crlb.fisher.link_weights(links, noise)
    for name, model in noise.items():
        sel = links.class_code == links.class_names.index(name)
        assert np.all(w[sel] == crlb.fisher_information(model))
