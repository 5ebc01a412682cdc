"""crlb.cli._theory: g, bound, mobile and derive."""

import json

import pytest

from crlb import random_network, write_network

from . import run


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
