"""GNSS almanacs: the :class:`Almanac` container and YUMA text files.

An almanac is a table of Keplerian elements, one row per satellite, in the
form of the GPS broadcast almanac (IS-GPS-200, Table 20-VI): eccentricity,
time of applicability, inclination, rate of right ascension, square root of
the semi-major axis, longitude of the ascending node at the weekly epoch,
argument of perigee, mean anomaly and two clock terms. :class:`Almanac`
keeps them as read-only numpy arrays so that :mod:`crlb.gnss` can
propagate all satellites at once.

YUMA is the plain-text almanac format published by the US Coast Guard
Navigation Center. A record looks like::

    ******** Week 38 almanac for PRN-01 ********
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

:func:`read_yuma` accepts the variants found in real files (CRLF line ends,
``PRN-01``, ``PRN- 1`` or ``SVID- 1`` headers, ``E-002`` exponents,
``Right Ascen at Week`` or ``Right Ascen at TOA``) and rejects anything else
with an :class:`AlmanacFormatError` naming the file, the line and what was
expected. :func:`write_yuma` writes every number in its shortest exact
decimal form, so writing and reading back gives bit-identical elements.

Week numbers. The broadcast almanac week is transmitted modulo 256 and YUMA
files usually print it modulo 1024 (``week: 38`` for full GPS week 2086).
Nothing in the file tells which 1024-week era it belongs to, so
:func:`read_yuma` keeps the printed number unless told otherwise: pass
``week_rollover=2`` (the number of 1024-week rollovers) or
``reference_week=2086`` (any full week within 512 weeks of the almanac, for
example the week of the file's date) to obtain full week numbers. Numbers of
1024 or more are already full week numbers. Whatever the convention, pass
the same convention to :func:`crlb.gnss.positions`.

Examples
--------
>>> text = '''******** Week 1930 almanac for PRN- 1 ********
... ID:                          1
... Health:                     000
... Eccentricity:               0.0000000000e+00
... Time of Applicability(s):   0.0
... Orbital Inclination(rad):   9.5993108860e-01
... Rate of Right Ascen(r/s):   -8.1206679437e-09
... SQRT(A)  (m 1/2):           5153.620087
... Right Ascen at TOA(rad):    3.2827025236e+00
... Argument of Perigee(rad):   0.0000000000e+00
... Mean Anom(rad):             4.1807616902e+00
... Af0(s):                     0.0000000000e+00
... Af1(s/s):                   0.0000000000e+00
... week:                       1930
... '''
>>> alm = read_yuma(text)
>>> len(alm), int(alm.week[0]), float(alm.sqrt_a[0])
(1, 1930, 5153.620087)
>>> bool(read_yuma(format_yuma(alm)).m0[0] == alm.m0[0])
True
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.files import read_text
from crlb._lib.frozen import freeze_arrays
from crlb._lib.quote import quote
from crlb._lib.validate import integer
from crlb.errors import AlmanacFormatError, InvalidParameterError

__all__ = [
    "Almanac",
    "AlmanacFormatError",
    "format_yuma",
    "read_yuma",
    "write_yuma",
]

_FLOAT_FIELDS = ("e", "toa", "i", "omega_dot", "sqrt_a", "omega0", "omega", "m0", "af0", "af1")
_INT_FIELDS = ("prn", "health", "week")


_TWO_PI = 2.0 * np.pi
_ANGLE = _TWO_PI * (1.0 + 1e-9)  # files print rounded values: 6.2831853072 > 2 pi

# field -> (low, high, low included, high included, the domain in words). The values are
# physical limits, wide enough for any real almanac: an orbit's semi-major axis lies between
# the Earth's polar radius (sqrt 2521.3) and 1e10 m, no Earth orbit precesses faster than
# about 2e-6 rad/s (J2 at the surface), and navigation clocks are corrected by well under 1 s.
_RANGES: dict[str, tuple[float, float, bool, bool, str]] = {
    "prn": (0, 65535, True, True, "[0, 65535]"),
    "health": (0, 65535, True, True, "[0, 65535]"),
    "week": (0, 65535, True, True, "[0, 65535]"),
    "e": (0.0, 1.0, True, False, "[0, 1)"),
    "toa": (0.0, 604800.0, True, False, "[0, 604800) s"),
    "i": (0.0, np.pi, True, True, "[0, pi] rad"),
    "omega_dot": (-1e-4, 1e-4, True, True, "[-1e-4, 1e-4] rad/s"),
    "sqrt_a": (2521.3, 1e5, True, True, "[2521.3, 1e5] m^0.5"),
    "omega0": (-_ANGLE, _ANGLE, True, True, "[-2 pi, 2 pi] rad"),
    "omega": (-_ANGLE, _ANGLE, True, True, "[-2 pi, 2 pi] rad"),
    "m0": (-_ANGLE, _ANGLE, True, True, "[-2 pi, 2 pi] rad"),
    "af0": (-1.0, 1.0, True, True, "[-1, 1] s"),
    "af1": (-1e-6, 1e-6, True, True, "[-1e-6, 1e-6] s/s"),
}


def _in_range(name: str, value) -> NDArray[np.bool_]:
    """Which entries of ``value`` lie in the domain of field ``name`` (NaN never does)."""
    low, high, low_in, high_in, _ = _RANGES[name]
    x = np.asarray(value)
    above = x >= low if low_in else x > low
    below = x <= high if high_in else x < high
    return above & below


def _outside(name: str, value, verb: str) -> str:
    """Why ``value`` is out of the domain of ``name``, in the words of the older messages."""
    if name == "week" and value < 0:
        return f"{verb} negative"
    if name == "sqrt_a" and value <= 0:
        return f"{verb} not positive"
    return f"{verb} outside {_RANGES[name][4]}"


def _column(values: ArrayLike, name: str) -> NDArray:
    """A copy of ``values`` as a 1-D array of the field's type (frozen later in __post_init__).

    Numbers only: booleans, strings (even ``"0.5"``) and objects are refused;
    an integer field accepts floats only when they are integers.
    """
    try:
        raw = np.array(values, ndmin=1)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"Almanac.{name} must be a 1-D array of numbers, got {quote(values)}",
            param=name,
        ) from None
    if raw.ndim != 1:
        raise InvalidParameterError(
            f"Almanac.{name} must be 1-D, got shape {raw.shape}", param=name
        )
    if raw.dtype.kind not in "iuf":
        raise InvalidParameterError(
            f"Almanac.{name} must hold numbers (of at most 64 bits), got {quote(raw.tolist())}",
            param=name,
        )
    if name not in _INT_FIELDS:
        return raw.astype(np.float64)
    if raw.dtype.kind == "f" and not np.all(
        np.isfinite(raw) & (raw == np.round(raw)) & (np.abs(raw) < 2.0**62)
    ):
        raise InvalidParameterError(
            f"Almanac.{name} must hold integers, got {quote(raw.tolist())}", param=name
        )
    if raw.dtype.kind == "u" and np.any(raw > np.iinfo(np.int64).max):
        raise InvalidParameterError(
            f"Almanac.{name} must hold integers in {_RANGES[name][4]}, got {quote(raw.tolist())}",
            param=name,
        )
    return raw.astype(np.int64)


@dataclass(frozen=True, eq=False)
class Almanac:
    """Almanac elements of a satellite constellation, one array entry per satellite.

    All arrays are read-only, 1-D and of equal length. Angles are in radians
    and times in seconds, as in IS-GPS-200 Table 20-VI.

    Parameters
    ----------
    name : str
        Human-readable name, e.g. ``"GPS nominal 24-slot"``.
    prn : array_like of int
        Satellite identifier (the YUMA ``ID`` field); unique.
    health : array_like of int
        Health word; 0 means usable.
    e : array_like of float
        Eccentricity, in [0, 1).
    toa : array_like of float
        Time of applicability [s of week], in [0, 604800).
    week : array_like of int
        Week number of ``toa`` (full GPS week where known, see the module notes).
    i : array_like of float
        Inclination [rad].
    omega_dot : array_like of float
        Rate of right ascension [rad/s].
    sqrt_a : array_like of float
        Square root of the semi-major axis [m^0.5], positive.
    omega0 : array_like of float
        Longitude of the ascending node at the weekly epoch, Omega_0 [rad].
    omega : array_like of float
        Argument of perigee [rad].
    m0 : array_like of float
        Mean anomaly at ``toa`` [rad].
    af0 : array_like of float, optional
        Clock bias [s]; zero by default.
    af1 : array_like of float, optional
        Clock drift [s/s]; zero by default.
    labels : sequence of str, optional
        Display labels (e.g. slot names ``"A1"``); ``"PRN nn"`` by default.

    Raises
    ------
    InvalidParameterError
        On arrays of unequal length, an element that is not a number (a bool
        or a string is not), is not finite or lies outside its physical
        domain (``e`` in [0, 1), ``toa`` in [0, 604800) s, ``i`` in [0, pi],
        the other angles in [-2 pi, 2 pi] rad, ``omega_dot`` within 1e-4
        rad/s, ``sqrt_a`` in [2521.3, 1e5] m^0.5, ``af0`` within 1 s, ``af1``
        within 1e-6 s/s, ``prn``, ``health`` and ``week`` in [0, 65535]), or a
        duplicated PRN.

    Examples
    --------
    >>> alm = Almanac(name="one", prn=[7], health=[0], e=[0.01], toa=[0.0], week=[2086],
    ...               i=[0.96], omega_dot=[-8e-9], sqrt_a=[5153.6], omega0=[1.0],
    ...               omega=[0.5], m0=[2.0])
    >>> len(alm), alm.labels
    (1, ('PRN 07',))
    >>> round(float(alm.semi_major_axis[0]) / 1e3, 3)  # km
    26559.593
    """

    name: str
    prn: NDArray[np.int64]
    health: NDArray[np.int64]
    e: NDArray[np.float64]
    toa: NDArray[np.float64]
    week: NDArray[np.int64]
    i: NDArray[np.float64]
    omega_dot: NDArray[np.float64]
    sqrt_a: NDArray[np.float64]
    omega0: NDArray[np.float64]
    omega: NDArray[np.float64]
    m0: NDArray[np.float64]
    af0: NDArray[np.float64] | None = None
    af1: NDArray[np.float64] | None = None
    labels: tuple[str, ...] | None = field(default=None)

    def __post_init__(self) -> None:
        n = len(np.atleast_1d(self.prn))
        for name in ("af0", "af1"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.zeros(n))
        for name in (*_INT_FIELDS, *_FLOAT_FIELDS):
            object.__setattr__(self, name, _column(getattr(self, name), name))
        for name in (*_INT_FIELDS, *_FLOAT_FIELDS):
            if len(getattr(self, name)) != n:
                raise InvalidParameterError(
                    f"Almanac.{name} has {len(getattr(self, name))} entries, "
                    f"expected {n} (one per satellite, as in Almanac.prn)",
                    param=name,
                )
        for name in _FLOAT_FIELDS:
            bad = np.flatnonzero(~np.isfinite(getattr(self, name)))
            if bad.size:
                self._reject(name, bad, "is not finite")
        for name in ("prn", *_FLOAT_FIELDS, "health", "week"):
            bad = np.flatnonzero(~_in_range(name, getattr(self, name)))
            if bad.size:
                self._reject(name, bad, _outside(name, getattr(self, name)[bad[0]], "is"))
        values, counts = np.unique(self.prn, return_counts=True)
        if np.any(counts > 1):
            raise InvalidParameterError(
                f"Almanac {quote(self.name)}: duplicated PRN(s) "
                f"{quote(values[counts > 1].tolist())}",
                param="prn",
            )
        if self.labels is None:
            object.__setattr__(self, "labels", tuple(f"PRN {p:02d}" for p in self.prn))
        else:
            labels = tuple(str(s) for s in self.labels)
            if len(labels) != n:
                raise InvalidParameterError(
                    f"Almanac.labels has {len(labels)} entries, expected {n}"
                )
            object.__setattr__(self, "labels", labels)
        freeze_arrays(self)

    def _reject(self, name: str, bad: NDArray, what: str) -> None:
        if bad.size:
            k = int(bad[0])
            value = getattr(self, name)[k].item()
            raise InvalidParameterError(
                f"Almanac {quote(self.name)}: {name}={value!r} of PRN {int(self.prn[k])} {what}",
                param=name,
            )

    def __len__(self) -> int:
        return len(self.prn)

    def __repr__(self) -> str:
        weeks = np.unique(self.week)
        week = str(int(weeks[0])) if weeks.size == 1 else f"{int(weeks[0])}..{int(weeks[-1])}"
        return f"Almanac(name={self.name!r}, n_sat={len(self)}, week={week})"

    @property
    def semi_major_axis(self) -> NDArray[np.float64]:
        """Semi-major axis A = sqrt_a**2 [m]."""
        return self.sqrt_a**2

    def select(self, index: ArrayLike) -> Almanac:
        """Return the satellites picked by a boolean mask or integer indices.

        Parameters
        ----------
        index : array_like of bool or int
            Mask of length ``len(self)`` or indices into it.

        Returns
        -------
        Almanac
            A new almanac with the same name and the selected rows.
        """
        idx = np.asarray(index)
        if idx.dtype == bool and idx.shape != (len(self),):
            raise InvalidParameterError(
                f"boolean index has shape {idx.shape}, expected ({len(self)},)"
            )
        rows = np.arange(len(self))[idx]
        kwargs = {name: getattr(self, name)[rows] for name in (*_INT_FIELDS, *_FLOAT_FIELDS)}
        labels = tuple(self.labels[k] for k in np.atleast_1d(rows))
        return Almanac(name=self.name, labels=labels, **kwargs)

    def healthy(self) -> Almanac:
        """Return the satellites whose health word is 0."""
        return self.select(self.health == 0)


# ----------------------------------------------------------------------------- YUMA reading

_HEADER = re.compile(
    r"^\*+\s*week\s+(?P<week>\d+)\s+almanac\s+for\s+(?P<kind>prn|svid)\s*-?\s*(?P<id>\d+)\s*\*+$",
    re.IGNORECASE,
)
_FIELD = re.compile(r"^(?P<key>[^:]+):(?P<value>.*)$")
_FLOAT = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_INT = re.compile(r"[+-]?\d+")

# canonical key (lower case, no blanks) -> (Almanac field, label shown in messages)
_KEYS: dict[str, tuple[str, str]] = {
    "id": ("prn", "ID"),
    "health": ("health", "Health"),
    "eccentricity": ("e", "Eccentricity"),
    "timeofapplicability(s)": ("toa", "Time of Applicability(s)"),
    "orbitalinclination(rad)": ("i", "Orbital Inclination(rad)"),
    "rateofrightascen(r/s)": ("omega_dot", "Rate of Right Ascen(r/s)"),
    "sqrt(a)(m1/2)": ("sqrt_a", "SQRT(A)  (m 1/2)"),
    "rightascenatweek(rad)": ("omega0", "Right Ascen at Week(rad)"),
    "rightascenattoa(rad)": ("omega0", "Right Ascen at Week(rad)"),
    "argumentofperigee(rad)": ("omega", "Argument of Perigee(rad)"),
    "meananom(rad)": ("m0", "Mean Anom(rad)"),
    "af0(s)": ("af0", "Af0(s)"),
    "af1(s/s)": ("af1", "Af1(s/s)"),
    "week": ("week", "week"),
}
_LABEL = {fld: label for fld, label in _KEYS.values()}
_REQUIRED = tuple(dict.fromkeys(fld for fld, _ in _KEYS.values()))


def _file_error(problem: str, *, path: str, line: int | None = None, column: int | None = None):
    """The almanac's error for a file that cannot be read or decoded."""
    return AlmanacFormatError(path, line, problem, column=column)


