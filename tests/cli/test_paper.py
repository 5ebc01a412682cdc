"""crlb.cli._paper: demo, check and reproduce."""

import json

from . import run


def test_demo_runs(capsys):
    code, out, _ = run(capsys, "demo", "--json")
    assert code == 0 and len(json.loads(out)["g"]) == 6


def test_check_list_and_unknown(capsys):
    code, out, _ = run(capsys, "check", "--list")
    assert code == 0 and "check_mobile" in out
    code, _, err = run(capsys, "check", "check_nonsense")
    assert code == 1 and "unknown check" in err


def test_reproduce_writes_an_index(tmp_path, capsys):
    code, out, _ = run(
        capsys,
        "reproduce",
        "--quick",
        "--out",
        str(tmp_path),
        "--figures",
        "fig_skyplot",
        "--checks",
        "check_mobile",
        "--json",
    )
    data = json.loads(out)
    index = (tmp_path / "index.md").read_text()
    assert "## Paper checks" in index and "fig6_skyplot.png" in index
    assert data["figures"]["fig_skyplot"] and code == (0 if not data["failed_checks"] else 1)
