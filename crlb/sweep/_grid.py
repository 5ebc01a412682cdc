"""Parameter grids and unit seeds (private helper of :mod:`crlb.sweep`).

A grid is normalized once into a :class:`Grid`: its points as plain Python
scalars (``1`` and ``1.0`` are the same point), each point's canonical JSON
key (which seeds the point's units and identifies them in a store), and the
layout of the result (one dimension per parameter, or a ``point`` dimension
for an explicit list of points).
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError

from ._executors import Params, spawn_key
from ._store import canonical_json

__all__ = ["Grid", "make_grid", "unit_seed"]

RESERVED = ("replicate", "point")
"""Names run_sweep uses for its own dimensions."""


def _canonical_value(name: str, v: Any) -> bool | int | float | str:
    """A grid value as a plain Python scalar, or an error naming it."""
    if isinstance(v, bool | np.bool_):
        return bool(v)
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        f = float(v)
        if not math.isfinite(f):
            raise InvalidParameterError(f"grid parameter {name!r} has non-finite value {v!r}")
        return f
    if isinstance(v, str):
        return str(v)
    raise InvalidParameterError(
        f"grid parameter {name!r} has value {v!r} of type {type(v).__name__}; sweep "
        "parameters are numbers, booleans or strings (build objects such as noise "
        "models inside the task from them)"
    )


def _kind(v: bool | int | float | str) -> str:
    return "bool" if isinstance(v, bool) else "str" if isinstance(v, str) else "number"


def _point_key(point: Mapping[str, Any]) -> str:
    """Canonical JSON of a point; integral floats hash like ints (1.0 is 1)."""
    norm = {
        k: int(v) if isinstance(v, float) and v.is_integer() and abs(v) < 2**63 else v
        for k, v in point.items()
    }
    return canonical_json(norm)


def unit_seed(
    params: Mapping[str, Any],
    replicate: int,
    *,
    seed: int = 0,
    common_random_numbers: bool = False,
) -> np.random.SeedSequence:
    """The seed of one unit of a sweep: ``default_rng`` of it is what the task receives.

    Parameters
    ----------
    params : mapping
        The grid point (parameter name -> number, boolean or string).
    replicate : int
        Replicate index (0-based).
    seed : int
        Root seed of the sweep (``ds.attrs["sweep_seed"]`` of a result).
    common_random_numbers : bool
        As in :func:`run_sweep`: the seed then ignores ``params``.

    Returns
    -------
    numpy.random.SeedSequence
        ``SeedSequence(seed, spawn_key=(h0, h1, h2, h3, replicate))`` where
        ``h`` are the first 16 bytes of the SHA-256 of the point's canonical
        JSON, or ``spawn_key=(replicate,)`` with common random numbers.

    Examples
    --------
    >>> from crlb.sweep import unit_seed
    >>> a = unit_seed({"n": 4, "sigma": 0.5}, 3, seed=1)
    >>> a.spawn_key == unit_seed({"sigma": 0.5, "n": 4.0}, 3, seed=1).spawn_key
    True
    """
    point = {str(k): _canonical_value(str(k), v) for k, v in params.items()}
    rep = integer("replicate", replicate, minimum=0)
    entropy = integer("seed", seed, minimum=0)
    return np.random.SeedSequence(
        entropy, spawn_key=spawn_key(_point_key(point), rep, common_random_numbers)
    )


@dataclass(frozen=True, eq=False)
class Grid:
    """Normalized grid: points in order, their keys, and how to lay them out."""

    names: tuple[str, ...]
    points: tuple[Params, ...]
    keys: tuple[str, ...]
    dims: tuple[str, ...]  # the parameter names (Cartesian) or ("point",)
    shape: tuple[int, ...]
    coords: dict[str, Any]


def _values(name: str, values: Any) -> list[bool | int | float | str]:
    if isinstance(values, str | bytes | Mapping | set | frozenset) or not isinstance(
        values, Sequence | np.ndarray | range
    ):
        hint = " (a set has no order)" if isinstance(values, set | frozenset) else ""
        raise InvalidParameterError(
            f"grid[{name!r}] must be a list of values{hint}, got {values!r}"
        )
    if isinstance(values, np.ndarray) and values.ndim != 1:
        raise InvalidParameterError(f"grid[{name!r}] must be 1-D, got shape {values.shape}")
    out = [_canonical_value(name, v) for v in values]
    if not out:
        raise InvalidParameterError(f"grid[{name!r}] is an empty list: give at least one value")
    kinds = {_kind(v) for v in out}
    if len(kinds) > 1:
        raise InvalidParameterError(
            f"grid[{name!r}] mixes {' and '.join(sorted(kinds))} values: {out!r}"
        )
    return out


def _check_name(name: Any) -> str:
    if not isinstance(name, str) or not name:
        raise InvalidParameterError(f"grid parameter names must be non-empty strings, got {name!r}")
    if name in RESERVED:
        raise InvalidParameterError(f"grid parameter name {name!r} is reserved by run_sweep")
    return name


def _cartesian(grid: Mapping[str, Any]) -> tuple[tuple[str, ...], tuple[Params, ...], Any]:
    """Names, points and layout ``(dims, shape, coords)`` of ``{name: [values]}``."""
    if not grid:
        raise InvalidParameterError(
            "grid is empty: give at least one parameter and its values, e.g. {'n': [10]}"
        )
    names = tuple(_check_name(n) for n in grid)
    values = [_values(n, grid[n]) for n in names]
    points = tuple(dict(zip(names, combo)) for combo in itertools.product(*values))
    coords = {n: np.asarray(v) for n, v in zip(names, values)}
    return names, points, (names, tuple(len(v) for v in values), coords)


def _point_list(grid: Sequence[Any]) -> tuple[tuple[str, ...], tuple[Params, ...], Any]:
    """Names, points and layout ``(dims, shape, coords)`` of ``[{name: value}, ...]``."""
    if not grid:
        raise InvalidParameterError("grid is an empty list of points")
    first = grid[0]
    if not isinstance(first, Mapping) or not first:
        raise InvalidParameterError(
            f"grid[0] must be a non-empty dict of parameters, got {first!r}"
        )
    names = tuple(_check_name(n) for n in first)
    points = []
    for i, p in enumerate(grid):
        if not isinstance(p, Mapping) or set(p) != set(names):
            raise InvalidParameterError(
                f"grid[{i}] = {p!r} must be a dict with the parameters of grid[0]: {names}"
            )
        points.append({n: _canonical_value(n, p[n]) for n in names})
    for n in names:
        kinds = {_kind(p[n]) for p in points}
        if len(kinds) > 1:
            raise InvalidParameterError(
                f"grid parameter {n!r} mixes {' and '.join(sorted(kinds))} values"
            )
    coords = {n: ("point", np.asarray([p[n] for p in points])) for n in names}
    return names, tuple(points), (("point",), (len(points),), coords)


def _check_unique(points: Sequence[Params], keys: Sequence[str]) -> None:
    seen: dict[str, int] = {}
    for i, k in enumerate(keys):
        if k in seen:
            raise InvalidParameterError(
                f"grid has the point {points[i]} twice (points {seen[k]} and {i})"
            )
        seen[k] = i


def make_grid(grid: Any) -> Grid:
    """Normalize a ``{name: [values]}`` or ``[{name: value}, ...]`` grid, or raise naming
    what is wrong with it."""
    if isinstance(grid, Mapping):
        names, points, (dims, shape, coords) = _cartesian(grid)
    elif isinstance(grid, Sequence) and not isinstance(grid, str | bytes):
        names, points, (dims, shape, coords) = _point_list(grid)
    else:
        raise InvalidParameterError(
            f"grid must be a dict of parameter -> list of values or a list of dicts, got {grid!r}"
        )
    keys = tuple(_point_key(p) for p in points)
    _check_unique(points, keys)
    return Grid(names, points, keys, dims, shape, coords)