def _source_text(source: str | Path) -> tuple[str, str]:
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source):
        return str(source), read_text(source, error=_file_error, what="almanac")
    if isinstance(source, str):
        return "<text>", source
    raise InvalidParameterError(
        f"source must be a path or the text of a YUMA file, got {type(source).__name__}",
        param="source",
    )


def _week_parameter(name: str, value, high: int) -> int:
    """``week_rollover`` (at most 63: 65536 weeks) or ``reference_week`` as a checked int."""
    w = integer(name, value, minimum=0)
    if w > high:
        raise InvalidParameterError(
            f"{name} must be an integer in [0, {high}], got {quote(value)}", param=name
        )
    return w


def _resolve_week(
    week: int, src: str, line: int, rollover: int | None, reference: int | None
) -> int:
    if rollover is not None:
        if week >= 1024:
            if week // 1024 != rollover:
                raise AlmanacFormatError(
                    src,
                    line,
                    f"week {week} is a full week number, inconsistent with "
                    f"week_rollover={rollover} (it lies in era {week // 1024})",
                )
            return week
        return week + 1024 * rollover
    if reference is not None:
        full = week if week >= 1024 else reference + (week - reference + 512) % 1024 - 512
        if abs(full - reference) > 512:
            raise AlmanacFormatError(
                src, line, f"week {week} is more than 512 weeks from reference_week={reference}"
            )
        return full
    return week


