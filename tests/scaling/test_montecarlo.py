"""Tests of crlb.scaling: batched geometry, trace of inverse, new-agent gain, drivers."""

from __future__ import annotations

import math
import os

import networkx as nx
import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.fisher import geometry_matrix
from crlb.scaling import (
    LAW_TASK_VERSION,
    add_blocks,
    agent_trials,
    anchor_law_task,
    anchor_trials,
    geometry_matrices,
    law_study,
    link_blocks,
    new_agent_gain,
    positions_traces,
    rho_torus,
    schur_complement,
    trace_inverse,
    uniform_deployments,
)
from crlb.sweep import unit_seed

FULL = bool(os.environ.get("CRLB_FULL"))


def _graph(agents, anchors, radius, torus=None, new_agents=None) -> nx.Graph:
    """Build the network by brute force: pairs within R (minimum image on a torus), no
    anchor-anchor and no new-new links."""
    G = nx.Graph()
    kinds = []
    for k, p in enumerate(agents):
        G.add_node(("u", k), pos=tuple(p))
        kinds.append(("u", k, p))
    if new_agents is not None:
        for j, p in enumerate(new_agents):
            G.add_node(("z", j), pos=tuple(p))
            kinds.append(("z", j, p))
    for a, p in enumerate(anchors):
        G.add_node(("a", a), pos=tuple(p), anchor=True)
        kinds.append(("a", a, p))
    if torus is not None:
        G.graph["torus"] = torus
    for i, (t1, i1, p1) in enumerate(kinds):
        for t2, i2, p2 in kinds[i + 1 :]:
            if t1 == t2 and t1 in ("a", "z"):
                continue
            d = np.asarray(p1) - np.asarray(p2)
            if torus is not None:
                d -= torus * np.round(d / torus)
            if math.hypot(*d) <= radius:
                G.add_edge((t1, i1), (t2, i2))
    return G


@pytest.mark.parametrize("radius, torus", [(0.35, None), (0.35, 1.0), (math.inf, None)])
def test_geometry_matrices_equal_crlb_geometry_matrix_on_graphs(radius, torus):
    rng = np.random.default_rng(0)
    P, Q = rng.uniform(0, 1, (5, 9, 2)), rng.uniform(0, 1, (5, 3, 2))
    F = geometry_matrices(P, Q, radius, torus=torus)
    for b in range(5):
        expected = geometry_matrix(_graph(P[b], Q[b], radius, torus))
        np.testing.assert_allclose(F[b], expected, rtol=0, atol=1e-13)  # same sums, reordered


def test_link_blocks_are_the_anchor_part_of_f_g():
    rng = np.random.default_rng(1)
    P, Q = rng.uniform(0, 1, (3, 6, 2)), rng.uniform(0, 1, (3, 4, 2))
    with_anchors = geometry_matrices(P, Q, 0.5, torus=1.0)
    without = geometry_matrices(P, None, 0.5, torus=1.0)
    np.testing.assert_allclose(
        add_blocks(without, link_blocks(P, Q, 0.5, torus=1.0)), with_anchors, atol=1e-14
    )


def test_geometry_input_errors():
    with pytest.raises(InvalidParameterError, match=r"shape \(B, n, 2\)"):
        geometry_matrices(np.zeros((4, 2)))
    with pytest.raises(InvalidParameterError, match="radius must be > 0"):
        geometry_matrices(np.zeros((1, 2, 2)), radius=0.0)
    with pytest.raises(InvalidParameterError, match=r"deployment 0: agents \(0, 1\) are linked"):
        geometry_matrices(np.zeros((1, 2, 2)))
    with pytest.raises(InvalidParameterError, match="has 2 deployments but agents has 1"):
        geometry_matrices(np.ones((1, 2, 2)) * [[[0], [1]]], np.zeros((2, 1, 2)))


