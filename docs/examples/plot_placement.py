"""
Anchor placement over a bound map
=================================

Twenty agents, 36 candidate sites: the greedy placement picks 5 anchors for
``log det F`` (the objective with the (1 - 1/e) guarantee), then the bound
map shows the CRLB an agent would have at every point of the field with those
anchors (white where it is not localizable). See :doc:`/guide/design`.
"""

import numpy as np

from crlb.design import bound_map, greedy_placement
from crlb.plotting import plot_bound_map

agents = np.random.default_rng(1).uniform(0.0, 100.0, (20, 2))
xs = np.linspace(5.0, 95.0, 6)
sites = np.array([(x, y) for x in xs for y in xs])
pl = greedy_placement(agents, sites, 5, radius=60.0, objective="logdet")
print("chosen sites:", pl.chosen)
print(pl.guarantee)

grid = np.linspace(0.0, 100.0, 81)
rmse = bound_map(grid, grid, pl.sites, radius=60.0, noise=1.0)
fig = plot_bound_map(grid, grid, rmse, pl.sites, target=1.5, agents=agents,
                     title="single-agent CRLB [m], sigma = 1 m")  # fmt: skip