def read_yuma(
    source: str | Path,
    *,
    week_rollover: int | None = None,
    reference_week: int | None = None,
    name: str | None = None,
) -> Almanac:
    """Parse a YUMA almanac.

    Parameters
    ----------
    source : str or pathlib.Path
        A path, or the text of the file itself (a ``str`` containing a newline
        is taken as text, any other ``str`` as a path).
    week_rollover : int, optional
        Number of 1024-week rollovers to add to week numbers below 1024
        (``2`` for almanacs of 2019-04-07 to 2038-11-20).
    reference_week : int, optional
        A full GPS week within 512 weeks of the almanac; week numbers below
        1024 are mapped to the full week congruent modulo 1024 closest to it.
        Give at most one of ``week_rollover`` and ``reference_week``; with
        neither, week numbers are kept as printed.
    name : str, optional
        Name of the returned almanac; ``"YUMA <file name>"`` by default.

    Returns
    -------
    Almanac
        One entry per record, in file order. ``prn`` is the ``ID`` field.

    Raises
    ------
    AlmanacFormatError
        For an empty file, a malformed header, a line that is neither a header
        nor ``key: value``, an unknown key, a duplicated field, an unparsable
        number, a record with missing fields (e.g. truncated), a value out of
        its physical range (see :class:`Almanac`) or a duplicated PRN; also a
        file that cannot be read or is not UTF-8 text (at most 16 MiB). The
        message names the file and the line, and quotes at most about 80
        characters of the input.
    InvalidParameterError
        If both ``week_rollover`` and ``reference_week`` are given, or one is
        not an integer in its range ([0, 63] rollovers, week [0, 65535]).

    Notes
    -----
    ``Right Ascen at Week`` and ``Right Ascen at TOA`` are both read as
    Omega_0, the longitude of the ascending node at the weekly epoch of the
    IS-GPS-200 almanac algorithm (files that print "at TOA" are generated with
    that meaning; for ``toa = 0`` the two coincide).

    Examples
    --------
    >>> text = format_yuma(Almanac(name="x", prn=[5], health=[0], e=[0.0], toa=[0.0],
    ...     week=[38], i=[0.96], omega_dot=[0.0], sqrt_a=[5153.6], omega0=[0.0], omega=[0.0],
    ...     m0=[0.0]))
    >>> int(read_yuma(text, week_rollover=2).week[0])
    2086
    """
    if week_rollover is not None and reference_week is not None:
        raise InvalidParameterError(
            f"give week_rollover ({week_rollover}) or reference_week ({reference_week}), not both"
        )
    if week_rollover is not None:
        week_rollover = _week_parameter("week_rollover", week_rollover, 63)
    if reference_week is not None:
        reference_week = _week_parameter("reference_week", reference_week, 65535)
    src, text = _source_text(source)
    records: list[tuple[int, str, dict[str, tuple[float | int, int]]]] = []
    current: dict[str, tuple[float | int, int]] | None = None
    last_line = 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        previous_line, last_line = last_line, lineno
        if line.startswith("*"):
            m = _HEADER.match(line)
            if m is None:
                raise AlmanacFormatError(
                    src,
                    lineno,
                    f"malformed record header {quote(line)}; expected "
                    "'******** Week N almanac for PRN-xx ********'",
                )
            if current is not None:
                _check_complete(src, records[-1][0], previous_line, records[-1][1], current)
            current = {}
            records.append((lineno, f"{m['kind'].upper()}-{quote(m['id'])[1:-1]}", current))
            continue
        m = _FIELD.match(line)
        if m is None:
            raise AlmanacFormatError(
                src, lineno, f"expected 'key: value' or a record header, got {quote(line)}"
            )
        key = re.sub(r"\s+", "", m["key"]).lower()
        if key not in _KEYS:
            raise AlmanacFormatError(
                src,
                lineno,
                f"unknown key {quote(m['key'].strip())}; expected one of "
                + ", ".join(repr(lbl) for lbl in dict.fromkeys(_LABEL.values())),
            )
        if current is None:
            raise AlmanacFormatError(
                src, lineno, f"field {quote(m['key'].strip())} before the first record header"
            )
        fld, label = _KEYS[key]
        if fld in current:
            raise AlmanacFormatError(
                src,
                lineno,
                f"duplicated field {label!r} in record {records[-1][1]} "
                f"(already given on line {current[fld][1]})",
            )
        current[fld] = (_parse_value(src, lineno, fld, label, m["value"].strip()), lineno)
    if not records:
        raise AlmanacFormatError(
            src,
            None,
            "no almanac record found (empty file?); expected "
            "'******** Week N almanac for PRN-xx ********' records",
        )
    _check_complete(src, records[-1][0], last_line, records[-1][1], records[-1][2])

    columns: dict[str, list] = {fld: [] for fld in _REQUIRED}
    seen: dict[int, int] = {}
    for header_line, _, rec in records:
        prn, prn_line = rec["prn"]
        if prn in seen:
            raise AlmanacFormatError(
                src, prn_line, f"duplicated ID {prn} (also in the record of line {seen[prn]})"
            )
        seen[int(prn)] = header_line
        week, week_line = rec["week"]
        rec["week"] = (
            _resolve_week(int(week), src, week_line, week_rollover, reference_week),
            week_line,
        )
        _check_ranges(src, rec)
        for fld in _REQUIRED:
            columns[fld].append(rec[fld][0])
    return Almanac(name=name or f"YUMA {Path(src).name}", **columns)


