"""crlb.cli._fit: ``g --fit`` and ``bound --noise-fit`` against the library."""

import json

import numpy as np
import pytest

import crlb
from crlb.noise import ExGaussian, Gaussian, fit_los_nlos, fit_noise, los_nlos

from . import run

TRUTH = los_nlos(0.7, Gaussian(0.3, loc=0.1), ExGaussian(0.3, tau=1.5, loc=0.1))


@pytest.fixture(scope="module")
def errors():
    return TRUTH.sample(800, rng=3)


@pytest.fixture
def csv(tmp_path, errors):
    path = tmp_path / "errors.csv"
    np.savetxt(path, errors, fmt="%.17g", header="error_m", comments="")
    return path


def test_g_fit_prints_the_fit_and_the_table(csv, errors, capsys):
    code, out, _ = run(capsys, "g", "--fit", str(csv))
    assert code == 0
    assert "los_nlos: LOS Gaussian + NLOS ex-Gaussian" in out and "models by BIC" in out
    assert "g = " in out and "95% interval" in out
    code, out, _ = run(capsys, "g", "--fit", str(csv), "--json")
    data = json.loads(out)
    fit = fit_los_nlos(errors)
    assert data["fit"]["g"] == pytest.approx(fit.g, rel=1e-12)
    assert data["fit"]["g_interval"] == pytest.approx(fit.g_interval.tolist(), rel=1e-12)
    assert data["comparison"]["best"] == "los_nlos"


def test_g_fit_uses_a_label_column(tmp_path, capsys):
    gen = np.random.default_rng(4)
    labels = gen.random(400) < 0.6
    x = np.where(
        labels, gen.normal(0.0, 0.3, 400), gen.normal(0.0, 0.3, 400) + gen.exponential(1.5, 400)
    )
    path = tmp_path / "labelled.csv"
    path.write_text(
        "error,los\n"
        + "".join(f"{float(v)!r},{'los' if l else 'nlos'}\n" for v, l in zip(x, labels))
    )
    code, out, _ = run(capsys, "g", "--fit", str(path), "--json")
    assert code == 0
    data = json.loads(out)
    assert data["fit"]["labelled"] and data["fit"]["g"] == pytest.approx(
        fit_los_nlos(x, labels).g, rel=1e-12
    )


def test_g_fit_model_choice_and_bootstrap(csv, errors, capsys):
    code, out, _ = run(capsys, "g", "--fit", str(csv), "--fit-model", "gaussian", "--fit-loc", "0",
                       "--bootstrap", "30", "--seed", "5", "--json")  # fmt: skip
    assert code == 0
    fit = json.loads(out)["fit"]
    ref = fit_noise(errors, "gaussian", loc=0.0, intervals="bootstrap", n_bootstrap=30, rng=5)
    assert fit["family"] == "gaussian" and fit["interval_method"] == "bootstrap"
    assert fit["params"]["sigma"]["interval"] == pytest.approx(ref.interval[0].tolist())


def test_g_fit_on_gaussian_errors_suggests_another_model(tmp_path, capsys):
    path = tmp_path / "gauss.csv"
    from scipy import stats

    np.savetxt(path, stats.norm.ppf((np.arange(500) + 0.5) / 500))
    code, _, err = run(capsys, "g", "--fit", str(path))
    assert code == 1 and "Traceback" not in err
    assert "--fit-model gaussian" in err or "--fit-model exgaussian" in err
    code, out, _ = run(capsys, "g", "--fit", str(path), "--fit-model", "best", "--json")
    assert code == 0 and json.loads(out)["fit"]["family"] == "gaussian"