def test_trace_inverse_matches_numpy_and_flags_singular():
    rng = np.random.default_rng(2)
    A = rng.standard_normal((6, 12, 12))
    F = A @ np.swapaxes(A, 1, 2) + 1e-3 * np.eye(12)
    np.testing.assert_allclose(
        trace_inverse(F), np.trace(np.linalg.inv(F), axis1=1, axis2=2), rtol=1e-10
    )
    S = np.stack([np.diag([1.0, 0.0, 2.0]), np.ones((3, 3)), np.eye(3)])
    np.testing.assert_array_equal(trace_inverse(S), [np.inf, np.inf, 3.0])
    with pytest.raises(InvalidParameterError, match="non-finite"):
        trace_inverse(np.full((1, 2, 2), np.nan))


@pytest.mark.parametrize("radius, torus", [(0.45, None), (0.45, 1.0), (math.inf, None)])
def test_positions_traces_equal_the_stacked_route(radius, torus):
    rng = np.random.default_rng(7)
    P, Q = rng.uniform(0, 1, (30, 10, 2)), rng.uniform(0, 1, (30, 4, 2))
    fused = positions_traces(P, Q, radius, torus=torus)
    stacked = trace_inverse(geometry_matrices(P, Q, radius, torus=torus))
    np.testing.assert_array_equal(np.isfinite(fused), np.isfinite(stacked))
    ok = np.isfinite(stacked)
    assert ok.sum() >= 5  # enough localizable deployments to compare
    # same sums in another order, then the same factorization: rounding only, amplified by
    # the condition number (< 1e6 here)
    np.testing.assert_allclose(fused[ok], stacked[ok], rtol=1e-9)
    with pytest.raises(InvalidParameterError, match=r"deployment 0: agent and anchor \(0, 0\)"):
        positions_traces(np.zeros((1, 1, 2)), np.zeros((1, 1, 2)))


def test_new_agent_gain_is_the_exact_schur_complement():
    """Against crlb.geometry_matrix of the enlarged graph and schur_complement (generalized),
    including new agents with 0 or 1 links (singular 2 x 2 blocks)."""
    rng = np.random.default_rng(3)
    B, N, M, J = 4, 6, 3, 12
    P, Q, Z = (rng.uniform(0, 1, (B, n, 2)) for n in (N, M, J))
    for radius, torus in ((0.3, None), (0.3, 1.0), (math.inf, 1.0)):
        gain = new_agent_gain(P, Q, Z, radius, torus=torus)
        n_singular = 0
        for b in range(B):
            G = _graph(P[b], Q[b], radius, torus, new_agents=Z[b])
            base = geometry_matrix(_graph(P[b], Q[b], radius, torus))
            Fbig = geometry_matrix(G)
            n = N + J
            keep = list(range(N)) + list(range(n, n + N))
            S = schur_complement(Fbig, keep, singular="generalized")
            np.testing.assert_allclose(S - base, gain[b], atol=1e-12)
            n_singular += sum(G.degree(("z", j)) < 2 for j in range(J))
        if radius < 1:
            assert n_singular > 0  # the test exercises the singular rule


def test_new_agent_gain_levels_are_cumulative_and_psd():
    rng = np.random.default_rng(4)
    P, Q, Z = (
        rng.uniform(0, 1, (3, 5, 2)),
        rng.uniform(0, 1, (3, 2, 2)),
        rng.uniform(0, 1, (3, 9, 2)),
    )
    G = new_agent_gain(P, Q, Z, 0.5, levels=[0, 4, 9])
    np.testing.assert_array_equal(G[:, 0], 0.0)
    np.testing.assert_allclose(G[:, 1], new_agent_gain(P, Q, Z[:, :4], 0.5), atol=1e-14)
    np.testing.assert_allclose(G[:, 2], new_agent_gain(P, Q, Z, 0.5), atol=1e-14)
    assert np.linalg.eigvalsh(G[:, 2]).min() > -1e-12
    with pytest.raises(InvalidParameterError, match="non-decreasing"):
        new_agent_gain(P, Q, Z, 0.5, levels=[5, 2])


