"""Design: how many anchors for a target accuracy, and where to put them.

:func:`design` answers the abstract's question for a deployment
(:class:`DesignProblem`) two ways, by the anchor scaling law and by exact
CRLBs on random deployments, with confidence intervals;
:func:`greedy_placement` picks anchor sites from candidates, and
:func:`bound_map` maps the CRLB of one agent over the field. The figures of
these results are in :mod:`crlb.plotting` (:func:`crlb.plotting.plot_design`,
:func:`crlb.plotting.plot_feasible_region`, :func:`crlb.plotting.plot_bound_map`).

==================  ============================================================
module              holds
==================  ============================================================
``_problem``        :class:`DesignProblem`, :func:`parse_statistic`
``_budget``         :class:`EvaluationBudget`, :func:`exact_limit`: the largest M
                    that can be evaluated, by a cost model of the problem size
``_statistics``     per-deployment statistics and Wilson intervals
``_curves``         :class:`DesignCurve`: the statistic against M
``_search``         :func:`search_many`, :func:`smallest_meeting`
``_feasibility``    why a design is (in)feasible, in words
``_result``         :class:`DesignResult` and its JSON and text reports
``_design``         :func:`design_task`, :func:`law_curve`, :func:`exact_curve`,
                    :func:`design`
``_placement``      :func:`greedy_placement`, :func:`bound_at`, :func:`bound_map`
==================  ============================================================
"""

from typing import TYPE_CHECKING

from crlb._lib.lazy import lazy_attributes

from ._budget import EvaluationBudget, check_law, deployment_cost, exact_limit
from ._curves import DesignCurve
from ._design import design, design_task, exact_curve, law_curve
from ._problem import DesignProblem, parse_statistic, statistic_label
from ._result import DesignResult
from ._search import search_many, smallest_meeting
from ._statistics import deployment_statistic, min_replicates, summarize_bounds, wilson_interval

if TYPE_CHECKING:
    from ._placement import (
        OBJECTIVES,
        Placement,
        bound_at,
        bound_map,
        deployment_graph,
        greedy_placement,
        placement_objective,
    )

__all__ = [
    "OBJECTIVES",
    "DesignCurve",
    "DesignProblem",
    "DesignResult",
    "EvaluationBudget",
    "Placement",
    "bound_at",
    "bound_map",
    "check_law",
    "deployment_cost",
    "deployment_graph",
    "deployment_statistic",
    "design",
    "design_task",
    "exact_curve",
    "exact_limit",
    "greedy_placement",
    "law_curve",
    "min_replicates",
    "parse_statistic",
    "placement_objective",
    "search_many",
    "smallest_meeting",
    "statistic_label",
    "summarize_bounds",
    "wilson_interval",
]

# placement (networkx, scipy.spatial, crlb.bounds) loads on first use: `crlb design` needs none
_placement = ("OBJECTIVES", "Placement", "bound_at", "bound_map", "deployment_graph",
              "greedy_placement", "placement_objective")  # fmt: skip
__getattr__, __dir__ = lazy_attributes(
    __name__, dict.fromkeys(_placement, "._placement"), globals()
)
