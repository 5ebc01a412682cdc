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
    from crlb.mobile_files import write_mobile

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


# ----------------------------------------------- extreme magnitudes (issue 11, class 4)


def test_g_at_extreme_magnitudes(capsys):
    """The issue's examples: OverflowError tracebacks before; now a refusal naming the float
    range where g is not a float, and the value where it is."""
    code, _, err = run(capsys, "g", "--alpha", "0.5", "--sigma", "1e300", "--tau", "5")
    assert code == 1 and "Traceback" not in err
    assert "below the smallest normal float" in err and "sigma in [7.5e-155, 6.7e153]" in err
    for argv, g in (
        (("--sigma", "1", "--tau", "1e200", "--nlos", "gaussian"), 0.5),
        (("--sigma", "1", "--tau", "1e-300"), 1.0),
        (("--sigma", "1e150", "--tau", "5"), 1e-300),
    ):
        code, out, err = run(capsys, "g", "--alpha", "0.5", *argv, "--derivative", "--json")
        assert code == 0, err
        row = json.loads(out)["rows"][0]
        assert row["g"] == pytest.approx(g, rel=1e-13)


def test_mobile_refuses_an_ins_outside_the_float_range(tmp_path, capsys):
    from crlb.mobile_files import write_mobile

    graphs = [random_network(5, 3, radius=60.0, size=100.0, rng=t) for t in range(3)]
    path = tmp_path / "mob.json"
    write_mobile(path, graphs, sigma_ins=1.0, dt=0.1)
    for value in ("1e-300", "1e300"):
        code, _, err = run(capsys, "mobile", str(path), "--sigma-displacement", value)
        assert code == 1 and "Traceback" not in err and "must be in [1e-154, 1e+153] m" in err
    code, _, err = run(capsys, "mobile", str(path), "--sigma-ins", "1e300", "--dt", "1e300")
    assert code == 1 and "sigma_ins * dt" in err


# ------------------------------------------------------------- class 6: one answer


def _far_anchor_file(tmp_path, offset, modality):
    import numpy as np

    G = random_network(40, 0, radius=0.3, size=1.0, rng=1)
    for i in range(4):
        a = 2 * np.pi * i / 4 + 0.3
        G.add_node(f"A{i}", pos=(offset * np.cos(a), offset * np.sin(a)), anchor=True)
        for k in range(40):
            G.add_edge(k, f"A{i}", modality=modality)
    path = tmp_path / f"far_{modality}_{offset:g}.json"
    write_network(G, path)
    return str(path)


@pytest.mark.parametrize(
    ("offset", "modality", "localizable", "rtol"),
    [
        (1e6, "range", True, 1e-9),
        (1e12, "range", True, 1e-9),
        (1e6, "rss", True, 1e-4),  # kappa of the scaled F ~ 3e10: agree to kappa eps
        (1e9, "rss", False, None),  # the rule: information 1e-18 of the agents' own
    ],
)
def test_bound_dense_and_sparse_agree_on_a_badly_scaled_network(
    tmp_path, capsys, offset, modality, localizable, rtol
):
    """Issue 11: anchors 1e6 m away gave finite bounds with --dense and 'cannot be
    localized' with --sparse. Both paths now apply one scale-free rule."""
    path = _far_anchor_file(tmp_path, offset, modality)
    out = {}
    for flag in ("--dense", "--sparse"):
        code, text, err = run(capsys, "bound", path, flag, "--allow-singular", "--json")
        assert code == 0, err
        out[flag] = json.loads(text)
    dense, sparse = out["--dense"], out["--sparse"]
    assert dense["localizable"] == sparse["localizable"] == [localizable] * 40
    assert dense["n_localizable"] == sparse["n_localizable"]
    if localizable:
        assert sparse["rmse"] == pytest.approx(dense["rmse"], rel=rtol)
        assert sparse["mean_rmse"] == pytest.approx(dense["mean_rmse"], rel=rtol)
    else:
        assert dense["mean_rmse"] is sparse["mean_rmse"] is None


def test_bound_text_and_json_follow_one_summary_rule(tmp_path, capsys):
    """All agents unlocalizable printed 'mean RMSE bound nan m' while the JSON said null;
    one unlocalizable agent printed the finite mean of the others: now inf (null) in both,
    with the count and, when some are localizable, the mean over those."""
    cases = {
        "none": random_network(4, 0, radius=200.0, size=100.0, rng=1),  # no anchor at all
        "one": random_network(6, 5, radius=80.0, size=100.0, rng=3),
    }
    cases["one"].add_node("lost", pos=(500.0, 500.0))  # no links
    for name, G in cases.items():
        path = tmp_path / f"{name}.json"
        write_network(G, path)
        code, text, _ = run(capsys, "bound", str(path), "--allow-singular")
        assert code == 0
        last = text.splitlines()[-1]
        code, js, _ = run(capsys, "bound", str(path), "--allow-singular", "--json")
        data = json.loads(js)
        assert "nan" not in text and "mean RMSE bound inf m, max inf m" in last
        assert data["mean_rmse"] is None and data["max_rmse"] is None and data["trace"] is None
        k = data["n_localizable"]
        assert f"{data['n_agents'] - k} not localizable" in last
        if name == "none":
            assert k == 0 and data["mean_rmse_localizable"] is None and "localizable:" not in last
        else:
            assert k == 6 and f"mean {data['mean_rmse_localizable']:.6g} m" in last
