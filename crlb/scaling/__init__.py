"""Scaling laws of Section V and the exact Monte Carlo they approximate.

The laws (:func:`anchor_law`, Theorem 2; :func:`agent_law` and
:func:`agent_law_corollary`, Theorem 3; the neighbour probabilities
:func:`rho_disk`, :func:`rho_torus`, :func:`rho_square`) and, on the same
random deployments, the exact quantities (:func:`anchor_trials`,
:func:`agent_trials`, batched over deployments with compiled kernels) and the
sweep tasks that run them at scale (:func:`law_study`).

Beyond the paper, the laws that hold in bounded fields (:class:`Field`:
squares, rectangles, simple polygons, the torus): :func:`anchor_coverage`,
what one anchor uniform in the field gives each agent (exact disk-polygon
integrals), :func:`agent_increment`, the expected Schur increment of one new
agent at finite radius, and :func:`bounded_anchor_law` /
:func:`bounded_agent_law`, ``Tr((F_G + m D)^-1)`` at every ``m`` from one
factorization (:func:`law_spectrum`).
"""

from typing import TYPE_CHECKING

from crlb._lib.jit import announce_compilation
from crlb._lib.lazy import lazy_attributes

from ._coverage import (
    anchor_coverage,
    anchor_law_allowance,
    coverage_moments,
    jensen_terms,
    rho_field,
)
from ._fields import Field
from ._laws import (
    AgentLaw,
    LawNotApplicableError,
    agent_law,
    agent_law_corollary,
    agent_law_correction,
    agent_law_eigenvalues,
    agent_law_trace,
    anchor_law,
    is_information_matrix,
    rho_disk,
    rho_square,
    rho_torus,
    schur_complement,
)
from ._pencil import (
    LawSpectrum,
    block_diagonal_increment,
    bounded_agent_law,
    bounded_anchor_law,
    law_spectrum,
)

if TYPE_CHECKING:
    from ._city import DEPLOYMENT_TASK_PARAMETERS, deployment_bounds_task
    from ._deployments import add_blocks, geometry_matrices, link_blocks, uniform_deployments
    from ._increment import agent_increment
    from ._study import (
        LAW_TASK_VERSION,
        agent_law_task,
        anchor_law_task,
        bounded_agent_task,
        bounded_anchor_task,
        law_study,
    )
    from ._traces import positions_traces, trace_inverse
    from ._trials import (
        AgentTrials,
        AnchorTrials,
        TrialSummary,
        agent_trials,
        anchor_trials,
        new_agent_gain,
    )

__all__ = [
    "DEPLOYMENT_TASK_PARAMETERS",
    "LAW_TASK_VERSION",
    "AgentLaw",
    "AgentTrials",
    "AnchorTrials",
    "Field",
    "LawNotApplicableError",
    "LawSpectrum",
    "TrialSummary",
    "add_blocks",
    "agent_increment",
    "agent_law",
    "agent_law_corollary",
    "agent_law_correction",
    "agent_law_eigenvalues",
    "agent_law_task",
    "agent_law_trace",
    "agent_trials",
    "anchor_coverage",
    "anchor_law",
    "anchor_law_allowance",
    "anchor_law_task",
    "anchor_trials",
    "block_diagonal_increment",
    "bounded_agent_law",
    "bounded_agent_task",
    "bounded_anchor_law",
    "bounded_anchor_task",
    "coverage_moments",
    "deployment_bounds_task",
    "geometry_matrices",
    "is_information_matrix",
    "jensen_terms",
    "law_spectrum",
    "law_study",
    "link_blocks",
    "new_agent_gain",
    "positions_traces",
    "rho_disk",
    "rho_field",
    "rho_square",
    "rho_torus",
    "schur_complement",
    "trace_inverse",
    "uniform_deployments",
]

# the compiled Monte Carlo kernels load on first use, so that `import crlb` stays light
_MODULES = {
    "._city": ("DEPLOYMENT_TASK_PARAMETERS", "deployment_bounds_task"),
    "._deployments": ("add_blocks", "geometry_matrices", "link_blocks", "uniform_deployments"),
    "._traces": ("positions_traces", "trace_inverse"),
    "._increment": ("agent_increment",),
    "._trials": (
        "AgentTrials",
        "AnchorTrials",
        "TrialSummary",
        "agent_trials",
        "anchor_trials",
        "new_agent_gain",
    ),
    "._study": (
        "LAW_TASK_VERSION",
        "agent_law_task",
        "anchor_law_task",
        "bounded_agent_task",
        "bounded_anchor_task",
        "law_study",
    ),
}
__getattr__, __dir__ = lazy_attributes(
    __name__,
    {name: mod for mod, names in _MODULES.items() for name in names},
    globals(),
    on_load=lambda _: announce_compilation(__name__, "the scaling-law kernels", seconds="10 s"),
)
