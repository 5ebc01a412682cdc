r"""What a design may cost: a budget, and the cost model that turns it into a largest M.

The exact route of :func:`crlb.design.design` computes, for every M it
evaluates, the bounds of ``replicates`` random deployments with M new
anchors each; its cost grows with M, so a large anchor budget
(``max_anchors = 10**9``) and a hard target would run for hours and allocate
memory in proportion to M. Instead, the search over M is bounded by what can
be evaluated: :func:`exact_limit` is the largest M whose estimated cost fits
an :class:`EvaluationBudget` (20 s of one core and 1 GiB per deployment by
default), and beyond it the answer is "infeasible within what can be
evaluated", with the reason and the largest M tried; the whole search stops
at the budget's ``total_seconds`` (120 s of one core), answering the
smallest M evaluated that meets the target and the range the smallest one
lies in. The scaling
law costs the same at every M (one selected inversion of the sparse
``F_G + M D``, or one product with the eigenvectors of the pencil), so it
searches up to ``max_anchors``; its cost is checked by :func:`check_law`.

The cost model is a fixed formula of the problem's size, not a timing of
this machine, so the answer never depends on the machine, the load or the
number of workers. For one deployment with N agents, M0 existing and M new
anchors, with ``P = N (N + M0 + M)`` the agent pairs and agent-anchor pairs:

.. math::

    t(M) = 5 \cdot 10^{-8}\,\mathrm{s} \cdot P + 3 \cdot 10^{-10}\,\mathrm{s} \cdot (2N)^3,
    \qquad
    b(M) = 32 (M_0 + M) + 64 \min(P, 2 \cdot 10^6) + 64 (2N)^2 \ \mathrm{bytes}

(pair products are formed in chunks of at most 2e6 pairs). Measured on one
core of the development machine: 26-57 ns per pair, 0.18-0.26 ns per
``(2N)^3`` for the dense bound (N = 100 to 600), and a peak of 130 MB at
N = 10, M = 10^6, below the model's 160 MB. An evaluated M costs
``replicates * t(M)`` seconds of one core (shared among the workers) and
``b(M)`` bytes per worker; the whole exact search, the sum over the M it
evaluates. The law's cost on its ``n_base`` base deployments is that of its
route (:mod:`crlb.design._lawroute`): one dense eigendecomposition each,
``~ 3.5e-10 s (2N)^3``, for small N, selected inversions of the sparse
``F_G + M D``, ``~ 0.6 ms + 200 ns`` per nonzero for each M, for large N.

>>> from crlb.design import DesignProblem
>>> p = DesignProblem(n_agents=10, size=100.0, radius=40.0, target=0.01, max_anchors=10**9)
>>> exact_limit(p, 200, EvaluationBudget())  # 20 s of one core per evaluated M
199985
>>> exact_limit(p, 200, EvaluationBudget(seconds=0.5))
4985
"""

from __future__ import annotations

from dataclasses import dataclass

from crlb._lib.validate import positive
from crlb.errors import InvalidParameterError

from ._problem import DesignProblem

__all__ = ["EvaluationBudget", "check_law", "deployment_cost", "evaluation_cost", "exact_limit"]

PAIR_SECONDS = 5e-8  # per agent-agent or agent-anchor pair (distances, unit vectors, sums)
DENSE_SECONDS = 3e-10  # per (2N)^3: the dense bound of one deployment (2N x 2N)
_CHUNK_PAIRS = 2_000_000  # pair products are formed in chunks of at most this many pairs


@dataclass(frozen=True)
class EvaluationBudget:
    """What the design may cost, by the cost model of :mod:`crlb.design._budget`.

    Parameters
    ----------
    seconds : float
        Estimated compute time of one evaluated M [s of one core]: all its
        random deployments (exact route), or the law's base deployments. The
        exact search covers M up to the largest value that fits.
    total_seconds : float
        Estimated compute time of the whole exact search [s of one core]: it
        stops before a round of evaluations that would pass this (the first
        round always runs) and answers with what it has evaluated.
    memory : float
        Estimated peak memory of one deployment [bytes] (per worker process).

    Raises
    ------
    InvalidParameterError
        A value that is not a positive finite number.

    Examples
    --------
    >>> b = EvaluationBudget(seconds=60.0)
    >>> b.total_seconds, b.memory == 2**30
    (120.0, True)
    """

    seconds: float = 20.0
    total_seconds: float = 120.0
    memory: float = float(2**30)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "seconds", positive("budget seconds", self.seconds, unit="s"))
        set_(self, "total_seconds", positive("budget total_seconds", self.total_seconds, unit="s"))
        set_(self, "memory", positive("budget memory", self.memory, unit="bytes"))

    def describe(self) -> str:
        """The budget per evaluated M, in words."""
        return f"{self.seconds:g} s of one core and {_size(self.memory)} per deployment"


def _size(n: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} bytes"


