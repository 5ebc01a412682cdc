"""The crlb command line: subcommands, --json output, and errors without tracebacks."""

import json

import pytest

from crlb import random_network, write_network
from crlb.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_help_and_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    assert "bound" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["--version"])
    assert "crlb" in capsys.readouterr().out
    assert main([]) == 2


def test_g_json_matches_library(capsys):
    from crlb import ExGaussian, Gaussian, fisher_information, los_nlos

    code, out, _ = run(capsys, "g", "--alpha", "0.2", "0.8", "--sigma", "2", "--tau", "3", "--json")
    assert code == 0
    rows = json.loads(out)["rows"]
    expected = fisher_information(los_nlos(0.2, Gaussian(2.0), ExGaussian(2.0, tau=3.0)))
    assert rows[0]["g"] == pytest.approx(expected, rel=1e-12)
    assert [r["alpha"] for r in rows] == [0.2, 0.8]


def test_g_rejects_bad_alpha(capsys):
    code, _, err = run(capsys, "g", "--alpha", "1.5")
    assert code == 1 and "alpha" in err and "Traceback" not in err


def test_bound_on_a_user_file(tmp_path, capsys):
    G = random_network(30, 6, radius=40.0, size=100.0, rng=8)
    path = tmp_path / "net.json"
    write_network(G, path)
    code, out, _ = run(capsys, "bound", str(path), "--allow-singular", "--json")
    assert code == 0
    data = json.loads(out)
    assert len(data["rmse"]) == 30 and data["agents"] == list(range(30))
    code, out, _ = run(capsys, "bound", str(path), "--allow-singular")
    assert "RMSE bound" in out and "30 agents" in out


def test_bound_noise_file(tmp_path, capsys):
    G = random_network(10, 5, radius=80.0, size=100.0, rng=1)
    for *_, d in G.edges(data=True):
        d["link_class"] = "veh"
    net = tmp_path / "net.json"
    write_network(G, net)
    noise = tmp_path / "noise.toml"
    noise.write_text('[veh]\ntype = "gaussian"\nsigma = 2.0\n')
    code, out, _ = run(capsys, "bound", str(net), "--noise-file", str(noise), "--json")
    assert code == 0 and len(json.loads(out)["rmse"]) == 10
    bad = tmp_path / "bad.toml"
    bad.write_text('[veh]\ntype = "gaussian"\nsigma = 2.0\nsigmaa = 1\n')
    code, _, err = run(capsys, "bound", str(net), "--noise-file", str(bad))
    assert code == 1 and "unknown key(s) sigmaa" in err


def test_bound_reports_unlocalizable_agents(tmp_path, capsys):
    G = random_network(5, 0, radius=200.0, size=100.0, rng=1)
    path = tmp_path / "net.json"
    write_network(G, path)
    code, _, err = run(capsys, "bound", str(path))
    assert code == 1 and "cannot be localized" in err


def test_demo_runs(capsys):
    code, out, _ = run(capsys, "demo", "--json")
    assert code == 0 and len(json.loads(out)["g"]) == 6


def test_sky_nominal_and_real_almanac(capsys):
    code, out, _ = run(capsys, "sky", "--json")
    data = json.loads(out)
    assert (
        code == 0
        and data["week"] == 1654
        and data["mean_visible_with_mask"] == pytest.approx(0.48, abs=0.01)
    )
    assert data["dop"]["pdop"] ** 2 == pytest.approx(
        data["dop"]["hdop"] ** 2 + data["dop"]["vdop"] ** 2
    )
    alm = "/work/shared/almanacs/gps_yuma_2020-01-01.alm"
    if not __import__("os").path.exists(alm):
        pytest.skip("shared almanacs not available")
    code, out, _ = run(capsys, "sky", "--almanac", alm, "--week-rollover", "2", "--json")
    assert code == 0 and json.loads(out)["week"] == 2086


def test_sky_reports_malformed_almanac_line(tmp_path, capsys):
    bad = tmp_path / "bad.alm"
    bad.write_text(
        "******** Week 38 almanac for PRN-01 ********\nID: 01\nHealth: 000\n"
        "Eccentricity: 0.12.3E-002\n"
    )
    code, _, err = run(capsys, "sky", "--almanac", str(bad))
    assert code == 1 and "line 4" in err


def test_skyplot_writes_files(tmp_path, capsys):
    code, _, _ = run(capsys, "skyplot", str(tmp_path), "--quick")
    assert code == 0 and all(
        (tmp_path / p).stat().st_size > 0 for p in ("fig6_skyplot.png", "fig6_skyplot.pdf")
    )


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


def test_check_list_and_unknown(capsys):
    code, out, _ = run(capsys, "check", "--list")
    assert code == 0 and "check_mobile" in out
    code, _, err = run(capsys, "check", "check_nonsense")
    assert code == 1 and "unknown check" in err


@pytest.mark.parametrize("theorem", ["separation", "ins"])
def test_derive_prints_text_and_latex(capsys, tmp_path, theorem):
    code, out, _ = run(capsys, "derive", theorem, "--ascii", "--out", str(tmp_path))
    assert code == 0 and "1." in out
    code, out, _ = run(capsys, "derive", theorem, "--latex")
    assert code == 0 and "\\" in out
    assert (tmp_path / f"{theorem}.tex").exists()


def test_mobile_command(tmp_path, capsys):
    from crlb.mobile import write_mobile

    graphs = [random_network(5, 3, radius=60.0, size=100.0, rng=t) for t in range(4)]
    path = tmp_path / "mob.json"
    write_mobile(path, graphs, sigma_ins=1.0, dt=0.1)
    code, out, _ = run(capsys, "mobile", str(path), "--json")
    data = json.loads(out)
    assert code == 0 and data["n_steps"] == 4 and len(data["full"]["rmse"]) == 4
    code, out, _ = run(capsys, "mobile", str(path), "--causal-only", "--sigma-displacement", "0.5")
    assert code == 0 and "causal" in out
    code, _, err = run(capsys, "mobile", str(path), "--sigma-ins", "-1", "--dt", "0.1")
    assert code == 1 and "sigma" in err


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
