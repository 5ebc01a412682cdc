"""crlb.cli._design: design, placement and bound-map."""

import json
import re

import numpy as np
import pytest

from . import run


def test_design_law_only_json(capsys):
    code, out, _ = run(
        capsys,
        "design",
        "--agents",
        "20",
        "--size",
        "200",
        "--radius",
        "50",
        "--target",
        "1.0",
        "--law-only",
        "--json",
    )
    assert code == 0
    data = json.loads(out)
    assert data["feasible"] is True


def test_design_exact_small_writes_plot(tmp_path, capsys):
    plot = tmp_path / "design.png"
    code, out, _ = run(
        capsys,
        "design",
        "--agents",
        "10",
        "--size",
        "100",
        "--radius",
        "40",
        "--target",
        "1.5",
        "--replicates",
        "40",
        "--reliability",
        "0.5",
        "--workers",
        "1",
        "--max-anchors",
        "200",
        "--plot",
        str(plot),
    )
    assert code == 0 and "Answer" in out and plot.stat().st_size > 0


def test_design_bad_input_names_the_parameter(capsys):
    code, _, err = run(
        capsys,
        "design",
        "--agents",
        "10",
        "--size",
        "100",
        "--radius",
        "40",
        "--target",
        "-1",
        "--law-only",
    )
    assert code == 1 and "target" in err


@pytest.fixture
def layout(tmp_path):
    rng = np.random.default_rng(3)
    agents = tmp_path / "agents.json"
    agents.write_text(json.dumps(rng.uniform(0, 100, (12, 2)).tolist()))
    sites = tmp_path / "sites.json"
    g = np.linspace(0, 100, 4)
    sites.write_text(json.dumps([[x, y] for x in g for y in g]))
    return agents, sites


def test_placement_and_bound_map(layout, tmp_path, capsys):
    agents, sites = layout
    code, out, _ = run(
        capsys, "placement", str(agents), str(sites), "--budget", "3", "--radius", "60", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert len(data["chosen"]) == 3 and len(set(data["chosen"])) == 3
    code, out, _ = run(
        capsys,
        "bound-map",
        str(sites),
        "--radius",
        "80",
        "--extent",
        "0",
        "100",
        "0",
        "100",
        "--grid",
        "11",
        "--plot",
        str(tmp_path / "map.png"),
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and len(data["rmse"]) == 11 and 0 < data["localizable_fraction"] <= 1


def test_bad_points_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("[[1, 2], [3]]")
    code, _, err = run(
        capsys, "bound-map", str(bad), "--radius", "1", "--extent", "0", "1", "0", "1"
    )
    assert code == 1 and "list of" in err


def test_points_file_errors_carry_the_flag_and_the_file(tmp_path):
    from crlb.cli._design import _points
    from crlb.errors import InvalidParameterError

    bad = tmp_path / "bad.json"
    bad.write_text("[[1, 2],\n [3, 4],,\n]")
    with pytest.raises(InvalidParameterError, match=r"^--anchors: .*bad\.json: line 2: ") as e:
        _points(str(bad), "--anchors")
    assert (e.value.param, e.value.path, e.value.line, e.value.column) == (
        "--anchors",
        str(bad),
        2,
        9,
    )
    bad.write_text("[[1, 2], [3]]")
    with pytest.raises(InvalidParameterError, match="list of") as e:
        _points(str(bad), "SITES")
    assert (e.value.param, e.value.path, e.value.line) == ("SITES", str(bad), None)


# ---------------------------------------------------------------------- issue 11: bad outputs,
# hard problems and runaway workers fail or answer before the work

DESIGN = ["design", "--agents", "6", "--size", "100", "--radius", "60", "--target", "0.8"]
EXACT = [*DESIGN, "--replicates", "35", "--workers", "1"]


@pytest.fixture
def no_design(monkeypatch):
    """Fail the test if the design computation starts."""
    import crlb.design

    def refuse(*args, **kw):
        raise AssertionError("the work started before the arguments were checked")

    monkeypatch.setattr(crlb.design, "design", refuse)


@pytest.mark.parametrize(
    ("option", "value", "match"),
    [
        ("--plot", "out.txt", r"--plot out.txt: unsupported figure format '.txt'"),
        ("--plot", "{file}/x.png", r"--plot .*file/x.png: its directory cannot be created"),
        ("--plot", "{tmp}", r"--plot .*: is a directory"),
        ("--region-plot", "region", r"--region-plot region: cannot tell the figure format"),
        ("--store", "{file}/store", r"--store .*file/store: the directory cannot be created"),
        ("--workers", "0", r"--workers must be an integer >= 1, got 0"),
        ("--chunk-size", "0", r"--chunk-size must be an integer >= 1"),
        ("--budget-seconds", "0", r"--budget-seconds must be a positive"),
        ("--budget-total", "-1", r"--budget-total must be a positive"),
    ],
)
def test_design_refuses_bad_options_before_the_work(
    tmp_path, capsys, no_design, option, value, match
):
    (tmp_path / "file").write_text("x")
    value = value.format(file=tmp_path / "file", tmp=tmp_path)
    code, out, err = run(capsys, *EXACT, option, value)
    assert code == 1 and out == ""
    assert re.search(match, err), err
    assert err.startswith("crlb design: error: ") and "Traceback" not in err


def test_design_refuses_a_huge_alpha_grid(capsys, no_design):
    code, _, err = run(capsys, *DESIGN, "--alpha-range", "0", "1", "--alpha-steps", "100000000")
    assert code == 1 and "--alpha-steps must be at most 1001" in err


def test_design_with_a_billion_anchor_budget_answers_at_once(capsys):
    # the example: a hard target and --max-anchors 1000000000 (ran past a minute)
    hard = ["--agents", "10", "--size", "100", "--radius", "40", "--target", "0.01"]
    code, out, err = run(
        capsys, "design", *hard, "--max-anchors", "1000000000", "--replicates", "35",
        "--workers", "1", "--budget-seconds", "0.2", "--json",
    )  # fmt: skip
    assert code == 0 and err == ""
    d = json.loads(out)
    top = d["settings"]["exact_max_anchors"]
    assert d["feasible"] is False and d["answer"] is None
    assert d["curves"]["exact"]["m"] == [top] and top < 10**9  # one M evaluated
    assert "Infeasible within what can be evaluated" in d["reason"]


def test_design_caps_a_million_workers_with_a_note(capsys, monkeypatch):
    from crlb.sweep import _workers

    monkeypatch.setattr(_workers, "usable_cpus", lambda: 1)
    code, out, err = run(capsys, *DESIGN, "--replicates", "35", "--workers", "1000000")
    assert code == 0 and out.startswith("Answer")
    note = "note: --workers 1000000 is more than 4 x the 1 usable CPU(s): using 4 worker processes"
    assert err == note + "\n"


def test_placement_and_bound_map_check_their_plot_first(layout, tmp_path, capsys):
    agents, sites = layout
    code, _, err = run(
        capsys, "placement", str(agents), str(sites), "--budget", "3", "--radius", "60",
        "--plot", str(tmp_path / "map.doc"),
    )  # fmt: skip
    assert code == 1 and "--plot" in err and "unsupported figure format '.doc'" in err
    code, _, err = run(
        capsys, "bound-map", str(sites), "--radius", "80", "--extent", "0", "100", "0", "100",
        "--grid", "100000",
    )  # fmt: skip
    assert code == 1 and "--grid must be at most 2001, got 100000" in err
