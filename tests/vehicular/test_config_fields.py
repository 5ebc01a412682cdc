"""Configuration errors of crlb.vehicular carry the key path and file as fields (not only text)."""

from __future__ import annotations

import pytest

from crlb.errors import InvalidParameterError
from crlb.vehicular import Scenario, config_from_mapping, load_config, scenario_from_mapping

BAD_ALMANAC = (
    "******** Week 38 almanac for PRN-01 ********\nID: 01\nHealth: 000\nEccentricity: 0.12.3E-002\n"
)


def fields(exc) -> dict:
    return {k: v for k, v in exc.fields.items() if v is not None}


@pytest.mark.parametrize(
    "scenario, key",
    [
        ({"alpha": 1.5}, "alpha"),
        ({"sigma_r": 0.0}, "sigma_r"),
        ({"los_persistence": 1.0}, "los_persistence"),
        ({"lane_directions": [1]}, "lane_directions"),
        ({"mask_deg": [80, 10]}, "mask_deg"),
        ({"constellation": "glonass"}, "constellation"),
        ({"sigma_rr": 2.0}, "sigma_rr"),
    ],
)
def test_scenario_errors_name_the_key_path(scenario, key):
    with pytest.raises(InvalidParameterError, match=f"^config: scenario\\.{key}[ :]") as e:
        config_from_mapping({"scenario": scenario})
    assert fields(e.value) == {"param": f"scenario.{key}"}


def test_an_error_of_no_single_setting_names_the_table():
    with pytest.raises(InvalidParameterError, match=r"^config: scenario: the scenario needs") as e:
        config_from_mapping({"scenario": {"n_lanes": 1, "vehicles_per_lane": 1}})
    assert fields(e.value) == {"param": "scenario"}


def test_filter_and_top_level_errors_name_the_key():
    with pytest.raises(InvalidParameterError, match=r"^config: filter\.n_particles must") as e:
        config_from_mapping({"filter": {"n_particles": 1}})
    assert e.value.param == "filter.n_particles"
    with pytest.raises(InvalidParameterError, match=r"^config: filter\.use_neighbour_cov") as e:
        config_from_mapping({"filter": {"use_neighbour_covariance": 3}})
    assert e.value.param == "filter.use_neighbour_covariance"
    with pytest.raises(InvalidParameterError, match=r"^config: unknown key 'sed'") as e:
        config_from_mapping({"sed": 1})
    assert e.value.param == "sed"


def test_scenario_from_mapping_names_the_field():
    with pytest.raises(InvalidParameterError, match=r"^scenario\.tau must be > 0") as e:
        scenario_from_mapping({"tau": -1.0})
    assert e.value.param == "scenario.tau"


def test_a_malformed_almanac_keeps_its_file_and_line(tmp_path):
    alm = tmp_path / "bad.alm"
    alm.write_text(BAD_ALMANAC)
    with pytest.raises(InvalidParameterError, match=r"^constellation: .*bad\.alm, line 4") as e:
        Scenario(constellation=str(alm))
    assert fields(e.value) == {"param": "constellation", "path": str(alm), "line": 4}
    cfg = tmp_path / "run.toml"
    cfg.write_text(f'[scenario]\nconstellation = "{alm}"\n')
    with pytest.raises(InvalidParameterError, match=r"run\.toml: scenario\.constellation: ") as e:
        load_config(cfg)
    assert fields(e.value) == {"param": "scenario.constellation", "path": str(alm), "line": 4}


def test_load_config_names_the_file(tmp_path):
    cfg = tmp_path / "run.toml"
    cfg.write_text("[scenario]\nalpha = 2\n")
    with pytest.raises(InvalidParameterError, match=r"run\.toml: scenario\.alpha must be") as e:
        load_config(cfg)
    assert fields(e.value) == {"param": "scenario.alpha", "path": str(cfg)}
    bad = tmp_path / "run.json"
    bad.write_text('{"scenario":\n  {"alpha": }}')
    with pytest.raises(InvalidParameterError, match=r"run\.json: line 2 column 13: Expecting") as e:
        load_config(bad)
    assert fields(e.value) == {"path": str(bad), "line": 2, "column": 13}
    with pytest.raises(InvalidParameterError, match=r"nope\.toml: no such file") as e:
        load_config(tmp_path / "nope.toml")
    assert fields(e.value) == {"path": str(tmp_path / "nope.toml")}
