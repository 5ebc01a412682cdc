"""crlb.cli._gnss: sky and skyplot."""

import json

import pytest

from . import run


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
