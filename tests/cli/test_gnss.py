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


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--lat", "100"], r"--lat must be in [-90, 90] [deg], got 100.0"),
        (["--lon", "400"], r"--lon must be in [-180, 360) [deg], got 400.0"),
        (["--lat", "nan"], "--lat must be finite"),
        (["--mask-range", "-100", "200"], "--mask-range must be in [-90, 90] [deg]"),
        (["--mask-range", "80", "10"], "--mask-range must satisfy low <= high"),
        (["--tow", "inf"], "--tow must be finite"),
        (["--week", "99999999999999999999"], "--week must be a GPS week in [0, 65535]"),
        (["--week-rollover", "-1", "--almanac", "x.alm"], "week_rollover must be an integer >= 0"),
    ],
)
def test_sky_refuses_impossible_receivers_masks_and_times(capsys, flags, message):
    code, out, err = run(capsys, "sky", *flags)
    assert code == 1 and out == "" and message in err and len(err.splitlines()) == 1


def test_sky_with_a_fixed_mask(capsys):
    code, out, _ = run(capsys, "sky", "--mask-range", "0", "0", "--json")
    data = json.loads(out)
    assert code == 0 and data["mean_visible_with_mask"] == len(data["visible"])


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n", "ID: 01\n" * 3, b""])
def test_sky_reports_unreadable_almanacs_on_one_line(tmp_path, capsys, content):
    path = tmp_path / "a.alm"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    code, _, err = run(capsys, "sky", "--almanac", str(path))
    assert code == 1 and err.startswith(f"crlb sky: error: {path}") and len(err.splitlines()) == 1
    code, _, err = run(capsys, "sky", "--almanac", str(tmp_path))
    assert code == 1 and "is a directory, not a file" in err