def test_translation_invariance_without_anchors():
    rng = np.random.default_rng(5)
    P, Z = rng.uniform(0, 1, (2, 7, 2)), rng.uniform(0, 1, (2, 50, 2))
    G = new_agent_gain(P, None, Z)
    u = np.kron(np.eye(2), np.ones((7, 1)))
    assert np.abs(G @ u).max() < 1e-12 * np.abs(G).max()


def test_uniform_deployments_do_not_depend_on_batch_size():
    a = uniform_deployments(7, (3, 2), 5.0, rng=11)
    b = uniform_deployments(4, (3, 2), 5.0, rng=11)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x[:4], y)
        assert x.min() >= 0 and x.max() < 5.0


def test_anchor_trials_are_chunk_invariant():
    kw = dict(torus=True, n_deployments=9, rng=12)
    ref = anchor_trials(8, 3, 0.45, 1.0, [0, 20], **kw)
    for chunk in (1, 4):
        other = anchor_trials(8, 3, 0.45, 1.0, [0, 20], chunk=chunk, **kw)
        np.testing.assert_array_equal(other.exact, ref.exact)
        np.testing.assert_array_equal(other.localizable, ref.localizable)


def test_agent_trials_are_chunk_invariant_and_match_the_gain():
    kw = dict(torus=False, n_deployments=5, rng=13)
    ref = agent_trials(6, 4, 0.6, 1.0, [5, 15], **kw)
    other = agent_trials(6, 4, 0.6, 1.0, [5, 15], chunk=2, **kw)
    np.testing.assert_array_equal(other.exact, ref.exact)
    ok = ref.localizable
    direct = trace_inverse(ref.base[ok] + ref.gain[ok])
    np.testing.assert_allclose(ref.exact[ok, 1], direct, rtol=1e-12)


def test_anchor_trials_exact_values_and_skips():
    t = anchor_trials(6, 2, 0.4, 1.0, [0, 30], torus=True, n_deployments=12, rng=14)
    P, Q, Qn = uniform_deployments(12, (6, 2, 30), 1.0, rng=14)
    for b in np.flatnonzero(t.localizable)[:3]:
        F = geometry_matrix(_graph(P[b], np.concatenate([Q[b], Qn[b]]), 0.4, 1.0))
        assert t.exact[b, 1] == pytest.approx(np.trace(np.linalg.inv(F)), rel=1e-10)
    assert np.all(np.isnan(t.exact[~t.localizable]))
    s = t.summary()
    assert s.n_used + s.n_skipped == 12 and s.n_used == int(t.localizable.sum())
    with pytest.raises(InvalidParameterError, match="localizable"):
        anchor_trials(4, 0, 0.2, 1.0, [5], n_deployments=3, rng=1).summary()
    with pytest.raises(InvalidParameterError, match="strictly increasing"):
        anchor_trials(4, 0, 0.2, 1.0, [5, 5], n_deployments=3, rng=1)


@pytest.mark.slow
def test_anchor_law_on_a_torus_within_its_jensen_allowance():
    """On a torus the anchor law is the mean-field term; the exact mean exceeds it by a
    relative 2/m + 7/m^2 at most (m = rho M~), up to 4 Monte Carlo standard errors."""
    B = 400 if FULL else 60
    t = anchor_trials(15, 5, 0.3, 1.0, [100, 1000], torus=True, n_deployments=B, rng=15)
    s = t.summary(rho_torus(0.3, 1.0))
    m = rho_torus(0.3, 1.0) * s.levels
    assert np.all(s.rel_gap <= 4 * s.rel_gap_se)  # law below the exact mean (Jensen)
    assert np.all(-s.rel_gap <= 2 / m + 7 / m**2 + 4 * s.rel_gap_se)


