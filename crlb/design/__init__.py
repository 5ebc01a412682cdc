"""Design: how many anchors for a target accuracy, and where to put them.

:func:`design` answers the abstract's question for a deployment
(:class:`DesignProblem`) two ways, by the anchor scaling law and by exact
CRLBs on random deployments, with confidence intervals;
:func:`greedy_placement` picks anchor sites from candidates, and
:func:`bound_map` draws the CRLB of one agent over the field.
"""

from ._design import (
    DesignCurve,
    DesignProblem,
    DesignResult,
    deployment_statistic,
    design,
    design_task,
    exact_curve,
    law_curve,
    min_replicates,
    parse_statistic,
    plot_design,
    plot_feasible_region,
    search_many,
    smallest_meeting,
    summarize_bounds,
    wilson_interval,
)
from ._placement import (
    OBJECTIVES,
    Placement,
    bound_at,
    bound_map,
    deployment_graph,
    greedy_placement,
    placement_objective,
    plot_bound_map,
)

__all__ = [
    "OBJECTIVES",
    "DesignCurve",
    "DesignProblem",
    "DesignResult",
    "Placement",
    "bound_at",
    "bound_map",
    "deployment_graph",
    "deployment_statistic",
    "design",
    "design_task",
    "exact_curve",
    "greedy_placement",
    "law_curve",
    "min_replicates",
    "parse_statistic",
    "placement_objective",
    "plot_bound_map",
    "plot_design",
    "plot_feasible_region",
    "search_many",
    "smallest_meeting",
    "summarize_bounds",
    "wilson_interval",
]
