"""
The sky of the paper's Section VI
=================================

The nominal GPS constellation seen from 0 N 0 E at the paper's epoch.
"""

from crlb.plotting import plot_sky

fig = plot_sky()