def test_fixed_base_network_for_the_any_placement_claim():
    """Appendix A: the anchor law holds for any initial placement (on a torus), so with one
    fixed base network the exact mean over new-anchor draws must be within the allowance."""
    rng = np.random.default_rng(16)
    base = (rng.uniform(0, 1, (10, 2)), rng.uniform(0, 1, (4, 2)))
    t = anchor_trials(10, 4, 0.45, 1.0, [300], torus=True, n_deployments=40, rng=17, base=base)
    np.testing.assert_array_equal(t.eigenvalues, np.broadcast_to(t.eigenvalues[0], (40, 20)))
    assert t.localizable.all() and t.params["fixed_base"]
    s = t.summary()
    m = t.rho() * 300
    assert -s.rel_gap[0] <= 2 / m + 7 / m**2 + 4 * s.rel_gap_se[0]
    # the new anchors are those of the random-base run with the same seed
    free = anchor_trials(10, 4, 0.45, 1.0, [0], torus=True, n_deployments=2, rng=17)
    assert not np.array_equal(free.eigenvalues[0], t.eigenvalues[0])
    with pytest.raises(InvalidParameterError, match="base agents must be 10 finite"):
        anchor_trials(
            10, 4, 0.45, 1.0, [5], n_deployments=2, rng=1, base=(np.zeros((3, 2)), base[1])
        )
    g = agent_trials(10, 4, 0.45, 1.0, [20], torus=True, n_deployments=3, rng=18, base=base)
    np.testing.assert_array_equal(g.base[0], g.base[2])


# ------------------------------------------------------------ studies through crlb.sweep

CASES = [
    {"n_agents": 6, "n_anchors": 3, "radius": 0.45, "size": 1.0, "torus": True},
    {"n_agents": 6, "n_anchors": 3, "radius": 0.45, "size": 1.0, "torus": False},
]


