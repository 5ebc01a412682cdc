"""Tests of crlb._lib.validate: the scalar checks every module shares."""

from __future__ import annotations

import fractions
import math
import re

import numpy as np
import pytest

from crlb._lib.validate import fraction, integer, is_real, positions_2d, positive, real
from crlb.errors import InvalidParameterError

NOT_NUMBERS = [True, False, np.bool_(True), "1.5", b"1", None, [1.0], np.array([1.0]), 1j]


# ---------------------------------------------------------------------------- real


@pytest.mark.parametrize("value", NOT_NUMBERS)
def test_real_rejects_non_numbers_naming_name_unit_and_value(value):
    pattern = r"^sigma must be a real number \[m\], got "
    with pytest.raises(InvalidParameterError, match=pattern) as e:
        real("sigma", value, unit="m")
    assert str(e.value).endswith(f"got {value!r}")


@pytest.mark.parametrize(
    "value",
    [2, np.int64(2), np.int8(2), 2.0, np.float32(2.0), np.float64(2.0), fractions.Fraction(2)],
)
def test_real_accepts_every_real_number_type_and_returns_a_python_float(value):
    x = real("x", value)
    assert type(x) is float and x == 2.0


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, np.float64(np.nan)])
def test_real_refuses_nan_and_inf_by_default(value):
    with pytest.raises(InvalidParameterError, match=r"^tow must be finite \[s\], got "):
        real("tow", value, unit="s")


def test_real_allow_inf_accepts_inf_but_never_nan():
    assert real("R", math.inf, minimum=0.0, allow_inf=True) == math.inf
    assert real("x", -math.inf, allow_inf=True) == -math.inf
    with pytest.raises(InvalidParameterError, match=r"^R must be > 0 \(inf allowed\), got nan$"):
        real("R", math.nan, minimum=0.0, allow_inf=True)
    with pytest.raises(InvalidParameterError, match=r"^x must not be NaN, got nan$"):
        real("x", math.nan, allow_inf=True)
    # -inf is below every minimum, inf allowed or not
    with pytest.raises(InvalidParameterError, match=r"^R must be > 0 \(inf allowed\), got -inf$"):
        real("R", -math.inf, minimum=0.0, allow_inf=True)


def test_real_minimum_strict_and_not_strict():
    assert real("x", 0.0, minimum=0.0, strict=False) == 0.0
    assert real("x", 1e-300, minimum=0.0) == 1e-300
    with pytest.raises(InvalidParameterError, match=r"^x must be > 0, got 0\.0$"):
        real("x", 0.0, minimum=0.0)
    with pytest.raises(InvalidParameterError, match=r"^speed must be >= 0 \[m/s\], got -1$"):
        real("speed", -1, unit="m/s", minimum=0.0, strict=False)
    with pytest.raises(InvalidParameterError, match=r"^lat must be >= -90 \[deg\], got -90\.5$"):
        real("lat", -90.5, unit="deg", minimum=-90.0, strict=False)


def test_real_message_shows_the_value_as_given():
    with pytest.raises(InvalidParameterError, match=r"got np\.float32\(-2\.0\)$"):
        real("x", np.float32(-2.0), minimum=0.0)


# ---------------------------------------------------------------------------- positive


def test_positive_accepts_what_real_with_minimum_zero_accepts():
    values = [*NOT_NUMBERS, -1.0, 0.0, 1e-300, 3, np.float32(2.5), math.inf, math.nan]
    for allow_inf in (False, True):
        for v in values:
            try:
                want = real("x", v, minimum=0.0, allow_inf=allow_inf)
            except InvalidParameterError:
                with pytest.raises(InvalidParameterError):
                    positive("x", v, allow_inf=allow_inf)
            else:
                assert positive("x", v, allow_inf=allow_inf) == want


@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_positive_message(value):
    with pytest.raises(
        InvalidParameterError, match=r"^radius must be a positive finite number \[m\], got "
    ):
        positive("radius", value, unit="m")


def test_positive_with_inf():
    assert positive("radius", math.inf, allow_inf=True) == math.inf
    with pytest.raises(
        InvalidParameterError, match=r"^radius must be a positive number \(inf allowed\), got 0$"
    ):
        positive("radius", 0, allow_inf=True)
    with pytest.raises(InvalidParameterError, match=r"^g must be a real number, got True$"):
        positive("g", True)


# ---------------------------------------------------------------------------- integer


@pytest.mark.parametrize("value", [3, np.int64(3), np.uint8(3), np.int32(3)])
def test_integer_accepts_python_and_numpy_ints_and_returns_int(value):
    n = integer("n", value, minimum=0)
    assert type(n) is int and n == 3


@pytest.mark.parametrize(
    "value", [True, np.bool_(False), 3.0, np.float64(3.0), "3", None, math.nan]
)
def test_integer_rejects_bools_floats_and_strings(value):
    with pytest.raises(InvalidParameterError, match=r"^n_agents must be an integer >= 1, got "):
        integer("n_agents", value, minimum=1)


