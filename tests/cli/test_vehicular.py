"""crlb.cli._vehicular: simulate."""

import json

from . import run


def test_simulate_small(tmp_path, capsys):
    code, out, _ = run(
        capsys,
        "simulate",
        "--steps",
        "12",
        "--particles",
        "100",
        "--seed",
        "1",
        "--set",
        "scenario.sigma_r=2",
        "--json",
        "--out",
        str(tmp_path),
    )
    data = json.loads(out)
    assert code == 0 and data["config"]["scenario"]["sigma_r"] == 2
    assert data["summary"]["n_steps"] == 12 and (tmp_path / "metrics.json").exists()


def test_simulate_bad_key_is_named(capsys):
    code, _, err = run(capsys, "simulate", "--steps", "12", "--set", "scenario.sigma_rr=2")
    assert code == 1 and "sigma_rr" in err
    code, _, err = run(capsys, "simulate", "--steps", "12", "--set", "scenario.alpha=1.5")
    assert code == 1 and "alpha" in err


def test_simulate_checks_out_before_the_run(tmp_path, capsys, monkeypatch):
    import crlb.vehicular

    def refuse(*args, **kw):
        raise AssertionError("the run started before --out was checked")

    monkeypatch.setattr(crlb.vehicular, "run", refuse)
    existing = tmp_path / "metrics.json"
    existing.write_text("{}")
    for out, what in ((existing, "is a file, not a directory"),
                      (existing / "sub", "cannot be created")):  # fmt: skip
        code, stdout, err = run(capsys, "simulate", "--steps", "12", "--out", str(out))
        assert code == 1 and stdout == "" and f"--out {out}: " in err and what in err
    assert existing.read_text() == "{}"
