"""Tests of crlb._lib.jsonio: json_ready, the one inf/NaN/numpy cleaning of every JSON output."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from crlb._lib.jsonio import json_ready


def test_non_finite_floats_become_none_at_any_depth():
    obj = {"a": [1.0, math.inf, (np.float32(np.nan), -math.inf)], "b": {"c": np.float64(np.inf)}}
    assert json_ready(obj) == {"a": [1.0, None, [None, None]], "b": {"c": None}}


def test_numpy_values_become_python_values_of_the_same_kind():
    values = [np.int64(3), np.uint8(4), np.float32(0.5), np.bool_(True), np.array([[1, 2]])]
    out = json_ready(values)
    assert out == [3, 4, 0.5, True, [[1, 2]]]
    assert [type(v) for v in out[:4]] == [int, int, float, bool]
    assert type(out[4][0][0]) is int  # an integer array stays integers


@pytest.mark.parametrize("value", [3, True, "x", None, 2.5])
def test_python_scalars_keep_their_type(value):
    out = json_ready(value)
    assert out == value and type(out) is type(value)


def test_output_is_strict_json_and_input_is_not_modified():
    rmse = np.array([[0.5, np.inf], [np.nan, 2.0]])
    obj = {"rmse": rmse, "n": np.int64(2)}
    text = json.dumps(json_ready(obj), allow_nan=False)  # raises on inf/NaN
    assert json.loads(text) == {"rmse": [[0.5, None], [None, 2.0]], "n": 2}
    assert np.isinf(rmse[0, 1]) and isinstance(obj["n"], np.int64)
