"""
How many anchors for a target accuracy
======================================

Ten agents in a 100 m square, links within 50 m, and a target of 1 m on the
90th-percentile agent in 90% of deployments: the law's answer (instant) and
the exact one (Monte Carlo with confidence intervals) at two LOS fractions.
Small sizes (35 deployments per M); see :doc:`/guide/design`.
"""

from crlb.design import DesignProblem, design
from crlb.plotting import plot_design

problem = DesignProblem(n_agents=10, size=100.0, radius=50.0, target=1.0, alpha=(0.5, 1.0),
                        statistic="q90")  # fmt: skip
result = design(problem, replicates=35, seed=0, workers=1)
print(result.to_text())
fig = plot_design(result)