def test_g_fit_malformed_csv_names_the_line(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("error_m\n0.1\n0.2\nabc\n")
    code, _, err = run(capsys, "g", "--fit", str(path))
    assert code == 1 and "line 4" in err and "'abc' is not a finite number" in err


def test_bound_noise_fit_equals_the_library(tmp_path, csv, errors, capsys):
    G = crlb.random_network(10, 5, radius=60.0, size=100.0, rng=1)
    net = tmp_path / "net.json"
    crlb.write_network(G, net)
    code, out, _ = run(capsys, "bound", str(net), "--noise-fit", str(csv), "--json")
    assert code == 0
    data = json.loads(out)
    ref = crlb.network_bounds(G, fit_los_nlos(errors).model)
    assert data["rmse"] == pytest.approx(ref.rmse.tolist(), rel=1e-12)
    assert data["noise_fit"]["all"]["family"] == "los_nlos"
    code, out, _ = run(capsys, "bound", str(net), "--noise-fit", str(csv))
    assert out.startswith("noise fitted to") and "RMSE bound" in out


def test_bound_noise_fit_per_link_class(tmp_path, csv, errors, capsys):
    G = crlb.random_network(10, 5, radius=60.0, size=100.0, rng=1)
    for i, (*_, d) in enumerate(G.edges(data=True)):
        d["link_class"] = "uwb" if i % 2 else "wifi"
    net = tmp_path / "net.json"
    crlb.write_network(G, net)
    wide = tmp_path / "wifi.csv"
    np.savetxt(wide, Gaussian(2.0).sample(300, rng=2))
    code, out, _ = run(capsys, "bound", str(net), "--noise-fit", f"wifi={wide}",
                       "--noise-fit", str(csv), "--fit-model", "best", "--json")  # fmt: skip
    assert code == 0
    data = json.loads(out)
    assert set(data["noise_fit"]) == {"wifi", "uwb"}
    assert data["noise_fit"]["wifi"]["family"] == "gaussian"
    noise = {
        "wifi": fit_noise(np.loadtxt(wide), "gaussian").model,
        "uwb": fit_los_nlos(errors).model,
    }
    ref = crlb.network_bounds(G, noise)
    assert data["rmse"] == pytest.approx(ref.rmse.tolist(), rel=1e-12)
    code, _, err = run(capsys, "bound", str(net), "--noise-fit", f"wifi={wide}",
                       "--fit-model", "gaussian")  # fmt: skip
    assert code == 1 and "'uwb'" in err  # a class without a model


def test_bound_noise_fit_conflicts(tmp_path, csv, capsys):
    G = crlb.random_network(6, 4, radius=80.0, size=100.0, rng=1)
    net = tmp_path / "net.json"
    crlb.write_network(G, net)
    noise = tmp_path / "noise.toml"
    noise.write_text('[default]\ntype = "gaussian"\nsigma = 2.0\n')
    code, _, err = run(
        capsys, "bound", str(net), "--noise-fit", str(csv), "--noise-file", str(noise)
    )
    assert code == 1 and "use one" in err
    code, _, err = run(capsys, "bound", str(net), "--noise-fit", str(csv), "--noise-fit", str(csv))
    assert code == 1 and "2 files without a class" in err
    code, _, err = run(capsys, "bound", str(net), "--noise-fit", f"={csv}")
    assert code == 1 and "CLASS=CSV" in err


def test_bound_noise_fit_refuses_a_class_the_network_lacks(tmp_path, csv, capsys):
    G = crlb.random_network(10, 5, radius=60.0, size=100.0, rng=1)
    net = tmp_path / "net.json"
    crlb.write_network(G, net)
    code, _, err = run(capsys, "bound", str(net), "--noise-fit", f"UWB={csv}", "--noise-fit",
                       str(csv))  # fmt: skip
    assert code == 1 and "no link_class 'UWB' (its classes: 'default')" in err


def test_g_fit_unreadable_files_are_named(tmp_path, capsys):
    missing = tmp_path / "missing.csv"
    code, _, err = run(capsys, "g", "--fit", str(missing))
    assert code == 1 and f"{missing}: no such file" in err and "Traceback" not in err
    latin = tmp_path / "latin1.csv"
    latin.write_bytes(b"error_m\n0.1\n\xb5\n")
    code, _, err = run(capsys, "g", "--fit", str(latin))
    assert code == 1 and f"{latin}: line 3 column 1: not UTF-8" in err
