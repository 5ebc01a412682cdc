"""Tests of crlb.gnss: the Almanac container and the YUMA reader/writer."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from crlb.errors import CrlbError, InvalidParameterError
from crlb.gnss import Almanac, AlmanacFormatError, format_yuma, read_yuma, write_yuma

from ._support import ALMANACS, needs_files

FIELDS = ("prn", "health", "e", "toa", "week", "i", "omega_dot", "sqrt_a", "omega0", "omega",
          "m0", "af0", "af1")  # fmt: skip

RECORD = """******** Week 38 almanac for PRN-01 ********
ID:                         01
Health:                     000
Eccentricity:               0.9250164032E-002
Time of Applicability(s):  503808.0000
Orbital Inclination(rad):   0.9785563052
Rate of Right Ascen(r/s):  -0.7771752296E-008
SQRT(A)  (m 1/2):           5153.594238
Right Ascen at Week(rad):  -0.5806106047E+000
Argument of Perigee(rad):   0.758720904
Mean Anom(rad):             0.2779790776E+001
Af0(s):                    -0.2508163452E-003
Af1(s/s):                  -0.1091393642E-010
week:                        38
"""


def two_records() -> list[str]:
    """Lines of a two-record file (PRN-01 and PRN-02), without line ends."""
    second = RECORD.replace("PRN-01", "PRN-02").replace("  01\n", "  02\n")
    return (RECORD + "\n" + second).splitlines()


def assert_same_elements(a: Almanac, b: Almanac) -> None:
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


# ------------------------------------------------------------------------------ real files


@needs_files
def test_real_gps_2020_values_copied_by_hand():
    path = ALMANACS / "gps_yuma_2020-01-01.alm"
    assert b"\r\n" in path.read_bytes()  # this file exercises CRLF line ends
    alm = read_yuma(path)
    assert len(alm) == 31
    assert alm.prn[0] == 1 and alm.prn[-1] == 32 and 18 not in alm.prn
    # PRN-01, copied from the text of the file
    assert alm.e[0] == 0.9250164032e-002
    assert alm.toa[0] == 503808.0
    assert alm.i[0] == 0.9785563052
    assert alm.omega_dot[0] == -0.7771752296e-008
    assert alm.sqrt_a[0] == 5153.594238
    assert alm.omega0[0] == -0.5806106047e000
    assert alm.omega[0] == 0.758720904
    assert alm.m0[0] == 0.2779790776e001
    assert alm.af0[0] == -0.2508163452e-003
    assert alm.af1[0] == -0.1091393642e-010
    assert alm.week[0] == 38
    # PRN-02 and the last record, PRN-32
    assert alm.e[1] == 0.1965904236e-001
    assert alm.e[-1] == 0.3396034241e-002
    assert alm.omega0[-1] == 0.1499550110e001
    assert alm.m0[-1] == -0.5398672361e000
    # PRN-04 is flagged unhealthy (063)
    assert alm.health[alm.prn == 4].tolist() == [63]
    assert len(alm.healthy()) == 30 and 4 not in alm.healthy().prn


@needs_files
def test_real_gps_week1011_values_copied_by_hand():
    alm = read_yuma(ALMANACS / "gps_yuma_week1011.alm")
    assert len(alm) == 31 and 4 not in alm.prn
    assert alm.e[0] == 0.8266448975e-002
    assert alm.toa[0] == 319488.0
    assert alm.omega0[0] == -0.4742011737e000
    assert alm.sqrt_a[-1] == 5153.684570
    assert alm.m0[-1] == -0.2481363353e001
    assert np.all(alm.week == 1011)


@needs_files
def test_ed259_files_values_copied_by_hand():
    gps = read_yuma(ALMANACS / "gps_nominal_ed259_week1930.alm")  # headers "PRN- 1"
    gal = read_yuma(ALMANACS / "galileo_nominal_ed259_week1930.alm")  # headers "SVID- 1"
    assert len(gps) == 24 and len(gal) == 24
    assert gps.prn.tolist() == list(range(1, 25))
    assert gps.omega0[0] == 3.2827025236e00 and gps.m0[0] == 4.1807616902e00
    assert gps.sqrt_a[0] == 5153.620087 and gps.toa[0] == 0.0
    assert gal.prn[0] == 75 and gal.prn[-1] == 98  # the ID field, not the header number
    assert gal.i[0] == 9.7738438112e-01 and gal.sqrt_a[0] == 5440.569915
    assert gal.omega0[-1] == 1.6708735061e00 and gal.m0[-1] == 2.2280873231e00
    assert np.all(gps.week == 1930) and np.all(gal.week == 1930)


@needs_files
@pytest.mark.parametrize("name", sorted(p.name for p in ALMANACS.glob("*.alm")) or ["none"])
def test_round_trip_of_real_files(tmp_path, name):
    alm = read_yuma(ALMANACS / name)
    back = read_yuma(write_yuma(alm, tmp_path / "out.alm"))
    assert_same_elements(alm, back)


# --------------------------------------------------------------------------- week numbers


def test_week_rollover_and_reference_week():
    assert read_yuma(RECORD).week[0] == 38
    assert read_yuma(RECORD, week_rollover=2).week[0] == 38 + 2048
    assert read_yuma(RECORD, reference_week=2100).week[0] == 2086
    assert read_yuma(RECORD, reference_week=1500).week[0] == 1062
    full = RECORD.replace("week:                        38", "week: 1930")
    assert read_yuma(full).week[0] == 1930  # >= 1024: already full
    assert read_yuma(full, week_rollover=1).week[0] == 1930
    with pytest.raises(AlmanacFormatError, match=r"line 14: week 1930 .*week_rollover=2"):
        read_yuma(full, week_rollover=2)
    with pytest.raises(AlmanacFormatError, match="more than 512 weeks"):
        read_yuma(full, reference_week=100)
    with pytest.raises(InvalidParameterError, match="not both"):
        read_yuma(RECORD, week_rollover=2, reference_week=2086)
    with pytest.raises(InvalidParameterError, match="week_rollover must be"):
        read_yuma(RECORD, week_rollover=-1)


def test_modulo_1024_writing_round_trips_with_rollover(tmp_path):
    alm = read_yuma(RECORD, week_rollover=2)
    path = write_yuma(alm, tmp_path / "m.alm", modulo_1024=True)
    assert "week:" in path.read_text() and " 38\n" in path.read_text()
    assert_same_elements(alm, read_yuma(path, week_rollover=2))


# ------------------------------------------------------------------------------- variants


def test_header_and_key_variants_give_the_same_elements():
    ref = read_yuma(RECORD)
    variants = [
        RECORD.replace("PRN-01", "PRN- 1"),
        RECORD.replace("PRN-01", "SVID- 1"),
        RECORD.replace("PRN-01", "prn 01"),
        RECORD.replace("Right Ascen at Week(rad):", "Right Ascen at TOA(rad):"),
        RECORD.replace("\n", "\r\n"),
        RECORD.replace("Eccentricity:    ", "  eccentricity :\t").replace(
            "0.9250164032E-002", "9.250164032e-3   "
        ),
        RECORD.replace("SQRT(A)  (m 1/2):", "SQRT(A)(m 1/2):"),
        "\n\n" + RECORD + "\n\n\n",
    ]
    for text in variants:
        assert_same_elements(ref, read_yuma(text))


def test_path_given_as_str_or_path(tmp_path):
    p = tmp_path / "a.alm"
    p.write_text(RECORD)
    assert_same_elements(read_yuma(str(p)), read_yuma(p))
    assert read_yuma(p).name == "YUMA a.alm"
    assert read_yuma(p, name="mine").name == "mine"


def test_svid_label_when_writing():
    text = format_yuma(read_yuma(RECORD), label="svid")
    assert text.startswith("******** Week 38 almanac for SVID-01 ********")
    with pytest.raises(InvalidParameterError, match="label must be"):
        format_yuma(read_yuma(RECORD), label="SV")


# ---------------------------------------------------------------------------- malformed


def check_error(lines: list[str], line: int | None, pattern: str) -> AlmanacFormatError:
    with pytest.raises(AlmanacFormatError, match=pattern) as info:
        read_yuma("\n".join(lines) + "\n")
    err = info.value
    assert err.line == line and err.source == "<text>"
    assert isinstance(err, InvalidParameterError | ValueError | CrlbError)
    if line is not None:
        assert f"<text>, line {line}:" in str(err)
    return err


def test_two_record_fixture_is_valid():
    alm = read_yuma("\n".join(two_records()))
    assert alm.prn.tolist() == [1, 2]


def test_truncated_record_names_the_last_line_and_missing_fields():
    lines = two_records()[:22]  # second record cut after 'Rate of Right Ascen'
    assert lines[-1].startswith("Rate of Right Ascen")
    check_error(lines, 22, r"record PRN-02 \(header on line 16\) ends without 'SQRT\(A\)")


def test_bad_number_names_its_line():
    lines = two_records()
    lines[18] = "Eccentricity:               0.12.3E-002"
    check_error(lines, 19, r"expected a number for 'Eccentricity', got '0.12.3E-002'")
    lines = two_records()
    lines[1] = "ID:                         1a"
    check_error(lines, 2, r"expected an integer for 'ID'")
    lines = two_records()
    lines[4] = "Time of Applicability(s):   nan"
    check_error(lines, 5, r"expected a number for 'Time of Applicability\(s\)', got 'nan'")


def test_missing_field_names_the_record():
    lines = two_records()
    del lines[11]  # 'Af0(s):' of PRN-01
    check_error(lines, 13, r"record PRN-01 \(header on line 1\) ends without 'Af0\(s\)'")


def test_missing_value():
    lines = two_records()
    lines[2] = "Health:"
    check_error(lines, 3, "missing value for 'Health'")


def test_unknown_key_names_its_line():
    lines = two_records()
    lines.insert(20, "Flux Capacitor(GW):          1.21")
    check_error(lines, 21, r"unknown key 'Flux Capacitor\(GW\)'; expected one of 'ID'")


def test_duplicated_field_names_both_lines():
    lines = two_records()
    lines.insert(5, "Eccentricity:               0.1")
    check_error(lines, 6, r"duplicated field 'Eccentricity' in record PRN-01 .*line 4\)")


def test_duplicated_prn():
    lines = two_records()
    lines[16] = "ID:                         01"
    check_error(lines, 17, r"duplicated ID 1 \(also in the record of line 1\)")


def test_empty_file_and_garbage():
    check_error([], None, r"no almanac record found \(empty file\?\)")
    check_error(["", "   "], None, "no almanac record found")
    check_error(["hello world"], 1, "expected 'key: value' or a record header")
    check_error(["ID: 01"], 1, "before the first record header")
    check_error(["******** Week x almanac for PRN-01 ********"], 1, "malformed record header")


def test_out_of_range_values():
    lines = two_records()
    lines[3] = "Eccentricity:  1.5"
    check_error(lines, 4, r"'Eccentricity' = 1.5; expected a value in \[0, 1\)")
    lines = two_records()
    lines[7] = "SQRT(A)  (m 1/2):  -5153.6"
    check_error(lines, 8, "expected a value positive")
    lines = two_records()
    lines[4] = "Time of Applicability(s):  604800.0"
    check_error(lines, 5, r"in \[0, 604800\)")


def test_bad_source_type():
    with pytest.raises(InvalidParameterError, match="source must be a path or the text"):
        read_yuma(42)


# -------------------------------------------------------------------- Almanac container


def small(**over) -> dict:
    kw = dict(name="t", prn=[1, 2], health=[0, 1], e=[0.01, 0.02], toa=[0.0, 10.0],
              week=[2086, 2086], i=[0.96, 0.95], omega_dot=[-8e-9, -8e-9],
              sqrt_a=[5153.6, 5153.7], omega0=[1.0, 2.0], omega=[0.1, 0.2],
              m0=[0.3, 0.4])  # fmt: skip
    kw.update(over)
    return kw


def test_almanac_is_frozen_and_read_only():
    alm = Almanac(**small())
    with pytest.raises(AttributeError):
        alm.name = "x"
    with pytest.raises(ValueError, match="read-only"):
        alm.e[0] = 0.5
    assert alm.af0.tolist() == [0.0, 0.0] and alm.labels == ("PRN 01", "PRN 02")
    assert repr(alm) == "Almanac(name='t', n_sat=2, week=2086)"
    # identity equality (eq=False): comparing element arrays is the caller's choice
    assert alm == alm and alm != Almanac(**small()) and isinstance(hash(alm), int)
    # the arrays are copies: changing the input afterwards leaves the almanac as it was
    raw = small()
    raw["e"] = np.array(raw["e"], dtype=float)
    copy = Almanac(**raw)
    raw["e"][0] = 0.5
    assert copy.e[0] != 0.5 and all(not getattr(copy, f).flags.writeable for f in FIELDS)


def test_almanac_select_and_healthy():
    alm = Almanac(**small(), labels=["a", "b"])
    sub = alm.healthy()
    assert len(sub) == 1 and sub.prn.tolist() == [1] and sub.labels == ("a",)
    assert alm.select([1]).labels == ("b",)
    with pytest.raises(InvalidParameterError, match="boolean index has shape"):
        alm.select([True])


@pytest.mark.parametrize(
    ("over", "pattern"),
    [
        ({"e": [0.01]}, r"Almanac.e has 1 entries, expected 2"),
        ({"e": [0.01, 1.0]}, r"e=.*1\.0.* of PRN 2 is outside \[0, 1\)"),
        ({"sqrt_a": [5153.6, 0.0]}, "sqrt_a=.* of PRN 2 is not positive"),
        ({"toa": [-1.0, 0.0]}, r"toa=.* of PRN 1 is outside \[0, 604800\)"),
        ({"m0": [np.nan, 0.0]}, "m0=.* of PRN 1 is not finite"),
        ({"prn": [3, 3]}, r"duplicated PRN\(s\) \[3\]"),
        ({"week": [2086.5, 2086]}, "Almanac.week must hold integers"),
        ({"week": [-1, 2086]}, "is negative"),
        ({"labels": ["a"]}, "Almanac.labels has 1 entries, expected 2"),
        ({"i": [[0.9, 0.9]]}, "Almanac.i must be 1-D"),
    ],
)
def test_almanac_rejects_bad_elements(over, pattern):
    with pytest.raises(InvalidParameterError, match=pattern):
        Almanac(**small(**over))


angle = st.floats(-2 * np.pi, 2 * np.pi, allow_subnormal=False)  # the domain of Almanac


@settings(max_examples=60, deadline=None)
@given(
    e=st.floats(0.0, 0.99, allow_subnormal=False),
    toa=st.floats(0.0, 604799.0, allow_subnormal=False),
    week=st.integers(0, 5000),
    angles=st.tuples(st.floats(0.0, np.pi), angle, angle, angle),
    rate=st.floats(-1e-8, 1e-8, allow_subnormal=False),
    sqrt_a=st.floats(2521.3, 1e5, allow_subnormal=False),
    clock=st.tuples(
        st.floats(-1e-3, 1e-3, allow_subnormal=False), st.floats(-1e-9, 1e-9, allow_subnormal=False)
    ),
)
def test_round_trip_is_exact_for_any_elements(e, toa, week, angles, rate, sqrt_a, clock):
    alm = Almanac(name="h", prn=[7], health=[0], e=[e], toa=[toa], week=[week], i=[angles[0]],
                  omega_dot=[rate], sqrt_a=[sqrt_a], omega0=[angles[1]], omega=[angles[2]],
                  m0=[angles[3]], af0=[clock[0]], af1=[clock[1]])  # fmt: skip
    assert_same_elements(alm, read_yuma(format_yuma(alm)))


# ------------------------------------------------------------ impossible values (issue 11)


@pytest.mark.parametrize(
    "index, line, pattern",
    [
        (5, "Orbital Inclination(rad):   1e308",
         r"'Orbital Inclination\(rad\)' = 1e\+308; expected a value in \[0, pi\] rad"),
        (5, "Orbital Inclination(rad):   -0.1", r"in \[0, pi\] rad"),
        (8, "Right Ascen at Week(rad):   1e308", r"in \[-2 pi, 2 pi\] rad"),
        (9, "Argument of Perigee(rad):   -7.0", r"in \[-2 pi, 2 pi\] rad"),
        (10, "Mean Anom(rad):            1E+999", r"= inf; expected a value in \[-2 pi, 2 pi\]"),
        (6, "Rate of Right Ascen(r/s):   1.0", r"in \[-1e-4, 1e-4\] rad/s"),
        (7, "SQRT(A)  (m 1/2):           1e-300", r"in \[2521\.3, 1e5\] m\^0\.5"),
        (7, "SQRT(A)  (m 1/2):           1e300", r"in \[2521\.3, 1e5\] m\^0\.5"),
        (3, "Eccentricity:               1.0", r"in \[0, 1\)"),
        (11, "Af0(s):                     5.0", r"in \[-1, 1\] s"),
        (12, "Af1(s/s):                   0.1", r"in \[-1e-6, 1e-6\] s/s"),
        (2, "Health:                     99999", r"in \[0, 65535\]"),
        (13, "week:                       99999999", r"in \[0, 65535\]"),
        (1, "ID:                         " + "9" * 5000, r"expected an integer in \[0, 65535\]"),
    ],
)  # fmt: skip
def test_values_out_of_their_physical_range_name_the_line(index, line, pattern):
    lines = two_records()
    lines[index] = line
    err = check_error(lines, index + 1, pattern)
    assert len(str(err)) < 300


def test_a_huge_line_is_not_echoed_whole():
    huge = "x" * 5_000_000
    for bad in (huge, "Eccentricity: " + huge, "*" + huge, huge + ": 1", "Eccentricity: 1" * 10**6):
        lines = two_records()
        lines[3] = bad
        with pytest.raises(AlmanacFormatError) as e:
            read_yuma("\n".join(lines))
        assert e.value.line == 4 and len(str(e.value)) < 600 and "characters)" in str(e.value)


def test_the_almanac_class_checks_the_same_ranges():
    for over, pattern in (
        ({"i": [0.96, 1e308]}, r"i=1e\+308 of PRN 2 is outside \[0, pi\] rad"),
        ({"m0": [0.3, -100.0]}, r"m0=-100\.0 of PRN 2 is outside \[-2 pi, 2 pi\]"),
        ({"sqrt_a": [5153.6, 1e-300]}, r"sqrt_a=1e-300 of PRN 2 is outside"),
        ({"omega_dot": [1.0, -8e-9]}, r"omega_dot=1\.0 of PRN 1 is outside"),
        ({"health": [0, -1]}, r"health=-1 of PRN 2 is outside \[0, 65535\]"),
        ({"prn": [1, 10**30]}, r"Almanac\.prn must hold numbers \(of at most 64 bits\)"),
        ({"e": ["0.01", "0.02"]}, r"Almanac\.e must hold numbers"),
        ({"e": [True, False]}, r"Almanac\.e must hold numbers"),
        ({"week": [2086.0, 1e30]}, "Almanac.week must hold integers"),
    ):
        with pytest.raises(InvalidParameterError, match=pattern):
            Almanac(**small(**over))


def test_week_arguments_are_checked():
    for kwargs, pattern in (
        ({"week_rollover": float("nan")}, "week_rollover must be an integer"),
        ({"week_rollover": 10**20}, r"week_rollover must be an integer in \[0, 63\]"),
        ({"week_rollover": 1.0}, "week_rollover must be an integer"),
        ({"reference_week": -5}, "reference_week must be an integer >= 0"),
        ({"reference_week": "2086"}, "reference_week must be an integer"),
    ):
        with pytest.raises(InvalidParameterError, match=pattern):
            read_yuma(RECORD, **kwargs)


def test_unreadable_almanac_files_name_the_file(tmp_path):
    with pytest.raises(AlmanacFormatError, match=r"nope\.alm: no such file") as e:
        read_yuma(tmp_path / "nope.alm")
    assert (e.value.path, e.value.line) == (str(tmp_path / "nope.alm"), None)
    with pytest.raises(AlmanacFormatError, match="is a directory, not a file"):
        read_yuma(str(tmp_path))
    latin = tmp_path / "latin.alm"
    latin.write_bytes(RECORD.replace("Health", "H\xe9alth").encode("latin-1"))
    with pytest.raises(AlmanacFormatError, match=r"latin\.alm, line 3: not UTF-8 text") as e:
        read_yuma(latin)
    assert (e.value.line, e.value.column) == (3, 2)
    with pytest.raises(AlmanacFormatError, match=r"cannot read it \(File name too long\)"):
        read_yuma("x" * 5000)
