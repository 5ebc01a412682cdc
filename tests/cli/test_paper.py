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


def test_check_and_reproduce_check_out_before_the_work(tmp_path, capsys, monkeypatch):
    import crlb.paper

    def refuse(*args, **kw):
        raise AssertionError("the work started before --out was checked")

    monkeypatch.setattr(crlb.paper, "run_checks", refuse)
    monkeypatch.setattr(crlb.paper, "reproduce", refuse)
    report = tmp_path / "report.md"
    report.write_text("mine")
    for command in ("check", "reproduce"):
        for out in (report, report / "sub"):
            code, _, err = run(capsys, command, "--quick", "--out", str(out))
            assert code == 1 and err.startswith(f"crlb {command}: error: --out {out}: ")
    assert report.read_text() == "mine"