def test_integer_minimum_is_inclusive_and_optional():
    assert integer("seed", 0, minimum=0) == 0
    assert integer("offset", -5) == -5
    with pytest.raises(InvalidParameterError, match=r"^seed must be an integer >= 0, got -1$"):
        integer("seed", -1, minimum=0)
    with pytest.raises(InvalidParameterError, match=r"^budget must be an integer, got 2\.5$"):
        integer("budget", 2.5)


# ---------------------------------------------------------------------------- fraction


@pytest.mark.parametrize(
    ("interval", "inside", "outside"),
    [
        ("[0, 1]", [0.0, 0.5, 1.0], [-1e-12, 1.0 + 1e-12]),
        ("[0, 1)", [0.0, 0.5], [1.0, -1e-12]),
        ("(0, 1]", [1e-12, 1.0], [0.0, 1.5]),
        ("(0, 1)", [1e-12, 0.5], [0.0, 1.0]),
    ],
)
def test_fraction_interval_ends(interval, inside, outside):
    for v in inside:
        assert fraction("p", v, interval=interval) == v
    for v in outside:
        pattern = "^p must be in " + re.escape(interval) + ", got "
        with pytest.raises(InvalidParameterError, match=pattern):
            fraction("p", v, interval=interval)


def test_fraction_refuses_nan_non_numbers_and_bad_intervals():
    with pytest.raises(InvalidParameterError, match=r"^alpha must be finite, got nan$"):
        fraction("alpha", math.nan)
    with pytest.raises(InvalidParameterError, match=r"^alpha must be a real number, got True$"):
        fraction("alpha", True)
    with pytest.raises(ValueError, match=r"interval must be one of"):
        fraction("alpha", 0.5, interval="[0, 1[")


def test_is_real():
    assert all(is_real(v) for v in (0, 1.5, np.int64(1), np.float32(1.0), fractions.Fraction(1, 3)))
    assert not any(is_real(v) for v in NOT_NUMBERS)


# ---------------------------------------------------------------------------- positions_2d


@pytest.mark.parametrize("value", [None, [], (), np.zeros((0, 2)), np.zeros(0)])
def test_positions_2d_empty_is_zero_by_two(value):
    P = positions_2d("anchors", value)
    assert P.shape == (0, 2) and P.dtype == np.float64


def test_positions_2d_returns_float_rows():
    P = positions_2d("anchors", [(0, 1), (np.int64(2), 3.5)])
    assert P.dtype == np.float64 and P.tolist() == [[0.0, 1.0], [2.0, 3.5]]


@pytest.mark.parametrize(
    ("value", "pattern"),
    [
        (
            [[0.0, 1.0, 2.0]],
            r"^anchors must be an \(n, 2\) array of 2-D positions \[m\], got shape \(1, 3\)$",
        ),
        ([0.0, 1.0], r"got shape \(2,\)$"),
        ([[0.0, 1.0], [2.0]], r"^anchors must be an \(n, 2\) array of positions \[m\]$"),
        ("ab", r"^anchors must be an \(n, 2\) array of positions \[m\]$"),
        ([[0.0, 0.0], [1.0, math.inf]], r"^anchors\[1\] is not finite: \[1\.0, inf\]$"),
    ],
)
def test_positions_2d_errors_name_the_parameter_and_the_row(value, pattern):
    with pytest.raises(InvalidParameterError, match=pattern):
        positions_2d("anchors", value)


# ---------------------------------------------------------------------------- fields


@pytest.mark.parametrize(
    "check",
    [
        lambda: real("sigma", "x"),
        lambda: real("sigma", math.nan),
        lambda: real("sigma", math.inf),
        lambda: real("sigma", -math.nan, allow_inf=True),
        lambda: real("sigma", 0.0, minimum=0.0),
        lambda: positive("sigma", -1.0),
        lambda: integer("sigma", 1.5),
        lambda: fraction("sigma", 2.0),
        lambda: positions_2d("sigma", [[1.0, 2.0, 3.0]]),
        lambda: positions_2d("sigma", [["a", "b"]]),
        lambda: positions_2d("sigma", [[math.inf, 0.0]]),
    ],
)
def test_every_check_sets_param_to_the_name(check):
    with pytest.raises(InvalidParameterError) as e:
        check()
    assert e.value.param == "sigma"
    assert (e.value.node, e.value.edge, e.value.path, e.value.line) == (None,) * 4


@pytest.mark.parametrize(
    "name, param",
    [("Gaussian: sigma", "sigma"), ("Mixture: weights[1]", "weights[1]"), ("--size", "--size")],
)
def test_param_drops_the_owner_prefix_but_the_message_keeps_it(name, param):
    with pytest.raises(InvalidParameterError, match=f"^{re.escape(name)} must be > 0") as e:
        real(name, -1.0, minimum=0.0)
    assert e.value.param == param
