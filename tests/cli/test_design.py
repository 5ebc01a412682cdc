"""crlb.cli._design: design, placement and bound-map."""

import json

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
