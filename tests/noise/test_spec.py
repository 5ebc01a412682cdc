"""crlb.noise._spec: noise models from mappings and files.

The location key is ``loc`` (``mean`` deprecated); errors name the key path and
the file in the message and as fields.
"""

from __future__ import annotations

import pytest

from crlb.errors import InvalidParameterError
from crlb.noise import ExGaussian, Gaussian, Mixture, Uniform, load_noise_file, noise_from_spec

G1 = {"type": "gaussian", "sigma": 1.0}
EXG = {"type": "exgaussian", "sigma": 1.0, "tau": 5.0}


def test_specs_build_the_models():
    assert noise_from_spec(G1) == Gaussian(1.0)
    assert noise_from_spec(EXG) == ExGaussian(1.0, tau=5.0)
    m = noise_from_spec({"type": "los_nlos", "alpha": 0.3, "los": G1, "nlos": EXG})
    assert isinstance(m, Mixture) and m.weights == pytest.approx((0.3, 0.7), abs=0.0)
    m = noise_from_spec({"type": "mixture", "weights": [0.5, 0.5], "components": [G1, EXG]})
    assert isinstance(m, Mixture) and len(m.components) == 2


@pytest.mark.parametrize(
    "spec, message, param",
    [
        ([1], "noise: expected a table", "noise"),
        ({"type": "gauss"}, "noise.type: unknown noise type 'gauss'", "noise.type"),
        ({"type": "gaussian"}, r"noise: gaussian needs key\(s\) sigma", "noise"),
        ({**G1, "x": 1}, r"noise: unknown key\(s\) x for gaussian", "noise"),
        ({**G1, "sigma": -1.0}, "noise: Gaussian: sigma must be > 0", "noise.sigma"),
        ({**EXG, "loc": "a"}, "noise: ExGaussian: loc must be a real number", "noise.loc"),
        (
            {"type": "los_nlos", "alpha": 2.0, "los": G1, "nlos": EXG},
            r"noise: los_nlos: alpha must be in \[0, 1\]",
            "noise.alpha",
        ),
        (
            {"type": "los_nlos", "alpha": 0.5, "los": G1, "nlos": {**EXG, "sigma": 0.0}},
            "noise.nlos: ExGaussian: sigma must be > 0",
            "noise.nlos.sigma",
        ),
        (
            {"type": "mixture", "weights": [0.5, 0.5], "components": [G1, {"type": "x"}]},
            r"noise.components\[1\].type: unknown noise type 'x'",
            "noise.components[1].type",
        ),
        (
            {"type": "mixture", "weights": [0.5, 0.5], "components": G1},
            "noise.components: expected a list",
            "noise.components",
        ),
        (
            {"type": "mixture", "weights": [1.5, -0.5], "components": [G1, G1]},
            r"noise: Mixture: weights\[0\] must be in \[0, 1\]",
            "noise.weights[0]",
        ),
    ],
)
def test_spec_errors_name_the_key_path_in_message_and_param(spec, message, param):
    with pytest.raises(InvalidParameterError, match=f"^{message}") as e:
        noise_from_spec(spec)
    assert e.value.param == param and e.value.path is None


def test_a_file_error_names_the_file_and_the_key_path(tmp_path):
    f = tmp_path / "noise.toml"
    f.write_text(
        '[veh]\ntype = "los_nlos"\nalpha = 0.5\nlos = { type = "gaussian", sigma = 1.0 }\n'
        'nlos = { type = "exgaussian", sigma = -1.0, tau = 5.0 }\n'
    )
    with pytest.raises(InvalidParameterError, match=r"noise\.toml: veh\.nlos: ExGaussian: sig"):
        load_noise_file(f)
    with pytest.raises(InvalidParameterError) as e:
        load_noise_file(f)
    assert (e.value.param, e.value.path) == ("veh.nlos.sigma", str(f))


def test_file_syntax_errors_carry_path_line_and_column(tmp_path):
    f = tmp_path / "noise.json"
    f.write_text('{"veh":\n  {"type": }}')
    with pytest.raises(
        InvalidParameterError, match=r"noise\.json: line 2 column 12: Expecting"
    ) as e:
        load_noise_file(f)
    assert (e.value.path, e.value.line, e.value.column) == (str(f), 2, 12)
    t = tmp_path / "noise.toml"
    t.write_text("a = = 1\n")
    with pytest.raises(InvalidParameterError, match=r"noise\.toml: ") as e:
        load_noise_file(t)
    assert e.value.path == str(t)
    with pytest.raises(InvalidParameterError, match=r"nope\.toml: no such file") as e:
        load_noise_file(tmp_path / "nope.toml")
    assert e.value.path == str(tmp_path / "nope.toml")
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    with pytest.raises(InvalidParameterError, match="expected a table of link classes") as e:
        load_noise_file(empty)
    assert e.value.path == str(empty)


