"""crlb.cli._scaling: `crlb scaling {anchors,agents}` prints what law_study computes."""

import json
import math

import numpy as np
import pytest

from crlb.cli import main
from crlb.information import fisher_information
from crlb.noise import ExGaussian, Gaussian, los_nlos
from crlb.scaling import law_study, rho_disk, rho_square, rho_torus

from . import run

SMALL = ["--agents", "8", "--anchors", "3", "--size", "1", "--deployments", "12", "--workers", "1"]


def test_anchors_json_equals_the_library_summary(capsys):
    code, out, _ = run(
        capsys, "scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "40", "10",
        "--torus", "--seed", "3", "--json",
    )  # fmt: skip
    assert code == 0
    d = json.loads(out)
    g = fisher_information(los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=5.0)))  # the defaults
    assert d["g"] == pytest.approx(g, rel=1e-12) and d["levels"] == [10, 40]  # sorted
    assert d["rho"] == rho_torus(0.5, 1.0) and d["rho_kind"] == "torus"
    case = {"n_agents": 8, "n_anchors": 3, "radius": 0.5, "size": 1.0, "torus": True}
    (t,) = law_study("anchors", [case], [10, 40], n_deployments=12, seed=3, workers=1)
    s = t.summary(rho_torus(0.5, 1.0), g)
    for i, row in enumerate(d["rows"]):
        assert row["exact_mean"] == s.exact_mean[i] and row["exact_se"] == s.exact_se[i]
        assert row["law"] == s.law_mean[i] and row["law_rel_gap"] == s.rel_gap[i]
        assert row["skipped"] == s.n_skipped == d["skipped"]
    # traces scale as 1/g: the unit-g exact mean times 1/g
    assert d["rows"][0]["exact_mean"] == pytest.approx(np.nanmean(t.exact[:, 0]) / g, rel=1e-12)
    assert d["law_applicable"] and "corollary" not in d["rows"][0]


def test_anchors_text_table(capsys):
    code, out, _ = run(capsys, "scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "10")
    assert code == 0
    assert "Theorem 2 (anchors): N = 8 agents, M = 3 anchors" in out
    assert "exact Tr(F~^-1) [m^2]" in out and "law [m^2]" in out and "skipped" in out
    assert f"rho = {rho_square(0.5, 1.0):.4g} (square)" in out


def test_agents_finite_radius_reports_the_condition(capsys):
    """K = rho (N + M) < N + 1 at R = 0.3: Theorem 3 does not apply, the corollary does."""
    code, out, _ = run(
        capsys, "scaling", "agents", *SMALL, "--radius", "0.45", "--new", "5", "20", "--torus",
        "--json",
    )  # fmt: skip
    assert code == 0
    d = json.loads(out)
    cond = d["law_not_applicable"]
    assert not d["law_applicable"] and cond["condition"] == "rho (N + M) >= N + 1"
    assert cond["K"] == pytest.approx(rho_torus(0.45, 1.0) * 11) and cond["K"] < 9
    assert all("corollary" in r and "law" not in r for r in d["rows"])
    code, out, _ = run(capsys, "scaling", "agents", *SMALL, "--radius", "0.45", "--new", "5")
    assert "Theorem 3 does not apply" in out and "corollary [m^2]" in out


def test_agents_full_connectivity_law_and_corollary(capsys):
    code, out, _ = run(
        capsys, "scaling", "agents", *SMALL, "--radius", "inf", "--new", "50", "--sigma", "2",
        "--alpha", "1", "--json",
    )  # fmt: skip
    assert code == 0
    d = json.loads(out)
    assert d["law_applicable"] and d["rho"] == 1.0 and d["g"] == pytest.approx(0.25, rel=1e-12)
    (t,) = law_study(
        "agents", [{"n_agents": 8, "n_anchors": 3, "radius": math.inf, "size": 1.0}], [50],
        n_deployments=12, workers=1,
    )  # fmt: skip
    row = d["rows"][0]
    assert row["law"] == t.summary(1.0, 0.25).law_mean[0]
    assert row["corollary"] == t.summary(1.0, 0.25, kind="corollary").law_mean[0]
    assert row["corollary"] < row["exact_mean"]  # the corollary drops the 1 1^T coupling


@pytest.mark.parametrize(
    "choice, expected",
    [("disk", rho_disk(0.5, 1.0)), ("torus", rho_torus(0.5, 1.0)), ("0.3", 0.3)],
)
def test_rho_choices(capsys, choice, expected):
    code, out, _ = run(
        capsys, "scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "10", "--rho", choice,
        "--json",
    )  # fmt: skip
    assert code == 0 and json.loads(out)["rho"] == pytest.approx(expected, rel=1e-15)


def test_store_resumes_with_the_same_output(capsys, tmp_path):
    argv = ["scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "10", "--json"]
    code, first, _ = run(capsys, *argv, "--store", str(tmp_path / "s"))
    code2, again, _ = run(capsys, *argv, "--store", str(tmp_path / "s"))
    assert code == code2 == 0 and first == again
    assert (tmp_path / "s" / "result.nc").exists()


def test_errors(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "10", "--rho", "pi"])
    assert exc.value.code == 2
    assert "must be one of auto, disk, square, torus" in capsys.readouterr().err
    code, _, err = run(capsys, "scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "10",
                       "--rho", "2")  # fmt: skip
    assert code == 1 and "--rho must be a probability in (0, 1]" in err
    code, _, err = run(capsys, "scaling", "anchors", *SMALL, "--radius", "0.05", "--new", "10")
    assert code == 1 and "localizable" in err  # R = 0.05: no deployment is localizable
    code, _, err = run(capsys, "scaling", "anchors", *SMALL, "--radius", "-1", "--new", "10")
    assert code == 1 and "radius must be > 0" in err


def test_levels_that_cannot_fit_in_memory_are_refused_before_the_work(capsys, tmp_path):
    code, _, err = run(
        capsys, "scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "1000000000"
    )
    assert code == 1 and "--new 1000000000: one deployment would need about 32 GB" in err
    (tmp_path / "file").write_text("x")
    code, _, err = run(
        capsys, "scaling", "anchors", *SMALL, "--radius", "0.5", "--new", "4",
        "--store", str(tmp_path / "file" / "s"),
    )  # fmt: skip
    assert code == 1 and "--store" in err and "cannot be created" in err
