r"""The design question: how many anchors, and what LOS fraction, for a target accuracy?

A planner describes a deployment (:class:`DesignProblem`: N agents uniform
in an ``L x L`` square, radius R, the LOS/NLOS noise, the LOS fraction
``alpha``) and a target RMSE; :func:`design` answers with the smallest
number of randomly placed anchors ``M`` that meets it, computed two ways:

1. **the anchor scaling law**: new anchors add on average ``M D`` to the
   agents' own ``F_G`` (``D = blockdiag(Phi_k)`` for the law that holds in
   the field, ``(rho / 2) I`` for Theorem 2), so the bound is read off the
   blocks of ``(F_G + M D)^{-1}`` (fast: the pencil or selected inversion,
   :mod:`crlb.design._lawroute`; a secant search over M);
2. **exact bounds on random deployments**: a Monte Carlo over deployments
   through :func:`crlb.sweep.run_sweep`; the answer is the smallest M whose
   *upper* confidence limit meets the target.

Both use the separation principle (Theorem 1): for a given geometry every
bound is ``1/sqrt(g(alpha))`` times its value at ``g = 1``, so one Monte
Carlo over deployments serves every ``alpha`` (and every target and noise
model), and the feasible region over ``(alpha, M)`` costs no more than one
answer.

>>> from crlb.design import DesignProblem, design
>>> prob = DesignProblem(n_agents=12, size=100.0, radius=45.0, target=0.6, alpha=0.6)
>>> res = design(prob, replicates=40, seed=1, workers=1)
>>> res.feasible, res.law_anchors[0] <= res.exact_anchors[0]
(True, True)
>>> print(res.to_text().splitlines()[0])  # doctest: +ELLIPSIS
Answer (alpha = 0.6): M = ... anchors: in 90% of deployments the network RMSE bound ...


What must meet the target (a statistic of each deployment's agents, met in a
fraction ``reliability`` of random deployments) and its intervals are in
:func:`deployment_statistic` and :func:`summarize_bounds`; the searches over M
in :func:`search_many`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError
from crlb.sweep import task as sweep_task

from ._budget import EvaluationBudget, check_law, deployment_cost, evaluation_cost, exact_limit
from ._curves import DesignCurve, _Rows
from ._feasibility import ExactSearch, bracket, feasibility
from ._lawroute import LawRoute, pencil_bytes, sparse_geometry
from ._problem import DesignProblem, parse_statistic
from ._result import DesignResult
from ._search import search_many, smallest_below
from ._statistics import _check_replicates

__all__ = ["design", "design_task", "exact_curve", "law_curve"]

_TASK_VERSION = "design/1"


# ---------------------------------------------------------------------------
# The Monte Carlo task (run through crlb.sweep)
# ---------------------------------------------------------------------------


def _task_points(problem: DesignProblem) -> dict[str, Any]:
    """The grid parameters shared by every M (numbers, bools and JSON strings)."""
    return {
        "n_agents": problem.n_agents,
        "size": problem.size,
        "radius": problem.radius,
        "torus": problem.torus,
        "anchor_positions": json.dumps(problem.anchors) if problem.anchors else "",
        "agent_positions": json.dumps(problem.agent_positions) if problem.agent_positions else "",
    }


def _draw_agents(params: dict, rng: np.random.Generator) -> NDArray[np.float64]:
    if params["agent_positions"]:
        return np.asarray(json.loads(params["agent_positions"]), dtype=float)
    return rng.uniform(0.0, params["size"], size=(params["n_agents"], 2))


def _existing(params: dict) -> NDArray[np.float64]:
    raw = json.loads(params["anchor_positions"]) if params["anchor_positions"] else []
    return np.asarray(raw, dtype=float).reshape(-1, 2)


def _base_geometry(params: dict, agents: NDArray[np.float64], new: NDArray[np.float64]):
    """Dense F_G of one deployment (:func:`crlb.scaling.geometry_matrices`)."""
    from crlb.scaling import geometry_matrices

    B = np.vstack([_existing(params), new.reshape(-1, 2)])
    torus = params["size"] if params["torus"] else None
    return geometry_matrices(agents[None], B[None], params["radius"], torus=torus)[0]


@sweep_task("crlb.design:design_task")
def design_task(params: dict, rng: np.random.Generator) -> dict[str, NDArray[np.float64]]:
    """One random deployment: the per-agent MSE bound at g = 1 [m^2 * (1/m^2) = 1].

    Parameters
    ----------
    params : dict
        ``n_agents``, ``n_anchors`` (new, uniform), ``size`` [m], ``radius``
        [m], ``torus`` (bool), ``anchor_positions`` and ``agent_positions``
        (JSON lists of [x, y] or ``""``).
    rng : numpy.random.Generator
        Draws the agents (unless given) and then the new anchors, in this
        order: with the sweep's common random numbers the anchors of a
        deployment at ``M`` are the first ``M`` of those at ``M + 1``.

    Returns
    -------
    dict
        ``mse``: ``tr [F_G^{-1}]_kk`` for each agent (``inf`` where not
        localizable); divide by ``g`` for the bound in m^2.

    Raises
    ------
    KeyError
        A parameter is missing (the sweep passes every one of
        ``design_task.sweep_parameters``).

    Examples
    --------
    >>> params = {"n_agents": 3, "n_anchors": 4, "size": 10.0, "radius": 20.0,
    ...           "torus": False, "anchor_positions": "", "agent_positions": ""}
    >>> design_task(params, np.random.default_rng(0))["mse"].shape
    (3,)
    """
    from crlb.bounds import position_bounds

    agents = _draw_agents(params, rng)
    new = rng.uniform(0.0, params["size"], size=(int(params["n_anchors"]), 2))
    b = position_bounds(_base_geometry(params, agents, new), allow_singular=True)
    return {"mse": np.trace(b.covariance, axis1=1, axis2=2)}


design_task.sweep_parameters = (  # type: ignore[attr-defined]
    "n_agents",
    "n_anchors",
    "size",
    "radius",
    "torus",
    "anchor_positions",
    "agent_positions",
)


# ---------------------------------------------------------------------------
# The two routes: the law on base deployments, exact bounds on random ones
# ---------------------------------------------------------------------------


class _Law:
    """A scaling law on base agent deployments: per-agent MSE at any M, exact and cheap.

    ``paper=True``: Theorem 2, ``F_G + (rho M / 2) I``. Default: the law that
    holds in the field (:func:`crlb.scaling.bounded_anchor_law`), ``F_G + M D``
    with ``D`` the agents' own expected information per anchor
    (:func:`crlb.scaling.anchor_coverage`: fewer anchors, from fewer
    directions, near the boundary), each agent's MSE raised by its
    second-order Jensen term (:meth:`correction`): the exact bound is random
    with the anchors, and its mean is above the bound of the mean information.
    Each base deployment's blocks of ``(F_G + M D)^{-1}`` come from a
    :class:`~crlb.design._lawroute.LawRoute` (the pencil for small N, selected
    inversion of the sparse ``F_G + M D`` for large N); every M is computed once.
    ``like``: a law on the same problem, n_base and seed, whose base deployments' ``F_G``
    and graph components are reused.
    """

    def __init__(
        self,
        problem: DesignProblem,
        n_base: int,
        seed: int,
        budget: EvaluationBudget | None = None,
        *,
        paper: bool = False,
        like: _Law | None = None,
    ) -> None:
        from crlb.scaling import Field, anchor_coverage, coverage_moments, jensen_terms
        from crlb.sweep import unit_seed

        n_base = 1 if problem.agent_positions else n_base
        check_law(problem, n_base, _budget(budget))  # before any matrix is allocated
        self.statistic, self.reliability = problem.statistic, problem.reliability
        self.rho, self.rho_how = problem.rho_value()
        self.paper = paper
        params = {**_task_points(problem), "n_anchors": 0}
        field = Field.torus(problem.size) if problem.torus else Field.square(problem.size)
        # the dense pencil only where n_base of them fit the memory budget
        dense_ok = n_base * pencil_bytes(problem.n_agents) <= _budget(budget).memory
        self.F, self.routes, self.jensen = [], [], []
        self.cache: dict[int, NDArray[np.float64]] = {}
        for r in range(n_base):
            # the agents of Monte Carlo replicate r (common random numbers)
            rng = np.random.default_rng(unit_seed(params, r, seed=seed, common_random_numbers=True))
            agents = _draw_agents(params, rng)
            if like is not None:  # the same base deployments: their F_G and components
                F, comps = like.F[r], like.routes[r].components
            else:
                F, comps = _sparse_base_geometry(params, agents), None
            self.F.append(F)
            if paper:
                self.routes.append(
                    LawRoute(F, 0.5 * self.rho, pencil=dense_ok, share=n_base, components=comps)
                )
                continue
            mom = coverage_moments(agents, problem.radius, field)  # computed once for both
            D = anchor_coverage(agents, problem.radius, field, moments=mom)
            self.routes.append(LawRoute(F, D, pencil=dense_ok, share=n_base, components=comps))
            q, tr_inv = jensen_terms(agents, problem.radius, field, moments=mom)
            d = F.diagonal()
            N = agents.shape[0]
            # J_k, tr Phi_k, tr F_G,kk (agent k's own information before the anchors)
            self.jensen.append((q / tr_inv, np.trace(D, axis1=1, axis2=2), d[:N] + d[N:]))
        self.n_base = n_base

    def correction(self, m: int) -> NDArray[np.float64]:
        """(n_base, N) each agent's relative second-order Jensen term at m new anchors.

        ``w^2 (a + (7/4) a^2)`` with ``a = J_k / m`` (:func:`crlb.scaling.anchor_law_allowance`
        for one agent) and ``w = m tr Phi_k / (tr F_G,kk + m tr Phi_k)``, the anchors' share
        of the agent's information (a scalar ``E[1/(f + X)]`` has the relative excess
        ``var X / (f + E X)^2 = (var X / (E X)^2) w^2``). Zero for Theorem 2 and at m = 0.
        """
        if self.paper or m == 0:
            return np.zeros((self.n_base, self.F[0].shape[0] // 2))
        out = []
        for J, tr_phi, tr_f in self.jensen:
            w = m * tr_phi / (tr_f + m * tr_phi)
            a = J / m
            out.append(w * w * (a + 1.75 * a * a))
        return np.stack(out)

    def mse(self, m: int) -> NDArray[np.float64]:
        """(n_base, N) per-agent MSE at g = 1 with m new anchors (computed once per m)."""
        m = int(m)
        if m not in self.cache:
            self.cache[m] = self._mse(m)
        return self.cache[m]

    def _mse(self, m: int) -> NDArray[np.float64]:
        if m == 0:  # no new anchors: the exact bound of the base network
            return np.stack([_base_bound(F) for F in self.F])
        law = np.stack([route.mse(m) for route in self.routes])
        return law if self.paper else law * (1.0 + self.correction(m))

    def start(self, target: float, lo: int, hi: int) -> int:
        """A first guess of the law's answer for ``target`` (g = 1 units): the M at which the
        anchors alone, ``(M D_k)^{-1}``, would meet it (the agents' own links only help)."""
        from ._statistics import deployment_statistic

        alone = np.stack([route.alone for route in self.routes])  # tr D_k^{-1} (M = 1)
        s = deployment_statistic(alone, self.statistic)
        value = float(np.quantile(s, self.reliability))
        if not np.isfinite(value) or value <= 0:
            return max(lo, 1)
        return int(min(max(math.ceil((value / target) ** 2), lo, 1), hi))

    def per_m_cost(self) -> float:
        """Estimated seconds of one core of one more M on every base deployment."""
        return float(sum(route.next_cost() for route in self.routes))

    def trace(self, m: ArrayLike) -> NDArray[np.float64]:
        """(n_base, len(m)) the law's trace at g = 1 (valid for m > 0)."""
        ms = np.atleast_1d(np.asarray(m, dtype=int))
        return np.stack([self.mse(int(k)).sum(axis=1) for k in ms], axis=1)


def _sparse_base_geometry(params: dict, agents: NDArray[np.float64]):
    """Sparse F_G of the agents and the existing anchors (:func:`sparse_geometry`)."""
    torus = params["size"] if params["torus"] else None
    return sparse_geometry(agents, _existing(params), params["radius"], torus)


def _base_bound(F) -> NDArray[np.float64]:
    """Per-agent ``tr [F^{-1}]_kk`` of a sparse F_G, inf where not identifiable."""
    from crlb.linalg import inverse_diagonal_blocks

    N = F.shape[0] // 2
    cov, ok = inverse_diagonal_blocks(F, np.stack([np.arange(N), np.arange(N) + N], axis=1))
    return np.where(ok, cov[:, 0, 0] + cov[:, 1, 1], np.inf)


class _Exact:
    """Exact per-agent bounds on random deployments at each M, cached, via crlb.sweep.

    :meth:`prefetch` keeps the estimated cost of every M evaluated
    (:func:`crlb.design.deployment_cost`) within the budget's ``total_seconds``.
    """

    def __init__(
        self,
        problem: DesignProblem,
        replicates: int,
        seed: int,
        sweep_kw: dict,
        budget: EvaluationBudget | None = None,
    ) -> None:
        self.problem, self.replicates, self.seed, self.kw = problem, replicates, seed, sweep_kw
        self.budget = _budget(budget)
        self.cache: dict[int, NDArray[np.float64]] = {}
        self.spent = 0.0  # estimated seconds of one core of every M evaluated
        self.exhausted = False  # a round was refused: it would have passed total_seconds

    def cost(self, ms: Sequence[int]) -> float:
        """Estimated seconds of one core to evaluate the M of ``ms`` not evaluated yet."""
        new = {int(m) for m in ms} - set(self.cache)
        return sum(self.replicates * deployment_cost(self.problem, m)[0] for m in new)

    def prefetch(self, ms: Sequence[int]) -> bool:
        """Evaluate ``ms`` in one sweep unless that takes the search past its total budget
        (the first round always runs); whether it ran."""
        cost = self.cost(ms)
        if self.spent > 0 and self.spent + cost > self.budget.total_seconds:
            self.exhausted = True
            return False
        self.mse(ms)
        return True

    def mse(self, ms: Sequence[int]) -> dict[int, NDArray[np.float64]]:
        from crlb.sweep import run_sweep

        todo = sorted({int(m) for m in ms} - set(self.cache))
        if todo:
            self.spent += self.cost(todo)
            base = _task_points(self.problem)
            ds = run_sweep(
                design_task,
                [{**base, "n_anchors": m} for m in todo],
                replicates=self.replicates,
                seed=self.seed,
                dims={"mse": ("agent",)},
                common_random_numbers=True,
                version=_TASK_VERSION,
                **self.kw,
            )
            vals = ds["mse"].values  # (point, replicate, agent)
            for i, m in enumerate(todo):
                self.cache[m] = vals[i]
        return {int(m): self.cache[int(m)] for m in ms}


def law_curve(
    problem: DesignProblem,
    m: ArrayLike,
    *,
    n_base: int = 16,
    seed: int = 0,
    budget: EvaluationBudget | None = None,
) -> DesignCurve:
    """The scaling law's design statistic at g = 1 for each M in ``m``.

    The base agent deployments are those of Monte Carlo replicates
    ``0..n_base-1`` of :func:`exact_curve` with the same seed (one when the
    agent positions are given).

    Parameters
    ----------
    problem : DesignProblem
    m : array_like of int
        Numbers of new anchors.
    n_base : int
        Base agent deployments.
    seed : int
        Root seed (the same deployments as :func:`exact_curve`'s).
    budget : EvaluationBudget, optional
        What the law on the base deployments may cost (default
        :class:`EvaluationBudget`).

    Returns
    -------
    DesignCurve
        Divide by ``sqrt(g)`` for metres at the problem's noise.

    Raises
    ------
    InvalidParameterError
        ``n_base`` below 1, or a problem too large for ``budget``
        (:func:`crlb.design.check_law`).

    Examples
    --------
    >>> p = DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8)
    >>> c = law_curve(p, [1, 10, 100], n_base=4)
    >>> c.m.tolist(), bool((c.value[1:] <= c.value[:-1]).all())  # falls with M
    ([1, 10, 100], True)
    """
    law = _Law(problem, integer("n_base", n_base, minimum=1), seed, _budget(budget))
    rows = _Rows(problem, law.mse)
    for k in np.atleast_1d(m):
        rows(int(k))
    return rows.curve("law")


def exact_curve(
    problem: DesignProblem,
    m: ArrayLike,
    *,
    replicates: int = 200,
    seed: int = 0,
    budget: EvaluationBudget | None = None,
    **sweep_kw: Any,
) -> DesignCurve:
    """Exact design statistic at g = 1 for each M in ``m``, from random deployments.

    Parameters
    ----------
    problem : DesignProblem
    m : array_like of int
        Numbers of new anchors.
    replicates : int
        Random deployments per M (common random numbers: deployment ``r`` at
        M + 1 is deployment ``r`` at M plus one anchor).
    seed : int
        Root seed.
    budget : EvaluationBudget, optional
        What one evaluated M may cost (default :class:`EvaluationBudget`).
    **sweep_kw
        Passed to :func:`crlb.sweep.run_sweep` (``workers``, ``store``,
        ``scheduler``, ``quiet`` (default True), ...).

    Returns
    -------
    DesignCurve

    Raises
    ------
    InvalidParameterError
        Too few replicates to certify the problem's reliability
        (:func:`min_replicates`), or an M whose evaluation does not fit
        ``budget`` (checked before any is evaluated).

    Examples
    --------
    >>> p = DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8)
    >>> c = exact_curve(p, [4, 8], replicates=35, workers=1)
    >>> c.n_deployments, bool(c.upper[1] <= c.upper[0])
    (35, True)
    """
    sweep_kw.setdefault("quiet", True)
    n_rep, budget = _check_replicates(problem, replicates), _budget(budget)
    ms = [integer("m", k, minimum=0) for k in np.atleast_1d(m).tolist()]
    _check_evaluable("m", ms, exact_limit(problem, n_rep, budget), problem, n_rep, budget)
    ex = _Exact(problem, n_rep, seed, sweep_kw)
    mse = ex.mse(ms)
    rows = _Rows(problem, mse.__getitem__)
    for k in ms:
        rows(k)
    return rows.curve("exact")


# ---------------------------------------------------------------------------
# The answer
# ---------------------------------------------------------------------------


def design(
    problem: DesignProblem,
    *,
    method: str = "both",
    replicates: int = 200,
    n_base: int = 16,
    seed: int = 0,
    extra_m: Sequence[int] = (),
    budget: EvaluationBudget | None = None,
    plot_grid: bool = False,
    **sweep_kw: Any,
) -> DesignResult:
    """Answer the design question: the smallest number of new anchors meeting the target.

    Parameters
    ----------
    problem : DesignProblem
    method : {"both", "law"}
        ``"law"`` skips the Monte Carlo (fast).
    replicates : int
        Random deployments per evaluated M; at least :func:`min_replicates`
        (35 for reliability 0.9 at 95% confidence).
    n_base : int
        Agent deployments on which the law is evaluated (the first
        ``n_base`` Monte Carlo deployments; one when agent positions are given).
    seed : int
        Root seed of the sweep and of the law's base deployments.
    extra_m : sequence of int
        More M values to evaluate exactly (for curves and contour plots).
    budget : EvaluationBudget, optional
        What one evaluated M may cost by the cost model of
        :mod:`crlb.design._budget` (default: 20 s of one core for the
        ``replicates`` deployments, 1 GiB per deployment). The exact search
        stops at the largest M that fits; the law searches up to
        ``max_anchors``.
    plot_grid : bool
        Evaluate the laws on a plot grid of M up to twice the largest answer
        even where each M is a selected inversion (large N: at least 8 M per
        law, about 0.1 s each at N = 1000). Without it such a law's curve holds
        the M its search evaluated (the pencil's curves, cheap, always get
        the full grid of about 120 M).
    **sweep_kw
        Passed to :func:`crlb.sweep.run_sweep`: ``workers``, ``store``,
        ``scheduler``, ``chunk_size``, ``quiet`` (default True).

    Returns
    -------
    DesignResult
        Infeasibility is an answer (``feasible=False`` and a ``reason``), not
        an exception; also "infeasible within what can be evaluated" when the
        target is not met up to the largest M the budget allows
        (``settings["exact_max_anchors"]``, below ``max_anchors``).

    Raises
    ------
    InvalidParameterError
        Bad arguments, too few replicates to certify the reliability, an
        ``extra_m`` beyond what the budget can evaluate, or a problem whose
        law alone does not fit the budget (:func:`check_law`).

    Notes
    -----
    Law: for each base deployment the law gives agent k the MSE
    ``tr [(F_G + M D)^{-1}]_kk / g`` (times its Jensen term), with Theorem 2's
    ``D = (rho / 2) I`` beside it for comparison; the blocks come from the
    pencil (small N) or from selected inversion of the sparse ``F_G + M D``
    (large N), :mod:`crlb.design._lawroute`. The design statistic over the
    base deployments falls with M and is searched by secants in
    ``log M``-``log value`` (:func:`crlb.design._search.smallest_below`: the
    M bisection would find, in about 6 evaluations).

    Exact: per-agent bounds of ``replicates`` random deployments per M
    (:func:`design_task` through :func:`crlb.sweep.run_sweep` with common
    random numbers, so deployment ``r`` at M + 1 is deployment ``r`` at M plus
    one anchor). Every deployment's statistic is then non-increasing in M, so
    the count of deployments meeting the target, and with it the point
    estimate and both Wilson limits, are monotone in M: the galloping search
    from the law's answer followed by bisection finds the exact smallest M
    for each; the searches of every alpha and level run in lockstep
    (:func:`search_many`), one sweep per round. The search covers M up to
    the smaller of ``max_anchors`` and the largest M whose evaluation fits
    ``budget`` (:func:`crlb.design._budget.exact_limit`, a formula of the
    problem's size computed before anything runs): nothing is allocated in
    proportion to ``max_anchors``. Every ``alpha`` reuses the
    same bounds (separation principle: the target at ``alpha`` is
    ``target * sqrt(g(alpha))`` at g = 1).

    Examples
    --------
    >>> p = DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8, alpha=(0.5, 0.9))
    >>> res = design(p, replicates=35, seed=0, workers=1)
    >>> res.feasible, res.exact_anchors[0] >= res.exact_anchors[1]  # more LOS: fewer anchors
    (True, True)
    >>> design(p, method="exact")
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: method must be 'both' or 'law', got 'exact'
    """
    run_exact = _run_exact(method)
    seed = integer("seed", seed, minimum=0)
    n_base = integer("n_base", n_base, minimum=1)
    budget = _budget(budget)
    p = problem
    if run_exact:
        replicates = _check_replicates(p, replicates)
    extra = [integer("extra_m", m, minimum=0) for m in extra_m]
    sweep_kw.setdefault("quiet", True)
    gs = p.g()
    targets = p.target * np.sqrt(gs)  # the target at g = 1, per alpha
    lo_m = 0 if p.anchors else 1
    search = None
    if run_exact:  # checked before any work: the largest M the exact route may evaluate
        search = ExactSearch(lo_m, exact_limit(p, replicates, budget), replicates, budget)
        _check_evaluable("extra_m", extra, search.top, p, replicates, budget)

    law = _Law(p, n_base, seed, budget)
    law_rows = _Rows(p, law.mse)
    law_ans = _law_answers(law, law_rows, targets, lo_m, p.max_anchors)
    paper = _Law(p, n_base, seed, budget, paper=True, like=law)  # Theorem 2, for comparison
    paper_rows = _Rows(p, paper.mse)
    paper_ans = _law_answers(paper, paper_rows, targets, lo_m, p.max_anchors)
    notes = tuple(_law_note(p, law, m) for m in law_ans)
    none = (None,) * len(gs)
    exact_rows, (ex_ans, ex_point, ex_lower) = None, (none, none, none)
    if search is not None:
        ex = _Exact(p, replicates, seed, sweep_kw, budget)
        exact_rows = _Rows(p, lambda m: ex.mse([m])[m])
        if search.top >= lo_m:
            ex_ans, ex_point, ex_lower = _exact_answers(
                exact_rows, ex, targets, law_ans, extra, lo_m, search.top
            )
        search = replace(search, spent=ex.spent, cut=ex.exhausted)
    answers = [*law_ans, *ex_ans]
    _extend_law_curve(p, law_rows, answers, exact_rows, lo_m, law.per_m_cost(), plot_grid)
    _extend_law_curve(p, paper_rows, answers, exact_rows, lo_m, paper.per_m_cost(), plot_grid)
    feasible, reason, per_ok, alpha_min = feasibility(
        p, gs, ex_ans if run_exact else law_ans, law_rows, exact_rows, search
    )
    settings = {
        "method": method,
        "replicates": replicates if run_exact else None,
        "n_base": law.n_base,
        "seed": seed,
        "reliability": p.reliability,
        "confidence": p.confidence,
        **_budget_settings(budget, search, exact_rows),
    }
    return DesignResult(
        problem=p,
        alpha=tuple(map(float, p.alphas)),
        g=tuple(map(float, gs)),
        rho=law.rho,
        rho_how=law.rho_how,
        law_anchors=tuple(law_ans),
        exact_anchors=tuple(ex_ans),
        exact_point_anchors=tuple(ex_point),
        exact_lower_anchors=tuple(ex_lower),
        law=law_rows.curve("law"),
        exact=exact_rows.curve("exact") if exact_rows is not None else None,
        feasible=feasible,
        reason=reason,
        per_alpha_feasible=per_ok,
        alpha_min=alpha_min,
        settings=settings,
        paper_anchors=tuple(paper_ans),
        paper=paper_rows.curve("paper"),
        law_notes=notes,
    )


#: A second-order Jensen term above this fraction of the law's own value for the agent that
#: sets the statistic means the neglected orders are of the same size: the law's M is then
#: not reliable (in the README's examples it is within 10% of the exact M below it, 20-50%
#: off above it).
LAW_RELIABLE_CORRECTION = 0.5


def _law_note(p: DesignProblem, law: _Law, m: int | None) -> str | None:
    """Why the law's answer at M = ``m`` may be off, or None when its expansion holds."""
    if m is None or m == 0:
        return None
    mse, corr = law.mse(m), law.correction(m)
    kind, q = parse_statistic(p.statistic)
    k = (
        np.argmax(mse, axis=1)  # the mean is dominated by the worst agent, like "worst"
        if q is None
        else np.argsort(mse, axis=1)[:, min(mse.shape[1] - 1, int(q * mse.shape[1]))]
    )
    rows = np.arange(mse.shape[0])
    c = float(np.median(corr[rows, k]))
    if c <= LAW_RELIABLE_CORRECTION:
        return None
    # tr Phi_k is the probability that an anchor is within R of agent k
    expected = m * float(np.median([tr[kk] for (_, tr, _), kk in zip(law.jensen, k)]))
    who = "worst agent" if q is None else f"agent at the {100 * q:g}th percentile"
    return (
        f"the law may be more than 10% off at M = {m}: the {who} (it sets the {kind} statistic) "
        f"expects only about {expected:.1f} anchors within R, and its second-order Jensen "
        f"term is {100 * c:.0f}% of the law's value (the bound of few random links is "
        "heavy-tailed); use the exact answer"
    )


def _budget_settings(budget: EvaluationBudget, search: ExactSearch | None, rows) -> dict:
    """The budget and what the exact search spent of it, for the result's settings."""
    out = {
        "budget_seconds": budget.seconds,
        "budget_total_seconds": budget.total_seconds,
        "budget_memory_bytes": budget.memory,
        "exact_max_anchors": None,
        "exact_evaluated": None,
        "exact_estimated_seconds": None,
        "exact_search_complete": None,
    }
    if search is not None:
        out.update(
            exact_max_anchors=max(search.top, search.lo - 1),
            exact_evaluated=len(rows.rows),
            exact_estimated_seconds=search.spent,
            exact_search_complete=not search.cut,
        )
    return out


def _run_exact(method: str) -> bool:
    if method not in ("both", "law"):
        raise InvalidParameterError(f"method must be 'both' or 'law', got {method!r}")
    return method == "both"


def _law_answers(law: _Law, rows: _Rows, targets, lo: int, hi: int) -> list[int | None]:
    """Per target, the smallest M in ``[lo, hi]`` whose law statistic meets it: the law's
    statistic falls with M like a power, so :func:`smallest_below` needs a handful of M
    (from :meth:`_Law.start`; the answer does not depend on where it starts)."""
    return [
        smallest_below(lambda m: rows(m)["value"], tg, lo, hi, law.start(tg, lo, hi))
        for tg in targets
    ]


def _meets(rows: _Rows, target: float, level: str) -> Callable[[int], bool]:
    """The predicate "the ``level`` of the statistic at M meets ``target``" (g = 1 units)."""
    return lambda m: rows(m)[level] <= target


def _exact_answers(
    rows: _Rows,
    ex: _Exact,
    targets: NDArray[np.float64],
    law_ans: Sequence[int | None],
    extra: Sequence[int],
    lo: int,
    hi: int,
) -> tuple[list, list, list]:
    """Per alpha, the smallest M in ``[lo, hi]`` whose upper limit, point estimate and lower
    limit meet the target (filling ``rows``): searches started from the law's answers, in
    lockstep. A search cut short by the total budget answers the smallest M evaluated that
    meets the target (None if none does): valid, but perhaps not the smallest."""
    if extra:
        ex.mse(extra)  # one sweep for all of them
        for m in extra:
            rows(m)
    levels = ("upper", "value", "lower")
    preds = [_meets(rows, tg, level) for tg in targets for level in levels]
    starts = [hi if lm is None else min(lm, hi) for lm in law_ans for _ in levels]
    found = search_many(preds, starts, lo, hi, prefetch=ex.prefetch)
    if ex.exhausted:
        found = [
            m if m is not None else bracket(rows, tg, level)[1]
            for m, (tg, level) in zip(found, [(t, lv) for t in targets for lv in levels])
        ]
    return found[0::3], found[1::3], found[2::3]


def _budget(budget: EvaluationBudget | None) -> EvaluationBudget:
    if budget is None:
        return EvaluationBudget()
    if not isinstance(budget, EvaluationBudget):
        raise InvalidParameterError(
            f"budget must be a crlb.design.EvaluationBudget, got {budget!r}", param="budget"
        )
    return budget


def _check_evaluable(
    name: str,
    ms: Sequence[int],
    top: int,
    p: DesignProblem,
    replicates: int,
    budget: EvaluationBudget,
) -> None:
    """Refuse M values that the exact route cannot evaluate within ``budget``."""
    beyond = [m for m in ms if m > top]
    if beyond:
        m = max(beyond)
        raise InvalidParameterError(
            f"{name}: M = {m} cannot be evaluated exactly within the budget "
            f"({budget.describe()}): it needs {evaluation_cost(p, replicates, m)}; "
            + (f"the largest M that fits is {top}" if top >= 0 else "no M fits"),
            param=name,
        )


#: Estimated seconds of one core that the plot grid of one law may cost (beyond the M that
#: the searches evaluated); the grid is thinned from 120 M to at least PLOT_MIN_POINTS when
#: each M costs more (selected inversions, large N).
PLOT_SECONDS = 0.25
PLOT_MIN_POINTS = 8


def _extend_law_curve(
    p: DesignProblem,
    law_rows: _Rows,
    answers: Sequence[int | None],
    exact_rows: _Rows | None,
    lo: int,
    per_m: float = 0.0,
    plot_grid: bool = False,
) -> None:
    """The law's curve for plots: every M evaluated exactly, and a grid up to twice the
    largest answer: M = lo..60 and 60 M spaced geometrically; when that would cost more
    than PLOT_SECONDS at ``per_m`` seconds per M, fewer M spaced geometrically if
    ``plot_grid``, else none (the curve keeps the M the searches evaluated)."""
    found = [m for m in answers if m is not None]
    evaluated = list(exact_rows.rows) if exact_rows is not None else []
    top = min(p.max_anchors, max([2 * max(found, default=10), *evaluated, 10]))
    if 120 * per_m <= PLOT_SECONDS:
        grid = np.r_[np.arange(lo, min(top, 60) + 1), np.geomspace(max(lo, 1), top, 60).round()]
    elif plot_grid:
        n = max(PLOT_MIN_POINTS, int(PLOT_SECONDS / per_m))
        grid = np.geomspace(max(lo, 1), top, n).round()
    else:  # each M is a selected inversion: the curve is the M the searches evaluated
        grid = np.zeros(0)
    for m in (*np.unique(grid).astype(int), *evaluated):
        law_rows(int(m))