def deployment_cost(problem: DesignProblem, m: int) -> tuple[float, float]:
    """Estimated ``(seconds, bytes)`` of one exact deployment with ``m`` new anchors.

    Parameters
    ----------
    problem : DesignProblem
    m : int
        New anchors.

    Returns
    -------
    (float, float)
        Seconds of one core and peak bytes (the module's cost model).

    Examples
    --------
    >>> from crlb.design import DesignProblem
    >>> p = DesignProblem(n_agents=10, size=100.0, radius=40.0, target=1.0)
    >>> seconds, memory = deployment_cost(p, 10**6)
    >>> round(seconds, 3), round(memory / 1e6)
    (0.5, 160)
    """
    n, known = problem.n_agents, len(problem.anchors or ()) + m
    pairs = n * (n + known)
    seconds = PAIR_SECONDS * pairs + DENSE_SECONDS * (2 * n) ** 3
    memory = 32.0 * known + 64.0 * min(pairs, _CHUNK_PAIRS) + 64.0 * (2 * n) ** 2
    return seconds, memory


def _fits(problem: DesignProblem, replicates: int, budget: EvaluationBudget, m: int) -> bool:
    seconds, memory = deployment_cost(problem, m)
    return replicates * seconds <= budget.seconds and memory <= budget.memory


def exact_limit(problem: DesignProblem, replicates: int, budget: EvaluationBudget) -> int:
    """The largest M (at most ``max_anchors``) whose exact evaluation fits ``budget``; -1 if
    not even M = 0 does.

    Parameters
    ----------
    problem : DesignProblem
    replicates : int
        Random deployments per evaluated M.
    budget : EvaluationBudget

    Returns
    -------
    int
        Found by bisection on the cost model (which grows with M): nothing is
        allocated, whatever ``max_anchors`` is.

    Examples
    --------
    >>> from crlb.design import DesignProblem
    >>> p = DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8)
    >>> exact_limit(p, 35, EvaluationBudget())  # the whole anchor budget (1000) fits
    1000
    """
    lo, hi = -1, problem.max_anchors  # fits(lo) (by convention), the answer is in [lo, hi]
    if _fits(problem, replicates, budget, hi):
        return hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _fits(problem, replicates, budget, mid):
            lo = mid
        else:
            hi = mid
    return lo


def evaluation_cost(problem: DesignProblem, replicates: int, m: int) -> str:
    """The estimated cost of evaluating M = ``m`` exactly, in words.

    Examples
    --------
    >>> from crlb.design import DesignProblem
    >>> evaluation_cost(DesignProblem(n_agents=10, size=100.0, radius=40.0, target=1.0), 200, 10**5)
    'an estimated 10 s of one core for 200 deployments and 67.2 MB per deployment'
    """
    seconds, memory = deployment_cost(problem, m)
    return (
        f"an estimated {replicates * seconds:.3g} s of one core for {replicates} deployments "
        f"and {_size(memory)} per deployment"
    )


def check_law(problem: DesignProblem, n_base: int, budget: EvaluationBudget) -> None:
    """Raise unless the law on ``n_base`` base deployments fits ``budget``.

    The estimate is that of the route the law takes
    (:func:`crlb.design._lawroute.law_estimate`): the dense pencil, one
    ``2N x 2N`` eigendecomposition per base deployment, for small N, or about
    30 selected inversions of the sparse ``F_G + M D`` for large N (whose
    size follows from the expected number of links, ``rho (N - 1)`` per agent).

    Raises
    ------
    InvalidParameterError
        The law needs more memory or time than the budget (it names
        ``n_agents``, the estimate and the budget).

    Examples
    --------
    >>> from crlb.design import DesignProblem
    >>> check_law(DesignProblem(n_agents=1000, size=1342.0, radius=50.0, target=1.0), 16,
    ...           EvaluationBudget())   # a few seconds by selected inversion: fits
    >>> big = DesignProblem(n_agents=100_000, size=1e4, radius=50.0, target=1.0)
    >>> check_law(big, 16, EvaluationBudget())  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: n_agents = 100000: the design's law ... beyond the budget ...
    """
    from ._lawroute import law_estimate

    n = problem.n_agents
    seconds, memory, route = law_estimate(n, problem.rho_value()[0], n_base, budget.memory)
    if seconds > budget.seconds or memory > budget.memory:
        how = (
            f"the eigendecomposition of a dense {2 * n} x {2 * n} matrix"
            if route == "pencil"
            else f"selected inversions of a sparse {2 * n} x {2 * n} matrix"
        )
        raise InvalidParameterError(
            f"n_agents = {n}: the design's law needs {how} on {n_base} base deployment(s), "
            f"an estimated {seconds:.3g} s and {_size(memory)}, beyond the budget "
            f"({budget.describe()}); use fewer agents or base deployments, or a larger budget",
            param="n_agents",
        )
