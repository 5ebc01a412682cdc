"""The design's search is bounded by what can be evaluated (issue 11, class 8: hangs).

The issue's examples (an anchor budget of 10**9 with a hard target, and with a
tiny radius) used to run for minutes or try to allocate 15 GB; here they must
answer at once with "infeasible within what can be evaluated", the reason, and
the largest M tried. The tests assert on the answers and on the M evaluated,
never on the clock; small budgets keep them to seconds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crlb.design import (
    DesignProblem,
    EvaluationBudget,
    _design,
    check_law,
    deployment_cost,
    design,
    exact_curve,
    exact_limit,
    law_curve,
)
from crlb.errors import InvalidParameterError

HARD = DesignProblem(n_agents=10, size=100.0, radius=40.0, target=0.01, max_anchors=10**9)
TINY_RADIUS = DesignProblem(n_agents=10, size=100.0, radius=0.5, target=1.0, max_anchors=10**9)
SMALL = DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8, alpha=(0.5, 0.9))


@pytest.fixture
def evaluated(monkeypatch):
    """Every M the exact route evaluates, in the order of its sweeps."""
    seen: list[int] = []
    real = _design._Exact.mse

    def mse(self, ms):
        seen.extend(sorted({int(m) for m in ms} - set(self.cache)))
        return real(self, ms)

    monkeypatch.setattr(_design._Exact, "mse", mse)
    return seen


def test_the_cost_model_in_numbers():
    # one deployment of 10 agents and 10**6 anchors: 10 * (10 + 10**6) pairs at 50 ns, and
    # (2N)^3 = 8000 at 0.3 ns; 32 bytes per anchor, 64 per pair in chunks of 2e6, 64 (2N)^2
    seconds, memory = deployment_cost(HARD, 10**6)
    assert seconds == pytest.approx(5e-8 * 10 * (10 + 10**6) + 3e-10 * 8000, rel=1e-12)
    assert memory == pytest.approx(32 * 10**6 + 64 * 2e6 + 64 * 400, rel=1e-12)
    # the default budget (20 s of one core per evaluated M): the example stops at
    # M = 199985 with 200 deployments, a few hundred MB per deployment, never 10**9
    top = exact_limit(HARD, 200, EvaluationBudget())
    assert top == 199985
    assert 200 * deployment_cost(HARD, top)[0] <= 20.0 < 200 * deployment_cost(HARD, top + 1)[0]
    assert deployment_cost(HARD, top)[1] < 2**30


def test_a_budget_of_a_billion_anchors_with_a_hard_target(evaluated):
    budget = EvaluationBudget(seconds=0.2)
    top = exact_limit(HARD, 35, budget)
    res = design(HARD, replicates=35, workers=1, budget=budget)
    assert not res.feasible and res.exact_anchors == (None,)
    assert evaluated == [top]  # one evaluation, at the largest M that fits
    assert res.settings["exact_max_anchors"] == top < HARD.max_anchors
    assert res.settings["exact_evaluated"] == 1 and res.settings["exact_search_complete"]
    assert "Infeasible within what can be evaluated" in res.reason
    assert f"searched M up to {top}" in res.reason and f"M = {top + 1} needs" in res.reason
    assert "max_anchors = 1000000000" in res.reason
    assert "infeasible within what can be evaluated" in res.to_text().splitlines()[0]
    assert res.law_anchors[0] > top  # the law (cheap at any M) still answers


def test_a_tiny_radius_allocates_nothing_in_proportion_to_the_budget(evaluated):
    budget = EvaluationBudget(seconds=0.2, total_seconds=1.0)
    res = design(TINY_RADIUS, replicates=35, workers=1, budget=budget)
    top = res.settings["exact_max_anchors"]
    assert evaluated and max(evaluated) <= top == exact_limit(TINY_RADIUS, 35, budget)
    assert deployment_cost(TINY_RADIUS, top)[1] <= budget.memory
    assert res.settings["exact_estimated_seconds"] <= budget.total_seconds + budget.seconds
    assert not res.feasible and "Infeasible within what can be evaluated" in res.reason
    assert "the radius is too small" in res.reason


def test_the_total_budget_stops_the_search_with_valid_answers(evaluated):
    full = design(SMALL, replicates=35, workers=1)
    n_full = len(evaluated)
    evaluated.clear()
    cut = design(SMALL, replicates=35, workers=1, budget=EvaluationBudget(total_seconds=6e-3))
    assert cut.settings["exact_search_complete"] is False and full.settings["exact_search_complete"]
    assert 0 < len(evaluated) < n_full
    assert cut.settings["exact_estimated_seconds"] <= 6e-3  # stopped before passing it
    for i, (m, m_full) in enumerate(zip(cut.exact_anchors, full.exact_anchors)):
        assert m is not None and m >= m_full  # a valid answer, perhaps not the smallest
        assert cut.statistic("exact", i, m)["upper"] <= SMALL.target
        assert f"alpha = {cut.alpha[i]:g}: M = {m}" in cut.reason
    assert "stopped at its total budget" in cut.reason


def test_nothing_evaluable_is_an_answer_not_an_error(evaluated):
    res = design(SMALL, replicates=35, workers=1, budget=EvaluationBudget(seconds=5e-5))
    assert evaluated == [] and res.exact is not None and res.exact.m.size == 0
    assert not res.feasible and "cannot evaluate even M = 1" in res.reason
    assert "no M fits" in res.to_text().splitlines()[0]


def test_values_beyond_the_budget_are_refused_before_any_work(evaluated):
    with pytest.raises(InvalidParameterError, match=r"extra_m: M = 100000000 cannot be") as ei:
        design(HARD, replicates=35, extra_m=[10**8], budget=EvaluationBudget(seconds=0.2))
    assert ei.value.param == "extra_m"
    with pytest.raises(InvalidParameterError, match=r"m: M = 100000000 cannot be evaluated"):
        exact_curve(HARD, [10, 10**8], replicates=35)
    assert evaluated == []


def test_a_law_too_large_for_the_budget_is_refused_naming_n_agents(monkeypatch):
    def no_eigh(*args, **kw):  # nothing dense may be allocated before the refusal
        raise AssertionError("the law started")

    monkeypatch.setattr(np.linalg, "eigh", no_eigh)
    big = DesignProblem(n_agents=100_000, size=1e4, radius=50.0, target=1.0)
    for call in (lambda: design(big, method="law"), lambda: law_curve(big, [10])):
        with pytest.raises(InvalidParameterError, match=r"n_agents = 100000: .*beyond") as ei:
            call()
        assert ei.value.param == "n_agents"
    check_law(big, 1, EvaluationBudget(seconds=1e8, memory=1e13))  # a big enough budget


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"seconds": 0.0}, "budget seconds must be a positive"),
        ({"total_seconds": -1.0}, "budget total_seconds must be a positive"),
        ({"memory": math.inf}, "budget memory must be a positive finite"),
        ({"seconds": "10"}, "budget seconds must be"),
    ],
)
def test_bad_budgets(kw, match):
    with pytest.raises(InvalidParameterError, match=match):
        EvaluationBudget(**kw)
    with pytest.raises(InvalidParameterError, match=r"budget must be a crlb\.design"):
        design(SMALL, method="law", budget=20.0)