def _parse_value(src: str, lineno: int, fld: str, label: str, value: str) -> float | int:
    if not value:
        raise AlmanacFormatError(src, lineno, f"missing value for {label!r}")
    if fld in _INT_FIELDS:
        if _INT.fullmatch(value) is None or len(value) > 20:  # 20 digits: beyond any range
            what = "an integer" if len(value) <= 20 else f"an integer in {_RANGES[fld][4]}"
            raise AlmanacFormatError(
                src, lineno, f"expected {what} for {label!r}, got {quote(value)}"
            )
        return int(value)
    if _FLOAT.fullmatch(value) is None:
        raise AlmanacFormatError(
            src, lineno, f"expected a number for {label!r}, got {quote(value)}"
        )
    return float(value)


def _check_complete(src: str, header_line: int, end_line: int, ident: str, rec: dict) -> None:
    missing = [_LABEL[f] for f in _REQUIRED if f not in rec]
    if missing:
        raise AlmanacFormatError(
            src,
            end_line,
            f"record {ident} (header on line {header_line}) ends without "
            + ", ".join(repr(m) for m in missing),
        )


def _check_ranges(src: str, rec: dict) -> None:
    for fld in _REQUIRED:
        value, lineno = rec[fld]
        if not _in_range(fld, value):
            what = f"in {_RANGES[fld][4]}"
            if fld == "sqrt_a" and value <= 0:
                what = "positive"
            raise AlmanacFormatError(
                src, lineno, f"{_LABEL[fld]!r} = {quote(value)}; expected a value {what}"
            )


