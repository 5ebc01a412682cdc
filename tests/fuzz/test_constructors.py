"""Fuzz every public constructor and entry point that takes numbers.

The property, for each: called with arbitrary values (floats including +-inf,
nan, +-0, subnormals and 1e-308..1e308, negative numbers, and wrong types:
strings, None, bools, lists, complex, objects), it either returns a valid
result (finite where finiteness is promised, never nan) or raises a
:class:`crlb.errors.CrlbError`: never another exception (OverflowError,
ZeroDivisionError, TypeError or ValueError from deep inside, LinAlgError) and
never a warning (warnings are errors inside :func:`outcome`).

Targets: the noise models and their builders, ``fisher_information`` and
``los_nlos_information``, the measurement models, ``random_network`` (and the
bounds of what it builds), ``position_bounds`` on arbitrary small matrices, the
scaling laws, ``mobile_bounds``' scalar parameters, ``crlb.vehicular.Scenario``
and ``FilterSettings``, ``crlb.design.DesignProblem`` and ``crlb.gnss.dop``.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import networkx as nx
import numpy as np
import scipy.sparse as sp
from hypothesis import given
from hypothesis import strategies as st

from crlb import (
    ExGaussian,
    Exponential,
    Gaussian,
    Mixture,
    NoiseModel,
    Uniform,
    agent_law,
    agent_law_corollary,
    anchor_law,
    fisher_information,
    los_nlos,
    los_nlos_information,
    mobile_bounds,
    network_bounds,
    position_bounds,
    random_network,
    rho_disk,
    rho_square,
    rho_torus,
)
from crlb.errors import CrlbError
from crlb.measurements import RSS, Bearing, Elevation, Range
from crlb.noise import paper_mixture

from ._profile import fuzz_settings

# ------------------------------------------------------------------ the values


#: Floats at the edges of the float range and of the documented domains.
EXTREME = st.sampled_from(
    [0.0, -0.0, 5e-324, 1e-320, 2.2250738585072014e-308, 1e-308, 1e-300, 1e-155, 1e-154,
     1e-150, 1e-16, 1.0, 1e15, 1e150, 1e153, 1e154, 1e200, 1e300, 1e308,
     1.7976931348623157e308, math.inf, -math.inf, math.nan, -1.0, -1e-300, -1e300]
)  # fmt: skip
#: Any float at all (hypothesis draws subnormals, huge and non-finite ones).
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
#: Wrong types in a numeric position.
WRONG = st.one_of(
    st.text(max_size=4),
    st.sampled_from(["1.5", "inf", "nan", "", b"1"]),
    st.none(),
    st.booleans(),
    st.lists(st.floats(-2.0, 2.0), max_size=3),
    st.just(1.0 + 2.0j),
    st.just(object()),
    st.just(np.array([1.0, 2.0])),
    st.just(np.float64(2.0)),
    st.just(np.int64(3)),
    st.just(np.bool_(True)),
)


def numbers(typical: st.SearchStrategy | None = None) -> st.SearchStrategy:
    """Mostly numbers (typical, extreme, any float, ints), sometimes a wrong type."""
    typical = st.floats(0.1, 10.0) if typical is None else typical
    return st.one_of(typical, typical, EXTREME, ANY_FLOAT, st.integers(-(10**20), 10**20), WRONG)


def counts(high: int = 6) -> st.SearchStrategy:
    """Small counts, sometimes negative, a float, a bool or another wrong type."""
    return st.one_of(st.integers(0, high), st.integers(0, high), st.integers(-3, -1), WRONG)


NOISE_POINTS = np.array(
    [-math.inf, -1e308, -1e20, -40.0, -1.0, -1e-300, 0.0, 1e-300, 0.5, 3.0, 1e20, 1e308, math.inf]
)


def outcome(call, *args, **kwargs) -> Any:
    """``call(...)``'s result, or None if it raised a CrlbError; warnings are errors."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return call(*args, **kwargs)
        except CrlbError:
            return None