def test_loc_is_the_location_key_of_every_type() -> None:
    assert noise_from_spec({"type": "gaussian", "sigma": 2.0, "loc": 1.0}) == Gaussian(2.0, loc=1.0)
    spec = {"type": "exgaussian", "sigma": 1.0, "tau": 5.0, "loc": -1.0}
    assert noise_from_spec(spec) == ExGaussian(1.0, tau=5.0, loc=-1.0)
    assert noise_from_spec({"type": "uniform", "low": 0.0, "high": 2.0}) == Uniform(0.0, high=2.0)
    mix = {
        "type": "mixture",
        "weights": [0.5, 0.5],
        "components": [{"type": "gaussian", "sigma": 1}] * 2,
    }
    assert noise_from_spec(mix) == Mixture([Gaussian(1.0)] * 2, weights=[0.5, 0.5])


def test_mean_is_a_deprecated_alias_of_loc(tmp_path) -> None:
    path = tmp_path / "noise.toml"
    path.write_text('[veh]\ntype = "gaussian"\nsigma = 1.0\nmean = 3.0\n')
    with pytest.warns(
        FutureWarning, match=r"veh\.mean: the key 'mean' of a gaussian is deprecated"
    ):
        models = load_noise_file(path)
    assert models == {"veh": Gaussian(1.0, loc=3.0)}


def test_mean_and_loc_together_are_refused() -> None:
    spec = {"type": "los_nlos", "alpha": 0.5, "los": {"type": "gaussian", "sigma": 1.0}}
    spec["nlos"] = {"type": "gaussian", "sigma": 1.0, "mean": 1.0, "loc": 1.0}
    with pytest.raises(InvalidParameterError, match=r"noise\.nlos: give loc .*not both"):
        noise_from_spec(spec)


def test_mean_is_not_a_key_of_the_exgaussian() -> None:
    with pytest.raises(InvalidParameterError, match=r"unknown key\(s\) mean for exgaussian"):
        noise_from_spec({"type": "exgaussian", "sigma": 1.0, "tau": 1.0, "mean": 0.0})


# ------------------------------------------------------------------ one rule for types (issue 11)


@pytest.mark.parametrize(
    "spec, message, param",
    [
        ({"type": ["gaussian"]}, r"noise\.type: unknown noise type \['gaussian'\]", "noise.type"),
        ({"type": {"a": 1}}, r"noise\.type: unknown noise type", "noise.type"),
        ({**G1, "sigma": "1.5"}, "noise: Gaussian: sigma must be a real number", "noise.sigma"),
        ({**G1, "sigma": True}, "noise: Gaussian: sigma must be a real number", "noise.sigma"),
        ({**EXG, "tau": None}, "noise: ExGaussian: tau must be a real number", "noise.tau"),
        (
            {"type": "los_nlos", "alpha": "0.5", "los": G1, "nlos": EXG},
            "noise: los_nlos: alpha must be a real number",
            "noise.alpha",
        ),
        ({**G1, 3: 1}, r"noise: unknown key\(s\) 3 for gaussian", "noise"),
        ({**G1, "x" * 5000: 1}, r"noise: unknown key\(s\) 'xxx.*' \(5000 characters\)", "noise"),
    ],
)
def test_numbers_are_numbers_and_types_are_strings(spec, message, param):
    with pytest.raises(InvalidParameterError, match=f"^{message}") as e:
        noise_from_spec(spec)
    assert e.value.param == param


def test_nesting_is_limited():
    spec = G1
    for _ in range(16):
        spec = {"type": "los_nlos", "alpha": 0.5, "los": spec, "nlos": G1}
    with pytest.raises(InvalidParameterError, match="nested more than 16 levels deep"):
        noise_from_spec(spec)
    assert isinstance(noise_from_spec(spec["los"]), Mixture)  # 15 levels: fine


@pytest.mark.parametrize(
    "name, content, match",
    [
        ("noise.toml", b"\x00\xff\xfe[veh]", "not UTF-8 text"),
        ("noise.json", '{"veh": {"type": "gaussian", "note": "caf\xe9"}}'.encode("latin-1"),
         r"line 1 column 42: not UTF-8"),
        ("noise.json", b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
        ("noise.json", b'{"veh": {"type": "gaussian", "sigma": 1, "sigma": 2}}', "appears twice"),
        ("noise.toml", b"[veh]\ntype = 'gaussian'\nsigma = " + b"1" * 5000, "more than 4300 dig"),
        ("noise.json", b"[1, 2]", r"expected a table of link classes, got \[1, 2\]"),
    ],
)  # fmt: skip
def test_malformed_noise_files(tmp_path, name, content, match):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(InvalidParameterError, match=match) as e:
        load_noise_file(path)
    assert e.value.path == str(path) and str(e.value).startswith(str(path))


def test_a_noise_file_that_is_a_directory(tmp_path):
    with pytest.raises(InvalidParameterError, match="is a directory, not a file") as e:
        load_noise_file(tmp_path)
    assert e.value.path == str(tmp_path)
