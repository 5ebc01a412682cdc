"""The design figures: each returns a Figure and writes the file asked for."""

import numpy as np
from matplotlib.figure import Figure

from crlb.design import DesignProblem, bound_map, design
from crlb.plotting import plot_bound_map, plot_design, plot_feasible_region


def small(**kw):
    base = dict(
        n_agents=6, size=100.0, radius=60.0, target=0.8, alpha=0.5, max_anchors=40, reliability=0.8
    )
    base.update(kw)
    return DesignProblem(**base)


def test_design_plots_write_png_and_pdf(tmp_path):
    res = design(small(alpha=(0.3, 0.9), statistic="q80"), replicates=16, seed=0, workers=1,
                 extra_m=[2, 4, 8, 16])  # fmt: skip
    for ext in ("png", "pdf"):
        for fn in (plot_design, plot_feasible_region):
            path = tmp_path / f"{fn.__name__}.{ext}"
            assert isinstance(fn(res, path), Figure)
            assert path.stat().st_size > 1000
    one = design(small(), method="law")
    plot_feasible_region(one, tmp_path / "law.png")
    assert (tmp_path / "law.png").stat().st_size > 1000


def test_plot_design_labels_say_the_statistic_and_the_answer():
    res = design(small(statistic="worst", max_anchors=200), method="law")  # an M the law reaches
    ax = plot_design(res).axes[0]
    assert ax.get_ylabel() == "worst agent's RMSE bound [m]"
    assert any(t.get_text() == f"M = {res.law_anchors[0]}" for t in ax.texts)


def test_plot_bound_map_writes_png_and_pdf(tmp_path):
    anchors = np.array([[2.0, 2.0], [18.0, 3.0], [10.0, 17.0]])
    x = y = np.linspace(0, 20, 41)
    Z = bound_map(x, y, anchors, radius=14.0, noise=1.0)
    assert np.isinf(Z).any() and np.isfinite(Z).any()
    for ext in ("png", "pdf"):
        path = tmp_path / f"map.{ext}"
        plot_bound_map(x, y, Z, anchors, path, target=1.0, agents=[[5.0, 5.0]])
        assert path.stat().st_size > 1000


def test_plot_bound_map_into_given_axes_and_all_infinite_map():
    fig = Figure()
    ax = fig.subplots()
    x = y = np.linspace(0, 1, 3)
    out = plot_bound_map(x, y, np.full((3, 3), np.inf), [[0.0, 0.0]], ax=ax, title="none")
    assert out is fig and ax.get_title() == "none"
    assert len(fig.axes) == 1  # no colour bar for a map without a finite value