def _same(a, b):
    for name in ("exact", "eigenvalues", "localizable"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.parametrize("kind, levels", [("anchors", [0, 15]), ("agents", [4, 12])])
def test_law_study_identical_for_any_workers_and_chunk_size(kind, levels):
    kw = dict(n_deployments=10, seed=21, deployments_per_unit=3, quiet=True)  # 4 units a case
    ref = law_study(kind, CASES, levels, workers=1, **kw)
    for opts in ({"workers": 2}, {"workers": 2, "chunk_size": 1}, {"workers": 1, "chunk_size": 3}):
        other = law_study(kind, CASES, levels, **opts, **kw)
        for a, b in zip(ref, other):
            _same(a, b)
            if kind == "agents":
                np.testing.assert_array_equal(a.gain, b.gain)
                np.testing.assert_array_equal(a.agents, b.agents)


def test_law_study_units_are_the_batched_driver_on_unit_seeds():
    """Deployment d is deployment d mod b of anchor_trials on the seed of unit d // b (common
    random numbers: the seed does not depend on the case), as law_study documents."""
    levels, b = [0, 15], 3
    t = law_study("anchors", CASES[:1], levels, n_deployments=7, seed=5, deployments_per_unit=b,
                  workers=1)[0]  # fmt: skip
    assert t.params["deployments_per_unit"] == b and t.exact.shape == (7, 2)
    for r in range(3):  # units 0, 1, 2 hold deployments 0-2, 3-5, 6 (8 computed, 7 kept)
        rng = np.random.default_rng(unit_seed({"any": 0}, r, seed=5, common_random_numbers=True))
        unit = anchor_trials(6, 3, 0.45, 1.0, levels, torus=True, n_deployments=b, rng=rng)
        keep = slice(r * b, min(7, (r + 1) * b))
        np.testing.assert_array_equal(unit.exact[: keep.stop - keep.start], t.exact[keep])
    # the same through the task itself, as the sweep calls it
    params = {"field": "torus", "n_agents": 6, "n_anchors": 3, "radius": 0.45, "size": 1.0,
              "levels": "0,15", "deployments": b}  # fmt: skip
    out = anchor_law_task(
        params, np.random.default_rng(unit_seed(params, 0, seed=5, common_random_numbers=True))
    )
    np.testing.assert_array_equal(out["exact"], t.exact[:3])
    np.testing.assert_allclose(out["law"], t.law(t.rho())[:3], rtol=1e-15)


def test_law_study_common_random_numbers_across_cases_and_levels():
    """Every case sees the same agents (torus or square, finite or infinite radius: the
    latter runs as another sweep) and every level the same deployments."""
    cases = [*CASES, {"n_agents": 6, "n_anchors": 3, "radius": math.inf, "size": 1.0}]
    ts = law_study("agents", cases, [4, 12], n_deployments=6, seed=3, workers=1)
    for t in ts[1:]:
        np.testing.assert_array_equal(t.agents, ts[0].agents)
    # nested levels on the same deployments: more new agents never lose information
    ok = ts[0].localizable
    assert np.all(ts[0].exact[ok, 1] <= ts[0].exact[ok, 0] * (1 + 1e-12))
    assert ts[2].params["radius"] == math.inf and ts[2].rho() == 1.0


def test_law_study_default_batch_covers_the_deployments_in_equal_units():
    case = {"n_agents": 20, "n_anchors": 6, "radius": 0.3, "size": 1.0, "torus": True}
    (t,) = law_study("anchors", [case], [1000], n_deployments=1001, seed=1, workers=1)
    b = t.params["deployments_per_unit"]
    units = math.ceil(1001 / b)
    assert units >= 2 and units * b - 1001 < units  # equal units, little computed in vain
    assert t.exact.shape == (1001, 1) and t.params["seed"] == "1"


def test_law_study_resumes_from_a_store(tmp_path):
    kw = dict(n_deployments=6, seed=2, deployments_per_unit=2, workers=1)
    (first,) = law_study("agents", CASES[:1], [4], store=tmp_path / "s", **kw)
    study = (tmp_path / "s" / "study.json").read_text()
    assert LAW_TASK_VERSION in study and "agent_law_task" in study
    (again,) = law_study("agents", CASES[:1], [4], store=tmp_path / "s", **kw)
    _same(first, again)
    np.testing.assert_array_equal(first.base, again.base)
    # two sweeps (finite and infinite radius) keep their units in separate groups
    cases = [CASES[0], {"n_agents": 6, "n_anchors": 3, "radius": math.inf, "size": 1.0}]
    law_study("anchors", cases, [5], store=tmp_path / "g", **kw)
    assert sorted(p.name for p in (tmp_path / "g").iterdir()) == ["group0", "group1"]


def test_law_study_input_errors():
    with pytest.raises(InvalidParameterError, match="kind must be 'anchors' or 'agents'"):
        law_study("nodes", CASES, [5], workers=1)
    with pytest.raises(InvalidParameterError, match=r"cases\[0\] must be a dict with n_agents"):
        law_study("anchors", [{"n_agents": 5, "radius": 1.0, "size": 1.0, "M": 2}], [5])
    with pytest.raises(InvalidParameterError, match="non-empty list of dicts"):
        law_study("anchors", CASES[0], [5])
    with pytest.raises(InvalidParameterError, match="n_deployments must be >= 2"):
        law_study("anchors", CASES, [5], n_deployments=1)
    with pytest.raises(InvalidParameterError, match="strictly increasing"):
        law_study("agents", CASES, [5, 5])
    with pytest.raises(InvalidParameterError, match=r"radius must be > 0"):
        law_study("anchors", [{**CASES[0], "radius": 0.0}], [5])


def test_trial_results_compare_hash_and_stay_read_only():
    t = anchor_trials(8, 3, radius=0.6, size=1.0, n_new_anchors=[0, 5], n_deployments=6, rng=2)
    a = agent_trials(8, 3, radius=0.6, size=1.0, n_new_agents=[0, 5], n_deployments=6, rng=2)
    s = t.summary()
    for r in (t, a, s):
        assert r == r and hash(r) == hash(r)
    assert t != anchor_trials(8, 3, radius=0.6, size=1.0, n_new_anchors=[0, 5],
                              n_deployments=6, rng=2)  # fmt: skip
    for arr in (t.exact, a.gain, s.exact_mean):
        with pytest.raises(ValueError, match="read-only"):
            arr.flat[0] = 0.0


# ------------------------------------------------------- fields and the bounded-field laws


def test_square_and_torus_grid_points_are_unchanged_by_fields():
    """A Field.square / Field.torus case is the same sweep point as size/torus (same store)."""
    from crlb.scaling import Field, law_study
    from crlb.scaling._study import _case

    assert _case(0, {"n_agents": 5, "radius": 30.0, "field": Field.square(100.0)}) == _case(
        0, {"n_agents": 5, "radius": 30.0, "size": 100.0}
    )
    assert _case(0, {"n_agents": 5, "radius": 30.0, "field": Field.torus(100.0)}) == _case(
        0, {"n_agents": 5, "radius": 30.0, "size": 100.0, "torus": True}
    )
    kw = dict(n_deployments=6, seed=3, workers=1, quiet=True)
    a = law_study("anchors", [{"n_agents": 8, "n_anchors": 3, "radius": 40.0, "size": 100.0}],
                  [20], **kw)[0]  # fmt: skip
    case = {"n_agents": 8, "n_anchors": 3, "radius": 40.0, "field": Field.square(100.0)}
    b = law_study("anchors", [case], [20], bounded=True, **kw)[0]
    np.testing.assert_array_equal(a.exact, b.exact)  # the same deployments and exact traces
    assert b.bounded.shape == (6, 1) and b.jensen.shape == (6, 2)


def test_anchor_trials_in_a_polygon_and_the_bounded_law():
    from crlb.scaling import (
        Field,
        anchor_coverage,
        anchor_trials,
        bounded_anchor_law,
        geometry_matrices,
    )

    f = Field.polygon([(0, 0), (120, 0), (120, 60), (60, 60), (60, 120), (0, 120)])
    t = anchor_trials(10, 4, 40.0, f, [50, 500], n_deployments=12, rng=2, bounded=True)
    assert t.params["field"].startswith("polygon:") and t.field().kind == "polygon"
    s = t.summary(kind="bounded")
    assert np.all(s.rel_gap < 2 * s.rel_gap_se + 1e-12)  # Jensen: the law is below the mean
    # the same law recomputed from the deployments (same seed, same draws)
    P, Q, _ = uniform_deployments(12, (10, 4, 500), 1.0, rng=2, field=f)
    law = bounded_anchor_law(geometry_matrices(P, Q, 40.0), anchor_coverage(P, 40.0, f), [50, 500])
    np.testing.assert_allclose(t.bounded, law, rtol=1e-12)
    assert np.all(f.contains(P.reshape(-1, 2)))
    with pytest.raises(InvalidParameterError, match="torus"):
        anchor_trials(5, 3, 40.0, f, [5], torus=True, n_deployments=2)


def test_agent_trials_bounded_increment_is_the_mean_gain():
    from crlb.scaling import Field, agent_trials

    f = Field.torus(100.0)
    t = agent_trials(10, 4, 35.0, f, [400], n_deployments=6, rng=4, bounded=True)
    ok = t.localizable
    assert ok.any() and np.all(np.isnan(t.increment[~ok]))
    per = np.einsum("bii->b", t.gain[ok]) / 400
    law = np.einsum("bii->b", t.increment[ok])
    # the trace of the gain per new agent: a mean of 400 i.i.d. terms (loose: 6 deployments)
    assert abs(per.mean() / law.mean() - 1) < 0.05
    assert t.anchors.shape == (6, 4, 2)


def test_bounded_tasks_have_stable_names():
    from crlb.scaling import bounded_agent_task, bounded_anchor_task
    from crlb.sweep._task import task_name

    assert task_name(bounded_anchor_task) == "crlb.scaling:bounded_anchor_task"
    assert task_name(bounded_agent_task) == "crlb.scaling:bounded_agent_task"