def in_silence(call, *args, **kwargs) -> Any:
    """``call(...)`` with warnings as errors (for methods of a valid result)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return call(*args, **kwargs)


# -------------------------------------------------------------------- the noise


def check_model(p: NoiseModel) -> None:
    """What a valid model promises: moments that are numbers (inf past the float range),
    densities without nan, and a g that is a positive normal float or a CrlbError."""
    assert isinstance(p, NoiseModel)
    mean, var = in_silence(lambda: p.mean), in_silence(lambda: p.var)
    assert not math.isnan(mean) and var >= 0.0
    logp = in_silence(p.logpdf, NOISE_POINTS)
    score = in_silence(p.score, NOISE_POINTS)
    pdf = in_silence(p.pdf, NOISE_POINTS)
    assert logp.shape == score.shape == pdf.shape == NOISE_POINTS.shape
    assert not np.isnan(logp).any() and not np.isnan(pdf).any() and (pdf >= 0).all()
    assert not np.isnan(score[logp > -np.inf]).any()  # nan only where p = 0
    assert not np.isnan(in_silence(p.quadrature_points)).any()
    reason = in_silence(p.regularity)
    assert reason is None or isinstance(reason, str)
    if not isinstance(p, Mixture):
        in_silence(p.to_scipy)
    g = outcome(fisher_information, p)
    if reason is not None:
        assert g is None  # irregular: refused
    elif g is not None:
        assert isinstance(g, float) and 2.2250738585072014e-308 <= g <= 1.7976931348623157e308


LENGTH = numbers(st.floats(1e-3, 1e3))
LOC = numbers(st.floats(-10.0, 10.0))


@st.composite
def models(draw, depth: int = 0):
    """A noise model built from fuzzed parameters, or None where its constructor refused."""
    kind = draw(st.sampled_from(["gauss", "exg", "exp", "unif", "mix", "losnlos", "paper"]))
    if depth >= 2 and kind in ("mix", "losnlos"):
        kind = "gauss"
    if kind == "gauss":
        return outcome(Gaussian, draw(LENGTH), loc=draw(LOC))
    if kind == "exg":
        return outcome(ExGaussian, draw(LENGTH), tau=draw(LENGTH), loc=draw(LOC))
    if kind == "exp":
        return outcome(Exponential, draw(LENGTH), loc=draw(LOC))
    if kind == "unif":
        return outcome(Uniform, draw(LOC), high=draw(LOC))
    if kind == "paper":
        nlos = draw(st.one_of(st.sampled_from(["exgaussian", "gaussian"]), WRONG))
        return outcome(
            paper_mixture, draw(numbers(st.floats(0, 1))), draw(LENGTH), tau=draw(LENGTH), nlos=nlos
        )
    parts = draw(st.lists(models(depth + 1), min_size=1, max_size=3))
    parts = [p if p is not None else draw(st.one_of(WRONG, st.just(Gaussian(1.0)))) for p in parts]
    if kind == "losnlos":
        return outcome(los_nlos, draw(numbers(st.floats(0, 1))), parts[0], parts[-1])
    w = draw(
        st.one_of(
            st.lists(numbers(st.floats(0, 1)), min_size=len(parts), max_size=len(parts)),
            st.just([1.0 / len(parts)] * len(parts)),
            WRONG,
        )
    )
    return outcome(Mixture, parts, weights=w)


@fuzz_settings(max_examples=150)
@given(models())
def test_noise_models(p):
    if p is not None:
        check_model(p)


@fuzz_settings()
@given(
    alpha=st.one_of(numbers(st.floats(0, 1)), st.lists(numbers(st.floats(0, 1)), max_size=3)),
    los=models(),
    nlos=models(),
    derivative=st.booleans(),
)
def test_los_nlos_information(alpha, los, nlos, derivative):
    los = Gaussian(1.0) if los is None else los
    nlos = ExGaussian(1.0, tau=5.0) if nlos is None else nlos
    out = outcome(los_nlos_information, alpha, los, nlos, derivative=derivative)
    if out is None:
        return
    g, dg = out if derivative else (out, np.zeros(np.shape(out)))
    assert np.all(np.isfinite(g)) and np.all(g > 0) and np.all(np.isfinite(dg))


@fuzz_settings(max_examples=30)
@given(st.one_of(WRONG, EXTREME, st.just(Gaussian)))
def test_fisher_information_of_what_is_not_a_model(value):
    assert outcome(fisher_information, value) is None


# ------------------------------------------------------------ measurement models


DIFFS = st.lists(
    st.lists(st.one_of(st.floats(-10.0, 10.0), EXTREME.filter(math.isfinite)), min_size=3,
             max_size=3),
    min_size=1, max_size=4,
)  # fmt: skip


@fuzz_settings()
@given(p0=numbers(st.floats(-80.0, 0.0)), diff=DIFFS, exponent=numbers(st.floats(1.5, 4.0)))
def test_measurement_models(p0, diff, exponent):
    rss = outcome(RSS, p0=p0)
    if rss is not None:
        assert math.isfinite(rss.p0)
    d3 = np.array(diff)
    for model in (Range(), Bearing(), Elevation(), RSS()):
        for d in (d3, d3[:, :2]):
            if isinstance(model, Elevation) and d.shape[1] == 2:
                assert outcome(model.gradient, d) is None
                continue
            grad = in_silence(model.gradient, d)
            value = in_silence(model.value, d)
            ok = ~in_silence(model.degenerate, d)
            assert grad.shape == d.shape and not np.isnan(grad[ok]).any()
            assert not np.isnan(value[ok]).any()
            if isinstance(model, Range):
                np.testing.assert_allclose(np.linalg.norm(grad[ok], axis=1), 1.0, rtol=1e-15)
    if isinstance(exponent, float) and math.isfinite(exponent):
        in_silence(RSS().gradient, d3, path_loss_exponent=np.full(len(d3), exponent))


# -------------------------------------------------------------------- networks


def check_bounds(b, n: int | None = None) -> None:
    """A valid PositionBounds: no nan, finite where localizable, inf where not."""
    if n is not None:
        assert len(b.agents) == n
    ok = b.localizable
    assert not np.isnan(b.rmse).any() and not np.isnan(b.covariance).any()
    assert np.all(np.isfinite(b.rmse[ok])) and np.all(b.rmse[ok] >= 0)
    assert np.all(np.isinf(b.rmse[~ok]))
    d = np.diagonal(b.covariance[ok], axis1=1, axis2=2)
    assert np.all(d >= 0)
    s = b.summary()
    assert s["n_localizable"] == int(ok.sum())
    for key in ("mean_rmse", "max_rmse", "mean_rmse_localizable", "max_rmse_localizable"):
        assert s[key] is None or not math.isnan(s[key])


@fuzz_settings()
@given(
    n_agents=counts(8),
    n_anchors=counts(5),
    radius=numbers(st.floats(0.1, 2.0)),
    size=numbers(st.floats(0.5, 5.0)),
    dim=st.one_of(st.sampled_from([2, 3]), counts(4)),
    torus=st.one_of(st.booleans(), WRONG),
)
def test_random_network_and_its_bounds(n_agents, n_anchors, radius, size, dim, torus):
    G = outcome(random_network, n_agents, n_anchors, radius, size, dim=dim, torus=torus, rng=1)
    if G is None:
        return
    assert isinstance(G, nx.Graph) and G.number_of_nodes() == n_agents + n_anchors
    for sparse in (False, True):
        b = outcome(network_bounds, G, Gaussian(1.0), sparse=sparse, allow_singular=True)
        if b is not None:
            check_bounds(b, n_agents)


@st.composite
def psd(draw, n: int):
    """A PSD n x n matrix of random rank, sometimes times a power of two of any size."""
    rank = draw(st.integers(0, n))
    A = np.array(draw(st.lists(st.floats(-3, 3), min_size=n * rank, max_size=n * rank)))
    F = A.reshape(n, rank) @ A.reshape(n, rank).T
    if draw(st.booleans()):  # an exact power of two of any size (inf past the range)
        with np.errstate(over="ignore", under="ignore"):
            F = np.ldexp(F, draw(st.integers(-1100, 1100)))
    return F


@st.composite
def matrices(draw):
    """Small matrices: symmetric PSD, symmetric arbitrary, or anything, with any entries."""
    n = draw(st.sampled_from([0, 1, 2, 3, 4, 6]))
    entry = st.one_of(st.floats(-3.0, 3.0), EXTREME, ANY_FLOAT)
    kind = draw(st.sampled_from(["psd", "psd", "symmetric", "any"]))
    if kind == "psd":
        return draw(psd(n))
    M = np.array(draw(st.lists(entry, min_size=n * n, max_size=n * n)), dtype=float)
    M = M.reshape(n, n)
    return np.triu(M) + np.triu(M, 1).T if kind == "symmetric" else M


@fuzz_settings(max_examples=150)
@given(
    F=st.one_of(matrices(), matrices(), WRONG),
    dim=st.one_of(st.sampled_from([1, 2, 3]), st.sampled_from([1, 2]), counts(4)),
    rtol=st.one_of(st.just(1e-10), numbers(st.floats(1e-12, 0.5))),
    sparse=st.booleans(),
    agents=st.one_of(st.none(), st.none(), WRONG),
)
def test_position_bounds_on_arbitrary_matrices(F, dim, rtol, sparse, agents):
    if sparse and isinstance(F, np.ndarray) and F.ndim == 2:
        F = sp.csr_array(F)
    b = outcome(position_bounds, F, dim=dim, rtol=rtol, agents=agents, allow_singular=True)
    if b is not None:
        check_bounds(b)


# ------------------------------------------------------------------ scaling laws


@fuzz_settings()
@given(
    F=st.one_of(matrices(), WRONG),
    n_new=st.one_of(counts(50), st.lists(counts(50), max_size=3)),
    rho=numbers(st.floats(0.01, 1.0)),
    g=numbers(st.floats(0.01, 100.0)),
    rtol=st.one_of(st.just(1e-10), numbers(st.floats(1e-12, 0.5))),
)
def test_anchor_law_and_corollary(F, n_new, rho, g, rtol):
    for law in (anchor_law, agent_law_corollary):
        out = outcome(law, F, n_new, rho, g, rtol=rtol)
        if out is not None:
            assert np.all(np.isfinite(out)) and np.all(np.asarray(out) > 0)


@fuzz_settings()
@given(
    F=st.one_of(matrices(), WRONG),
    N=counts(3),
    M=counts(6),
    n_new=counts(40),
    rho=numbers(st.floats(0.01, 1.0)),
    g=numbers(st.floats(0.01, 100.0)),
)
def test_agent_law(F, N, M, n_new, rho, g):
    law = outcome(agent_law, F, N, M, n_new, rho, g)
    if law is not None:
        assert np.all(np.isfinite(law.matrix)) and math.isfinite(law.trace) and law.trace > 0


@fuzz_settings()
@given(radius=numbers(st.floats(0.01, 2.0)), size=numbers(st.floats(0.1, 3.0)))
def test_rho(radius, size):
    for rho in (rho_disk, rho_torus, rho_square):
        r = outcome(rho, radius, size)
        if r is not None:
            assert isinstance(r, float) and 0.0 < r <= 1.0


# ------------------------------------------------------------------ mobile bounds


def _steps() -> list[nx.Graph]:
    out = []
    for t in range(3):
        G = nx.Graph()
        G.add_node("car", pos=(float(t), 0.0))
        G.add_node("bike", pos=(3.0, 1.0 + t))
        G.add_node("A", pos=(10.0, 0.0), anchor=True)
        G.add_node("B", pos=(0.0, 10.0), anchor=True)
        if t != 1:
            G.add_edges_from([("car", "A"), ("car", "B"), ("bike", "car")])
        out.append(G)
    return out


STEPS = _steps()
INS = st.one_of(st.none(), numbers(st.floats(0.01, 10.0)))


@fuzz_settings()
@given(
    sigma_ins=INS,
    dt=INS,
    sigma_displacement=INS,
    rtol=st.one_of(st.just(1e-10), numbers(st.floats(1e-12, 0.5))),
    sigma=numbers(st.floats(0.1, 10.0)),
    smoothing=st.booleans(),
    causal=st.booleans(),
)
def test_mobile_bounds_scalar_parameters(
    sigma_ins, dt, sigma_displacement, rtol, sigma, smoothing, causal
):
    noise = outcome(Gaussian, sigma)
    b = outcome(
        mobile_bounds,
        STEPS,
        noise if noise is not None else Gaussian(1.0),
        sigma_ins=sigma_ins,
        dt=dt,
        sigma_displacement=sigma_displacement,
        rtol=rtol,
        smoothing=smoothing,
        causal=causal,
    )
    if b is not None:
        for rmse, ok in (
            (b.full_rmse, b.full_localizable),
            (b.causal_rmse, b.causal_localizable),
        ):
            if rmse is not None:
                assert not np.isnan(rmse).any() and np.all(np.isfinite(rmse[ok]))
                assert np.all(np.isinf(rmse[~ok]))
        in_silence(b.to_dict)


@fuzz_settings()
@given(n_agents=counts(4), n_steps=counts(5), sigma=INS, dim=st.one_of(counts(3), WRONG))
def test_ins_information(n_agents, n_steps, sigma, dim):
    from crlb import ins_information

    F = outcome(ins_information, n_agents, n_steps, sigma, dim=dim)
    if F is not None:
        assert np.all(np.isfinite(F.data)) and F.shape == (n_steps * dim * n_agents,) * 2


@st.composite
def block_stacks(draw):
    """T blocks of PSD matrices at any scale, or arbitrary arrays (any entries, any shape)."""
    T, n = draw(st.integers(1, 4)), draw(st.sampled_from([1, 2, 4]))
    if draw(st.booleans()):
        return np.stack([draw(psd(n)) for _ in range(T)])
    shape = draw(st.sampled_from([(T, n, n), (T, n), (n,), (T, n, n + 1), (0, n, n)]))
    entry = st.one_of(st.floats(-3.0, 3.0), EXTREME, ANY_FLOAT)
    flat = draw(st.lists(entry, min_size=math.prod(shape), max_size=math.prod(shape)))
    return np.array(flat, dtype=float).reshape(shape)


@fuzz_settings()
@given(
    blocks=st.one_of(block_stacks(), block_stacks(), WRONG),
    coupling=st.one_of(numbers(st.floats(0.01, 10.0)), st.lists(numbers(), max_size=3), WRONG),
    dim=st.one_of(st.sampled_from([1, 2]), counts(3)),
    rtol=st.one_of(st.just(1e-10), numbers(st.floats(1e-12, 0.5))),
    agents=st.one_of(st.none(), st.none(), WRONG, st.lists(st.integers(), max_size=4)),
)
def test_block_tridiagonal_bounds(blocks, coupling, dim, rtol, agents):
    from crlb.mobile import block_tridiagonal_bounds

    b = outcome(block_tridiagonal_bounds, blocks, coupling, dim=dim, rtol=rtol, agents=agents)
    if b is None:
        return
    for rmse, ok in ((b.full_rmse, b.full_localizable), (b.causal_rmse, b.causal_localizable)):
        assert not np.isnan(rmse).any() and np.all(np.isfinite(rmse[ok]))
        assert np.all(np.isinf(rmse[~ok]))


# -------------------------------------------------- vehicular, design and gnss


@fuzz_settings(max_examples=80)
@given(
    st.fixed_dictionaries(
        {},
        optional={
            "n_lanes": counts(4),
            "lane_width": numbers(st.floats(1.0, 5.0)),
            "road_length": numbers(st.floats(50.0, 200.0)),
            "vehicles_per_lane": counts(4),
            "speed": numbers(st.floats(0.0, 40.0)),
            "speed_spread": numbers(st.floats(0.0, 2.0)),
            "position_jitter": numbers(st.floats(0.0, 3.0)),
            "dt": numbers(st.floats(0.01, 1.0)),
            "n_steps": counts(200),
            "radius": numbers(st.floats(10.0, 100.0)),
            "sigma_r": numbers(st.floats(0.1, 5.0)),
            "tau": numbers(st.floats(0.1, 10.0)),
            "alpha": numbers(st.floats(0.0, 1.0)),
            "los_persistence": numbers(st.floats(0.0, 0.99)),
            "sigma_sat": numbers(st.floats(1.0, 20.0)),
            "tau_sat": numbers(st.floats(1.0, 10.0)),
            "alpha_sat": st.one_of(st.none(), numbers(st.floats(0.0, 1.0))),
            "sigma_ins": numbers(st.floats(0.1, 3.0)),
            "tow": numbers(st.floats(0.0, 604800.0)),
            "lat": numbers(st.floats(-90.0, 90.0)),
            "lon": numbers(st.floats(-180.0, 180.0)),
            "mask_deg": st.one_of(
                st.tuples(numbers(st.floats(0, 90)), numbers(st.floats(0, 90))), WRONG
            ),
            "prior_sigma": numbers(st.floats(0.1, 50.0)),
            "week": st.one_of(st.none(), counts(3000)),
            # wrong types here are the readers' fuzz (tests/fuzz/test_settings.py)
            "lane_directions": st.one_of(
                st.none(), st.lists(st.sampled_from([1, -1, 0, 2]), max_size=4)
            ),
        },
    )
)
def test_scenario(fields):
    from crlb.vehicular import Scenario

    sc = outcome(Scenario, **fields)
    if sc is None:
        return
    assert sc.n_vehicles >= 2
    models = in_silence(sc.noise_models)
    for p in models.values():
        check_model(p)
    assert in_silence(lambda: sc.sigma_displacement) > 0


@fuzz_settings()
@given(
    st.fixed_dictionaries(
        {},
        optional={
            "n_particles": counts(3000),
            "resample_threshold": numbers(st.floats(0.0, 100.0)),
            "min_distinct": counts(20),
            "redraw_inflation": numbers(st.floats(0.0, 5.0)),
            "divergence_margin": numbers(st.floats(0.0, 50.0)),
            "divergence_sigmas": numbers(st.floats(0.0, 10.0)),
            "use_neighbour_covariance": st.one_of(st.booleans(), WRONG),
        },
    )
)
def test_filter_settings(fields):
    from crlb.vehicular import FilterSettings

    s = outcome(FilterSettings, **fields)
    if s is not None:
        for name in ("resample_threshold", "redraw_inflation", "divergence_margin"):
            assert getattr(s, name) >= 0


@fuzz_settings(max_examples=80)
@given(
    n_agents=counts(20),
    size=numbers(st.floats(10.0, 200.0)),
    radius=numbers(st.floats(5.0, 100.0)),
    target=numbers(st.floats(0.1, 5.0)),
    extra=st.fixed_dictionaries(
        {},
        optional={
            "alpha": st.one_of(numbers(st.floats(0, 1)), st.lists(numbers(st.floats(0, 1)))),
            "los": st.one_of(models(), WRONG),
            "nlos": st.one_of(models(), WRONG),
            "statistic": st.one_of(st.sampled_from(["mean", "worst", "q90", "q1.5"]), WRONG),
            "reliability": numbers(st.floats(0.01, 0.99)),
            "max_anchors": counts(10**6),
            "anchors": st.one_of(st.none(), WRONG, st.lists(st.tuples(LOC, LOC), max_size=3)),
            "agent_positions": st.one_of(st.none(), WRONG),
            "torus": st.one_of(st.booleans(), WRONG),
            "confidence": numbers(st.floats(0.01, 0.99)),
            "rho": st.one_of(st.none(), numbers(st.floats(0.01, 1.0))),
        },
    ),
)
def test_design_problem(n_agents, size, radius, target, extra):
    from crlb.design import DesignProblem

    for key in ("los", "nlos"):
        if key in extra and extra[key] is None:
            del extra[key]  # a refused model: the default
    p = outcome(DesignProblem, n_agents=n_agents, size=size, radius=radius, target=target, **extra)
    if p is None:
        return
    g = in_silence(p.g)
    assert np.all(np.isfinite(g)) and np.all(g > 0)
    rho, _ = in_silence(p.rho_value)
    assert 0 < rho <= 1


ANGLE = st.one_of(st.floats(-7.0, 7.0), st.floats(-7.0, 7.0), EXTREME, ANY_FLOAT)


@fuzz_settings()
@given(
    az=st.one_of(st.lists(ANGLE, min_size=0, max_size=7), WRONG),
    el=st.one_of(st.lists(ANGLE, min_size=0, max_size=7), WRONG),
    clock=st.one_of(st.booleans(), WRONG),
    max_cond=st.one_of(st.just(1e6), numbers(st.floats(10.0, 1e8))),
    batch=st.booleans(),
)
def test_dop(az, el, clock, max_cond, batch):
    from crlb.gnss import dop

    if batch and isinstance(az, list) and isinstance(el, list):
        az, el = [az, az], [el, el]
    d = outcome(dop, az, el, clock=clock, max_cond=max_cond)
    if d is None:
        return
    for name in ("gdop", "pdop", "hdop", "vdop", "tdop"):
        v = np.asarray(getattr(d, name))
        assert np.all(np.isfinite(v)) and np.all(v >= 0)
