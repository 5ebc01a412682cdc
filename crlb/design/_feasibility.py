"""Why a design is feasible or not, in words, from the answers per alpha.

:func:`feasibility` turns the searches' answers into the result's
``feasible``, ``reason``, ``per_alpha_feasible`` and ``alpha_min``; when the
exact route's search stopped below ``max_anchors`` because larger M cannot be
evaluated within the budget (:mod:`crlb.design._budget`), the reason says
so, with the largest M tried and the estimated cost of the next one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from crlb.information import los_nlos_information

from ._budget import EvaluationBudget, evaluation_cost
from ._curves import _Rows
from ._problem import DesignProblem

__all__ = ["ExactSearch", "bracket", "feasibility"]


def bracket(rows: _Rows, target: float, level: str) -> tuple[int | None, int | None]:
    """From the M evaluated so far: the largest M known to miss the target below the smallest
    M known to meet it, and that smallest M (None where there is none).

    The statistic falls with M (common random numbers), so the smallest M meeting the target
    lies in ``bad + 1 .. good``.
    """
    good = min((m for m, r in rows.rows.items() if r[level] <= target), default=None)
    below = [m for m, r in rows.rows.items() if r[level] > target and (good is None or m < good)]
    return max(below, default=None), good


@dataclass(frozen=True)
class ExactSearch:
    """How far the exact route could search: M in ``[lo, top]`` (none if ``top < lo``), and
    what it spent (estimated seconds of one core; ``cut``: stopped at ``total_seconds``)."""

    lo: int
    top: int
    replicates: int
    budget: EvaluationBudget
    spent: float = 0.0
    cut: bool = False

    def limited(self, problem: DesignProblem) -> bool:
        """Whether the budget, not ``max_anchors``, ended the search."""
        return self.top < problem.max_anchors

    def sentence(self, problem: DesignProblem) -> str:
        """What could not be evaluated, and how to search further."""
        nxt = max(self.top + 1, self.lo)
        cost = evaluation_cost(problem, self.replicates, nxt)
        how = (
            "raise the budget (design(..., budget=EvaluationBudget(seconds=...)), "
            "crlb design --budget-seconds) or use fewer replicates to search further."
        )
        if self.top < self.lo:
            return (
                f"Infeasible within what can be evaluated: the exact route cannot evaluate even "
                f"M = {self.lo} within its budget ({self.budget.describe()}): M = {nxt} needs "
                f"{cost}; {how}"
            )
        return (
            f"Infeasible within what can be evaluated: the exact route searched M up to "
            f"{self.top}, the largest M whose evaluation fits its budget "
            f"({self.budget.describe()}; M = {nxt} needs {cost}), not up to max_anchors = "
            f"{problem.max_anchors}; {how}"
        )


def feasibility(
    p: DesignProblem,
    gs: NDArray[np.float64],
    answer: Sequence[int | None],
    law_rows: _Rows,
    exact_rows: _Rows | None,
    search: ExactSearch | None,
) -> tuple[bool, str, tuple[bool, ...], float | None]:
    """``(feasible, reason, per_alpha_feasible, alpha_min)`` from the answers per alpha.

    ``search`` is None when only the law ran (it searches up to ``max_anchors``).
    """
    run_exact = exact_rows is not None
    top = search.top if search is not None else p.max_anchors
    per_ok = tuple(m is not None for m in answer)
    top_row = (exact_rows if run_exact else law_rows).rows.get(top)
    explain = [
        i for i, ok in enumerate(per_ok) if not ok and (not run_exact or top_row is not None)
    ]
    # the law at the top M only where a sentence needs it (one more M on every base deployment)
    law_top = law_rows(max(top, 0)) if explain else None
    reasons = [
        _why_not(p, p.alphas[i], gs[i], law_top, top_row if run_exact else None, top)
        for i in explain
    ]
    level = "upper" if run_exact else "value"
    alpha_min = None
    if top_row is not None and math.isfinite(top_row[level]):
        alpha_min = _alpha_min(p, (top_row[level] / p.target) ** 2)
    feasible = all(per_ok)
    reason = " ".join(reasons)
    if feasible:
        reason = "The target is met within the budget at every alpha."
    elif alpha_min is not None:
        reason += f" With {top} anchors the target needs alpha >= {alpha_min:.3g}."
    elif top_row is not None:
        reason += f" No alpha in [0, 1] meets the target with {top} anchors."
    if search is not None and search.cut:
        reason += " " + _cut_sentence(p, gs, exact_rows, search, feasible)
    reached = top_row is not None or (search is not None and search.top < search.lo)
    if search is not None and search.limited(p) and not feasible and reached:
        reason += " " + search.sentence(p)
    return feasible, reason.strip(), per_ok, alpha_min


def _cut_sentence(p: DesignProblem, gs, rows: _Rows, search: ExactSearch, feasible: bool) -> str:
    """The search stopped at the total budget: what is known about the smallest M."""
    where = []
    for a, g in zip(p.alphas, gs):
        bad, good = bracket(rows, p.target * math.sqrt(g), "upper")
        low = search.lo if bad is None else bad + 1
        if good is None:
            where.append(f"alpha = {a:g}: no evaluated M meets it")
        elif low == good:
            where.append(f"alpha = {a:g}: M = {good} is the smallest")
        else:
            where.append(f"alpha = {a:g}: M = {good} meets it, the smallest M is in {low}..{good}")
    head = "The exact search" if feasible else "Infeasible within what can be evaluated: the search"
    return (
        f"{head} stopped at its total budget ({search.budget.total_seconds:g} s of one "
        f"core; {len(rows.rows)} M evaluated, an estimated {search.spent:.3g} s): "
        + "; ".join(where)
        + ". Raise total_seconds (crlb design --budget-total) to narrow it."
    )


def _alpha_min(problem: DesignProblem, needed_g: float) -> float | None:
    """Smallest alpha in [0, 1] with g(alpha) >= needed_g (None if no alpha reaches it)."""
    from scipy.optimize import brentq

    grid = np.linspace(0.0, 1.0, 401)
    gv = np.atleast_1d(los_nlos_information(grid, problem.los, problem.nlos))
    ok = gv >= needed_g
    if not ok.any():
        return None
    j = int(np.argmax(ok))
    if j == 0:
        return 0.0

    def f(a: float) -> float:
        return float(los_nlos_information(a, problem.los, problem.nlos)) - needed_g

    return float(brentq(f, grid[j - 1], grid[j], xtol=1e-12))


def _why_not(p: DesignProblem, alpha: float, g: float, law_row: dict, exact_row, M: int) -> str:
    """A sentence saying why alpha cannot meet the target with up to M anchors."""
    s = 1.0 / math.sqrt(g)
    name = p.describe_statistic()
    if exact_row is None:
        return (
            f"alpha = {alpha:g}: even {M} anchors give a law {name} of "
            f"{law_row['value'] * s:.3g} m > {p.target:g} m."
        )
    if exact_row["finite_lower"] < p.reliability:
        rho, _ = p.rho_value()
        neighbours = rho * (p.n_agents - 1 + M + len(p.anchors or ()))
        return (
            f"alpha = {alpha:g}: even with {M} anchors the {name} is finite (enough agents "
            f"localizable) in only {100 * exact_row['finite']:.1f}% of deployments (each agent "
            f"has on average {neighbours:.2g} nodes within R = {p.radius:g} m): the radius is "
            "too small, or the budget too low, for the agents to link."
        )
    if exact_row["value"] * s <= p.target:
        return (
            f"alpha = {alpha:g}: at M = {M} the {name} is {exact_row['value'] * s:.3g} m "
            f"[{exact_row['lower'] * s:.3g}, {exact_row['upper'] * s:.3g}]: the target is inside "
            "the confidence interval, so more replicates may decide."
        )
    return (
        f"alpha = {alpha:g}: even {M} anchors give an exact {name} of "
        f"{exact_row['value'] * s:.3g} m > {p.target:g} m (law: {law_row['value'] * s:.3g} m)."
    )
