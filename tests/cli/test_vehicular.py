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