# ----------------------------------------------------------------------------- YUMA writing

_WRITE_ORDER = (
    "prn",
    "health",
    "e",
    "toa",
    "i",
    "omega_dot",
    "sqrt_a",
    "omega0",
    "omega",
    "m0",
    "af0",
    "af1",
    "week",
)


def format_yuma(almanac: Almanac, *, label: str = "PRN", modulo_1024: bool = False) -> str:
    """The YUMA text of an almanac.

    Parameters
    ----------
    almanac : Almanac
        The elements to format.
    label : {"PRN", "SVID"}
        Word used in the record headers.
    modulo_1024 : bool
        Print week numbers modulo 1024 (see :func:`write_yuma`).

    Returns
    -------
    str
        One record per satellite, numbers in their shortest exact decimal form.

    Raises
    ------
    InvalidParameterError
        If ``label`` is not ``"PRN"`` or ``"SVID"``.

    Examples
    --------
    >>> alm = Almanac(name="x", prn=[3], health=[0], e=[0.0], toa=[0.0], week=[2086],
    ...               i=[0.95], omega_dot=[0.0], sqrt_a=[5153.7], omega0=[0.0],
    ...               omega=[0.0], m0=[0.0])
    >>> format_yuma(alm, modulo_1024=True).splitlines()[0]
    '******** Week 38 almanac for PRN-03 ********'
    """
    if label.upper() not in ("PRN", "SVID"):
        raise InvalidParameterError(f"label must be 'PRN' or 'SVID', got {label!r}")
    out = []
    for k in range(len(almanac)):
        week = int(almanac.week[k]) % 1024 if modulo_1024 else int(almanac.week[k])
        out.append(
            f"******** Week {week} almanac for {label.upper()}-{int(almanac.prn[k]):02d} ********"
        )
        for fld in _WRITE_ORDER:
            value = getattr(almanac, fld)[k]
            if fld == "week":
                text = str(week)
            elif fld == "health":
                text = f"{int(value):03d}"
            elif fld == "prn":
                text = f"{int(value):02d}"
            else:
                text = repr(float(value))  # shortest string that reads back exactly
            out.append(f"{_LABEL[fld] + ':':<27} {text}")
        out.append("")
    return "\n".join(out)


