"""Tests of crlb.noise.read_errors: the CSV of measured errors, errors with line numbers."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from crlb.errors import InvalidParameterError
from crlb.noise import read_errors
from tests.fuzz._profile import fuzz_settings
from tests.fuzz._readers import file_bytes, outcome

SAMPLE = b"error_m,los\n0.12,1\n3.80,0\n-0.4,los\n# a comment\n\n2.5e0,nlos\n"


def _file(tmp_path, text):
    path = tmp_path / "errors.csv"
    path.write_text(text)
    return path


def test_one_column_with_or_without_header(tmp_path):
    x, labels = read_errors(_file(tmp_path, "0.5\n-1.25\n\n# a comment\n3e-2\n"))
    assert x.tolist() == [0.5, -1.25, 0.03] and labels is None
    x, labels = read_errors(_file(tmp_path, "error [m]\n0.5\n-1.25\n"))
    assert x.tolist() == [0.5, -1.25] and labels is None


@pytest.mark.parametrize("sep", [",", ";", "\t", " ", ", "])
def test_label_column_in_any_separator_and_word(tmp_path, sep):
    rows = ["error_m{0}los", "0.1{0}1", "2.5{0}0", "0.2{0}LOS", "4.0{0}nlos"]
    x, labels = read_errors(_file(tmp_path, "\n".join(r.format(sep) for r in rows) + "\n"))
    assert x.tolist() == [0.1, 2.5, 0.2, 4.0]
    assert labels.tolist() == [True, False, True, False]


@pytest.mark.parametrize(
    "text, line, match",
    [
        ("0.1\n0.2\nabc\n", 3, "'abc' is not a finite number"),
        ("error\n0.1\nnan\n", 3, "'nan' is not a finite number"),
        ("0.1,1\n0.2\n", 2, "1 field.* the lines above have 2"),
        ("error,los\n0.1\n", 2, "1 field.* the header has 2"),
        ("0.1,1,7\n", 1, "3 field"),
        ("0.1,maybe\n", 1, "the label 'maybe'"),
        ("a,b,c\n0.1\n", 1, "header of 3 columns"),
    ],
)
def test_malformed_lines_are_named(tmp_path, text, line, match):
    path = _file(tmp_path, text)
    with pytest.raises(InvalidParameterError, match=match) as exc:
        read_errors(path)
    assert exc.value.line == line and exc.value.path == str(path)
    assert f"line {line}:" in str(exc.value)


def test_empty_and_missing_files(tmp_path):
    with pytest.raises(InvalidParameterError, match="no errors in the file"):
        read_errors(_file(tmp_path, "error_m\n# nothing\n"))
    missing = tmp_path / "missing.csv"
    with pytest.raises(InvalidParameterError, match=r"missing\.csv: no such file") as exc:
        read_errors(missing)
    assert exc.value.path == str(missing)
    with pytest.raises(InvalidParameterError, match="is a directory"):
        read_errors(tmp_path)


def test_undecodable_bytes_and_huge_fields_are_located_and_quoted(tmp_path):
    path = tmp_path / "latin1.csv"
    path.write_bytes(b"0.1\n0.2\ncaf\xe9\n")
    with pytest.raises(InvalidParameterError, match="line 3 column 4: not UTF-8") as exc:
        read_errors(path)
    assert (exc.value.line, exc.value.column) == (3, 4)
    path.write_text("0.1\n" + "9" * 100_000 + "x\n")
    with pytest.raises(InvalidParameterError, match="line 2: the error") as exc:
        read_errors(path)
    assert len(str(exc.value)) < 300  # the field is quoted by its head and tail
    path.write_text(",\n0.1\n")
    with pytest.raises(InvalidParameterError, match="line 1"):
        read_errors(path)


def test_the_sample_is_valid(tmp_path):
    path = tmp_path / "sample.csv"
    path.write_bytes(SAMPLE)
    x, labels = read_errors(path)
    assert x.tolist() == [0.12, 3.8, -0.4, 2.5] and labels.tolist() == [True, False, True, False]


def _valid(result) -> None:
    x, labels = result
    assert x.ndim == 1 and x.size > 0 and np.all(np.isfinite(x))
    assert labels is None or (labels.dtype == bool and labels.shape == x.shape)


@fuzz_settings(max_examples=60)
@given(data=st.data())
def test_any_bytes_as_a_file_of_errors(tmp_path_factory, data):
    # the property of every reader (tests/fuzz): a valid result or a CrlbError, nothing else
    path = tmp_path_factory.mktemp("errors") / "errors.csv"
    path.write_bytes(data.draw(file_bytes(SAMPLE), label="bytes"))
    result = outcome(lambda: read_errors(path), echo=len(str(path)))
    if result is not None:
        _valid(result)


FIELDS = st.sampled_from(["0.5", "-1e3", "1", "0", "los", "NLOS", "nan", "inf", "", " ", "x"])
LINES = st.lists(FIELDS, max_size=4).flatmap(
    lambda fs: st.sampled_from([",", ";", "\t", " ", ", "]).map(lambda sep: sep.join(fs))
)


@fuzz_settings(max_examples=100)
@given(lines=st.lists(LINES | st.sampled_from(["# c", "error_m,los", "error [m]"]), max_size=8))
def test_any_lines_of_plausible_fields(tmp_path_factory, lines):
    path = tmp_path_factory.mktemp("errors") / "errors.csv"
    path.write_text("\n".join(lines))
    result = outcome(lambda: read_errors(path), echo=len(str(path)))
    if result is not None:
        _valid(result)


def test_round_trip_of_savetxt(tmp_path):
    x = np.random.default_rng(0).normal(size=50)
    path = tmp_path / "x.csv"
    np.savetxt(path, x, fmt="%.17g", header="error_m", comments="")
    np.testing.assert_array_equal(read_errors(path)[0], x)
