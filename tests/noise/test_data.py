"""Tests of crlb.noise.read_errors: the CSV of measured errors, errors with line numbers."""

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.noise import read_errors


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
    with pytest.raises(InvalidParameterError, match="cannot read"):
        read_errors(tmp_path / "missing.csv")


def test_round_trip_of_savetxt(tmp_path):
    x = np.random.default_rng(0).normal(size=50)
    path = tmp_path / "x.csv"
    np.savetxt(path, x, fmt="%.17g", header="error_m", comments="")
    np.testing.assert_array_equal(read_errors(path)[0], x)