def write_yuma(
    almanac: Almanac, path: str | Path, *, label: str = "PRN", modulo_1024: bool = False
) -> Path:
    """Write an almanac as a YUMA file.

    Parameters
    ----------
    almanac : Almanac
        The elements to write.
    path : str or pathlib.Path
        Output file (overwritten).
    label : {"PRN", "SVID"}
        Word used in the record headers.
    modulo_1024 : bool
        Print week numbers modulo 1024, as broadcast-derived YUMA files do
        (then read back with ``week_rollover``); full weeks by default.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    InvalidParameterError
        If ``label`` is not ``"PRN"`` or ``"SVID"``.
    OSError
        If the file cannot be written.

    Notes
    -----
    Numbers are written with Python's shortest round-trip representation, so
    ``read_yuma(write_yuma(alm, p))`` reproduces every element exactly.
    Display labels are not part of the format and are not written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> alm = Almanac(name="x", prn=[3], health=[0], e=[0.004], toa=[61440.0], week=[2086],
    ...               i=[0.95], omega_dot=[-8e-9], sqrt_a=[5153.7], omega0=[-2.1],
    ...               omega=[0.3], m0=[1.234567890123456])
    >>> with tempfile.TemporaryDirectory() as d:
    ...     back = read_yuma(write_yuma(alm, pathlib.Path(d) / "x.alm"))
    >>> float(back.m0[0]) == 1.234567890123456
    True
    """
    path = Path(path)
    path.write_text(format_yuma(almanac, label=label, modulo_1024=modulo_1024), encoding="ascii")
    return path
