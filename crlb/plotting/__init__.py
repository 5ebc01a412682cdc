"""Figures: every figure crlb draws, returned as figures and saved the same way.

Each ``plot_*`` function builds a :class:`matplotlib.figure.Figure` with the
object-oriented API: no pyplot, so no backend is ever selected and
``plt.show()`` or Jupyter's inline display keep working in the caller's
session. Given a ``path`` it also writes the figure, through
:func:`save_figure` (one resolution, :data:`DPI`, for every raster crlb writes).

=======================  ==========================================================
family                   functions
=======================  ==========================================================
design                   :func:`plot_design`, :func:`plot_feasible_region`,
                         :func:`plot_bound_map` (:mod:`crlb.design`)
Section VI               :func:`plot_sweep`, :func:`plot_steps`, :func:`plot_split`,
                         :func:`plot_run` (:mod:`crlb.vehicular`)
satellites               :func:`plot_sky` (the paper's Fig. 6, :mod:`crlb.gnss`)
saving                   :func:`save_figure`, :data:`DPI`, :data:`DRAFT_DPI`
=======================  ==========================================================

matplotlib is imported only when a figure is drawn.
"""

from ._design import plot_bound_map, plot_design, plot_feasible_region
from ._save import DPI, DRAFT_DPI, save_figure
from ._section6 import plot_run, plot_split, plot_steps, plot_sweep
from ._sky import MASK_RANGE_DEG, plot_sky

__all__ = [
    "DPI",
    "DRAFT_DPI",
    "MASK_RANGE_DEG",
    "plot_bound_map",
    "plot_design",
    "plot_feasible_region",
    "plot_run",
    "plot_sky",
    "plot_split",
    "plot_steps",
    "plot_sweep",
    "save_figure",
]
