"""Run configuration files: read through crlb._lib.files, values by crlb's one rule for types."""

from __future__ import annotations

import pytest

from crlb.errors import InvalidParameterError
from crlb.vehicular import Scenario, config_from_mapping, load_config


def write(tmp_path, name: str, content: bytes | str):
    path = tmp_path / name
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    return path


@pytest.mark.parametrize(
    "name, content, match, line",
    [
        ("run.toml", b"seed = 1\n\xe9 = 2\n", r"line 2 column 1: not UTF-8 text", 2),
        ("run.yaml", b"\x89PNG\r\n", "not UTF-8 text", 1),
        ("run.json", "[" * 100_000 + "]" * 100_000, "nested too deeply", None),
        ("run.yaml", "a: " + "[" * 5000 + "]" * 5000, "nested too deeply", None),
        ("run.yaml", "seed: 1\nseed: 2\n", r"line 2 column 1: the key 'seed' appears twice", 2),
        ("run.json", '{"seed": 1, "seed": 2}', "the key 'seed' appears twice", None),
        ("run.yaml", "scenario: &s {alpha: 0.5}\nfilter: *s\n", "aliases", 2),
        ("run.ini", "seed = 1", r"unknown configuration format '\.ini'", None),
    ],
)
def test_malformed_configuration_files(tmp_path, name, content, match, line):
    path = write(tmp_path, name, content)
    with pytest.raises(InvalidParameterError, match=match) as e:
        load_config(path)
    assert (e.value.path, e.value.line) == (str(path), line)


def test_yaml_object_tags_execute_nothing(tmp_path):
    marker = tmp_path / "pwned"
    payloads = [
        f'seed: !!python/object/apply:os.system ["touch {marker}"]\n',
        f'!!python/object/apply:subprocess.check_call [["touch", "{marker}"]]\n',
        "scenario: !!python/object/new:crlb.vehicular.Scenario {}\n",
    ]
    for i, text in enumerate(payloads):
        path = write(tmp_path, f"evil{i}.yaml", text)
        with pytest.raises(InvalidParameterError, match="could not determine a constructor"):
            load_config(path)
    assert not marker.exists()


@pytest.mark.parametrize(
    "spec, key",
    [
        ({"baseline": 1}, "baseline"),
        ({"bounds": "true"}, "bounds"),
        ({"progress": 0}, "progress"),
        ({"seed": 1.0}, "seed"),
        ({"seed": True}, "seed"),
        ({"burn_in": 2.0}, "burn_in"),
        ({"scenario": {"sigma_r": "2"}}, "scenario.sigma_r"),
        ({"scenario": {"alpha": True}}, "scenario.alpha"),
        ({"scenario": {"n_steps": 5.0}}, "scenario.n_steps"),
        ({"scenario": {"lane_directions": [True, -1, 1, -1]}}, "scenario.lane_directions"),
        ({"scenario": {"mask_deg": ["55", 85]}}, "scenario.mask_deg"),
        ({"scenario": {"mask_deg": [True, 85]}}, "scenario.mask_deg"),
        ({"filter": {"use_neighbour_covariance": 1}}, "filter.use_neighbour_covariance"),
        ({"filter": {"n_particles": "100"}}, "filter.n_particles"),
    ],
)
def test_flags_are_booleans_and_numbers_are_numbers(spec, key):
    with pytest.raises(InvalidParameterError) as e:
        config_from_mapping(spec)
    assert e.value.param == key


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("lat", 100.0, r"lat must be in \[-90, 90\] \[deg\], got 100\.0"),
        ("lat", float("nan"), "lat must be finite"),
        ("lon", 400.0, r"lon must be in \[-180, 360\)"),
        ("lon", -181.0, r"lon must be in \[-180, 360\)"),
        ("mask_deg", (-100.0, 200.0), r"mask_deg must be in \[-90, 90\]"),
        ("mask_deg", (80.0, 10.0), "mask_deg must satisfy low <= high"),
        ("mask_deg", (10.0,), r"mask_deg must be two angles \(low, high\)"),
        ("constellation", "gps\x00", "is neither 'gps', 'galileo' nor an almanac file"),
        ("constellation", "x" * 5000, r"'xxx.*' \(5000 characters\) is neither"),
    ],
)
def test_impossible_scenarios_are_refused(field, value, match):
    with pytest.raises(InvalidParameterError, match=match) as e:
        Scenario(**{field: value})
    assert e.value.param == field
    assert len(str(e.value)) < 300


def test_the_valid_ends_of_the_ranges_are_accepted():
    sc = Scenario(lat=-90.0, lon=359.9, mask_deg=(-90.0, 90.0))
    assert (sc.lat, sc.lon, sc.mask_deg) == (-90.0, 359.9, (-90.0, 90.0))
    assert Scenario(lon=-180.0, mask_deg=(30.0, 30.0)).mask_deg == (30.0, 30.0)


def test_an_empty_almanac_is_not_a_constellation():
    from crlb.gnss import gps_nominal

    empty = gps_nominal().select([False] * 24)
    with pytest.raises(InvalidParameterError, match="has no satellite") as e:
        Scenario(constellation=empty)
    assert e.value.param == "constellation"


def test_yaml_numbers_without_a_point_are_strings_and_refused(tmp_path):
    """PyYAML reads 1e3 as a string (YAML 1.1): a clear error, not a silent conversion."""
    path = write(tmp_path, "run.yaml", "scenario:\n  radius: 1e3\n")
    with pytest.raises(InvalidParameterError, match="radius must be a real number") as e:
        load_config(path)
    assert e.value.param == "scenario.radius"
    path = write(tmp_path, "run.yaml", "scenario:\n  radius: 1.0e+3\n")
    assert load_config(path).scenario.radius == 1000.0
