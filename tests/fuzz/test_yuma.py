"""Fuzz the YUMA reader: random lines, random field values, extreme floats, huge lines.

The property: :func:`crlb.gnss.read_yuma` returns an almanac whose satellites
can be placed (finite positions, no warning) or raises a
:class:`crlb.errors.CrlbError`; never another exception, never a warning,
never a message that echoes a huge line.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from crlb.gnss import Almanac, azimuth_elevation, positions, read_yuma

from ._profile import fuzz_settings
from ._readers import EXTREME_FLOATS, JSON_SCALARS, maybe, one_in, outcome

_FIELDS = (
    ("ID", st.integers(1, 40).map(lambda v: f"{v:02d}")),
    ("Health", st.sampled_from(["000", "063", "0"])),
    ("Eccentricity", st.floats(0.0, 0.05).map(repr)),
    ("Time of Applicability(s)", st.floats(0.0, 604799.0).map(repr)),
    ("Orbital Inclination(rad)", st.floats(0.8, 1.1).map(repr)),
    ("Rate of Right Ascen(r/s)", st.floats(-9e-9, -7e-9).map(repr)),
    ("SQRT(A)  (m 1/2)", st.floats(5150.0, 5160.0).map(repr)),
    ("Right Ascen at Week(rad)", st.floats(-3.14, 3.14).map(repr)),
    ("Argument of Perigee(rad)", st.floats(-3.14, 3.14).map(repr)),
    ("Mean Anom(rad)", st.floats(-3.14, 3.14).map(repr)),
    ("Af0(s)", st.floats(-1e-3, 1e-3).map(repr)),
    ("Af1(s/s)", st.floats(-1e-11, 1e-11).map(repr)),
    ("week", st.integers(1000, 1100).map(str)),
)

WILD_VALUES = st.one_of(
    EXTREME_FLOATS.map(repr),
    EXTREME_FLOATS.map(lambda x: f"{x:.10E}" if np.isfinite(x) else str(x)),
    st.integers(-(2**70), 2**70).map(str),
    st.sampled_from(["1e308", "-1e308", "1e-320", "0.12.3E-002", "", "9" * 5000, "1E+999"]),
    JSON_SCALARS.map(str),
    st.text(max_size=10),
)


@st.composite
def records(draw, prn: int):
    header = f"******** Week 1011 almanac for PRN-{prn:02d} ********"
    lines = [draw(maybe(st.just(header), st.text(max_size=30).map(lambda t: "*" + t), 15))]
    labels = [label for label, _ in _FIELDS]
    wild = set(draw(st.lists(st.sampled_from(labels), max_size=2)))  # often none, or one
    for label, valid in _FIELDS:
        value = draw(WILD_VALUES if label in wild else valid)
        if label == "ID" and label not in wild:
            value = f"{prn:02d}"  # unique PRNs, unless a wild value repeats one
        lines.append(f"{label}:{' ' * draw(st.integers(0, 20))}{value}")
    if one_in(draw, 6):
        del lines[draw(st.integers(0, len(lines) - 1))]
    if one_in(draw, 6):
        at = draw(st.integers(0, len(lines)))
        lines.insert(at, draw(st.sampled_from(lines) | st.text(max_size=40)))
    return lines


@st.composite
def yuma_texts(draw) -> str:
    n = draw(st.integers(1, 3))
    lines: list[str] = []
    for prn in draw(st.lists(st.integers(1, 40), min_size=n, max_size=n, unique=True)):
        lines += [*draw(records(prn)), ""]
    if one_in(draw, 20):
        lines.insert(draw(st.integers(0, len(lines))), "ID: " + "1" * 200_000)  # 5 MB: test_almanac
    sep = draw(st.sampled_from(["\n", "\r\n"]))
    return sep.join(lines) + "\n"


def _placeable(alm) -> None:
    assert isinstance(alm, Almanac) and len(alm) > 0
    week = int(alm.week[0])
    p = outcome(lambda: positions(alm, week, [0.0, 302400.0]))
    assert p is None or np.all(np.isfinite(p))
    angles = outcome(lambda: azimuth_elevation(alm, week, 0.0, 45.0, 7.0))
    assert angles is None or all(np.all(np.isfinite(a)) for a in angles)


@fuzz_settings(max_examples=200)
@given(text=yuma_texts())
def test_yuma_records_with_random_values(text):
    alm = outcome(lambda: read_yuma(text))
    if alm is not None:
        _placeable(alm)


@fuzz_settings(max_examples=60)
@given(
    lines=st.lists(st.text(max_size=60), min_size=1, max_size=20),
    rollover=st.one_of(st.none(), JSON_SCALARS),
)
def test_yuma_random_lines_and_week_arguments(lines, rollover):
    text = "\n".join(lines) + "\n"
    alm = outcome(lambda: read_yuma(text, week_rollover=rollover))
    if alm is not None:
        _placeable(alm)
