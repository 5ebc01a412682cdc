"""Every figure script and every plotting function of the library, run once at the quick
size in a fresh interpreter whose matplotlib backend is set to ``svg`` first: the backend
must stay what the caller chose and pyplot must never be imported (the library builds
``matplotlib.figure.Figure`` objects). The files written are then checked one figure at
a time (the tests that each script ran in-process before)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import crlb

# The child process: the svg backend first (a non-Agg choice of the caller), then every
# figure script's main and every library plot function; it reports what it wrote.
CHILD = r"""
import importlib, json, pkgutil, sys
import matplotlib
matplotlib.use("svg")
before = matplotlib.get_backend()
import numpy as np
import crlb.paper.figures as F
import crlb.plotting as P
from crlb.design import DesignProblem, bound_map, design
from crlb.vehicular import run, save_run

out = sys.argv[1]
names = sorted(m.name for m in pkgutil.iter_modules(F.__path__) if m.name.startswith("fig_"))
paths = {}
for name in names:
    script = importlib.import_module(f"crlb.paper.figures.{name}")
    paths[name] = [str(p) for p in script.main(f"{out}/{name}", quick=True)]
# the library's plot functions, each with a path (drawn and saved)
res = design(DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8), method="law")
x = y = np.linspace(0.0, 10.0, 5)
anchors = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]
Z = bound_map(x, y, anchors, radius=12.0, noise=1.0)
keys = ("distance", "mean_error", "p10_error", "p90_error", "rmse", "bound_full_rms",
        "bound_causal_rms", "diverged_fraction", "cm_rmse", "rel_rmse", "bound_causal_cm",
        "bound_full_cm", "bound_causal_rel", "bound_full_rel")
curves = {k: np.linspace(1.0, 2.0, 4) for k in keys}
library = {
    "plot_design": lambda p: P.plot_design(res, p),
    "plot_feasible_region": lambda p: P.plot_feasible_region(res, p, n_alpha=11),
    "plot_bound_map": lambda p: P.plot_bound_map(x, y, Z, anchors, p, target=1.0),
    "plot_sweep": lambda p: P.plot_sweep(curves["distance"], curves, p, xlabel="x", title="t"),
    "plot_steps": lambda p: P.plot_steps(curves, p, title="t", divergence=True),
    "plot_sky": lambda p: P.plot_sky(None, p, tracks=False),
}
for name, draw in library.items():
    draw(f"{out}/library/{name}.png")
    paths[name] = [f"{out}/library/{name}.png"]
small = {"seed": 1, "burn_in": 1, "filter": {"n_particles": 50},
         "scenario": {"n_steps": 3, "vehicles_per_lane": 1, "radius": 20.0}}
paths["save_run"] = [str(p) for p in save_run(run(small), f"{out}/run")]
print(json.dumps({"before": before, "after": matplotlib.get_backend(),
                  "pyplot": "matplotlib.pyplot" in sys.modules, "paths": paths}))
"""

SCRIPTS = sorted(
    p.stem for p in Path(crlb.__file__).parent.joinpath("paper", "figures").glob("fig_*.py")
)


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    """Run the child once for the whole module; its JSON report."""
    out = tmp_path_factory.mktemp("figures")
    root = str(Path(crlb.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")])}
    env.pop("MPLBACKEND", None)
    proc = subprocess.run(
        [sys.executable, "-W", "error::RuntimeWarning", "-c", CHILD, str(out)],
        capture_output=True, text=True, env=env, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_no_backend_switch_and_no_pyplot(drawn):
    assert drawn["before"] == "svg"
    assert drawn["after"] == "svg"  # nothing called matplotlib.use
    assert drawn["pyplot"] is False  # nothing imported pyplot (and so no backend was chosen)
    assert set(SCRIPTS) <= set(drawn["paths"])


def _check_image_files(paths):
    files = [Path(p) for p in paths]
    assert files and all(p.is_file() and p.stat().st_size > 0 for p in files)
    for p in files:
        head = p.read_bytes()[:8]
        if p.suffix == ".png":
            assert head == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 1000
        elif p.suffix == ".pdf":
            assert head[:5] == b"%PDF-" and p.stat().st_size > 1000


@pytest.mark.slow
@pytest.mark.parametrize("name", SCRIPTS)
def test_figure_script_writes_png_and_pdf(drawn, name):
    paths = drawn["paths"][name]
    suffixes = [Path(p).suffix for p in paths]
    assert {".png", ".pdf"} <= set(suffixes)
    if name.startswith(("fig_5", "fig_agent_law", "fig_anchor_law", "fig_skyplot")):
        assert suffixes == [".png", ".pdf"]
    _check_image_files(paths)


@pytest.mark.slow
def test_design_figures_and_their_report(drawn):
    paths = [Path(p) for p in drawn["paths"]["fig_design"]]
    assert {p.suffix for p in paths} == {".png", ".pdf"} and len(paths) == 6
    assert "Answer (alpha = 0.3)" in (paths[0].parent / "fig_design.txt").read_text()


@pytest.mark.slow
def test_ranging_figure_writes_the_neff_table(drawn):
    paths = [Path(p) for p in drawn["paths"]["fig_section6_ranging"]]
    assert [p.name for p in paths[2:]] == ["table_section6_neff.md", "table_section6_neff.csv"]
    assert paths[3].read_text().startswith("sigma_r_m,neff_ours,neff_paper\n1,")


@pytest.mark.slow
@pytest.mark.parametrize(
    "name",
    ["plot_design", "plot_feasible_region", "plot_bound_map", "plot_sweep", "plot_steps",
     "plot_sky", "save_run"],
)  # fmt: skip
def test_library_plot_functions_write_their_files(drawn, name):
    _check_image_files(drawn["paths"][name])
