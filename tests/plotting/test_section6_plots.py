"""The Section VI and sky figures: every panel drawn from the reductions' keys."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from crlb.gnss import gps_nominal
from crlb.plotting import plot_run, plot_sky, plot_split, plot_steps, plot_sweep

SPLIT = ("cm_rmse", "rel_rmse", "bound_causal_cm", "bound_full_cm", "bound_causal_rel",
         "bound_full_rel")  # fmt: skip
ERRORS = ("mean_error", "p10_error", "p90_error", "rmse", "bound_full_rms", "bound_causal_rms",
          "diverged_fraction")  # fmt: skip


def curves(n=5):
    data = {k: np.linspace(2.0, 1.0, n) for k in (*SPLIT, *ERRORS)}
    data["distance"] = np.linspace(0.0, 10.0, n)
    data["diverged_fraction"] = np.r_[np.zeros(n - 1), 0.5]
    return data


def test_plot_sweep_panels_baseline_divergence_and_top_axis(tmp_path):
    data = curves() | {"ls_mean_error": np.full(5, 3.0), "rel_rmse_median": np.ones(5)}
    fig = plot_sweep(np.arange(5.0), data, tmp_path / "sweep.pdf", xlabel="x", title="t",
                     baseline=True, logy=True, top_axis=("top", np.arange(5.0)))  # fmt: skip
    assert isinstance(fig, Figure) and (tmp_path / "sweep.pdf").stat().st_size > 1000
    left, right = fig.axes[:2]
    labels = [line.get_label() for line in left.get_lines()]
    assert "LS GPS (steps with a fix)" in labels and "divergence flagged" in labels
    assert left.get_yscale() == "log" and right.get_title().startswith("split")
    assert "filter: relative, median replicate" in [x.get_label() for x in right.get_lines()]


@pytest.mark.parametrize("divergence", [False, True])
def test_plot_steps_divergence_axis(divergence):
    fig = plot_steps(curves(), title="t", divergence=divergence)
    assert len(fig.axes) == 2 + divergence
    assert fig.axes[0].get_xlabel() == "distance travelled [m]"


def test_plot_split_draws_into_given_axes():
    ax = Figure().subplots()
    plot_split(ax, np.arange(3.0), {k: np.ones(3) for k in SPLIT}, xlabel="sigma")
    assert len(ax.get_lines()) == 6 and ax.get_xlabel() == "sigma"


def test_plot_run_draws_the_baseline_when_present():
    ps = {k: [1.0, None, 2.0] for k in ("distance", "mean_error", "p90_error",
                                        "bound_full_rms", "bound_causal_rms")}  # fmt: skip
    assert len(plot_run({"per_step": ps}).axes[0].get_lines()) == 4
    ps["ls_mean_error"] = [None, 1.0, 1.0]
    assert len(plot_run({"per_step": ps}).axes[0].get_lines()) == 5


def test_plot_sky_week_and_overlay(tmp_path):
    alm = gps_nominal(week=1654)
    fig = plot_sky(alm, tmp_path / "sky.png", tow=568800.0, galileo=True, tracks=False)
    ax = fig.axes[0]
    assert "GPS week 1654, TOW 568800 s" in ax.get_title()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("above horizon" in s for s in labels) and len(labels) == 3  # band, GPS, Galileo
    assert (tmp_path / "sky.png").stat().st_size > 1000
