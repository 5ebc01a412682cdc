"""Noise models from plain data (TOML/JSON files, CLI flags).

A noise specification is a mapping with a ``type`` key::

    {"type": "gaussian", "sigma": 1.0}                      # loc optional
    {"type": "exgaussian", "sigma": 1.0, "tau": 5.0}        # loc optional
    {"type": "los_nlos", "alpha": 0.5, "los": {...}, "nlos": {...}}
    {"type": "mixture", "weights": [0.3, 0.7], "components": [{...}, {...}]}

A noise *file* maps link classes to specifications (TOML or JSON)::

    [veh]
    type = "los_nlos"
    alpha = 0.5
    los = { type = "gaussian", sigma = 1.0 }
    nlos = { type = "exgaussian", sigma = 1.0, tau = 5.0 }

    [sat]
    type = "gaussian"
    sigma = 10.0

Errors name the key path (``veh.nlos.tau``) and, for files, the file, in the message and
as the fields ``exc.param`` and ``exc.path`` (see :class:`crlb.errors.CrlbError`).

Values follow crlb's one rule for types: numbers are JSON/TOML numbers
(``sigma = "1.5"`` and ``sigma = true`` are errors), the type is a string.
Specifications nest (``los_nlos`` and ``mixture`` hold specifications) at most
:data:`MAX_NESTING` levels deep. A file is read as strict UTF-8, at most
16 MiB (:mod:`crlb._lib.files`).

The location is ``loc`` in every type, as in the models. Files written before
the rename may give a Gaussian's location as ``mean``: it is still read, with a
:class:`FutureWarning` asking for ``loc`` (giving both is an error).

Examples
--------
>>> noise_from_spec({"type": "exgaussian", "sigma": 1.0, "tau": 5.0})
ExGaussian(sigma=1.0, tau=5.0, loc=0.0)
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from pathlib import Path

from crlb._lib.files import parse_json, parse_toml, read_text, suffix
from crlb._lib.quote import quote
from crlb.errors import InvalidParameterError

from ._models import ExGaussian, Gaussian, Mixture, NoiseModel, Uniform, los_nlos

__all__ = ["MAX_NESTING", "load_noise_file", "noise_from_spec"]

#: Deepest nesting of specifications (a mixture of mixtures of ...) accepted.
MAX_NESTING = 16

_KEYS = {
    "gaussian": ({"sigma"}, {"loc"}),
    "exgaussian": ({"sigma", "tau"}, {"loc"}),
    "uniform": ({"low", "high"}, set()),
    "los_nlos": ({"alpha", "los", "nlos"}, set()),
    "mixture": ({"weights", "components"}, set()),
}


def noise_from_spec(spec: Mapping, where: str = "noise") -> NoiseModel:
    """Build a noise model from a specification mapping (see the module docstring).

    Parameters
    ----------
    spec : Mapping
        A table with a ``type`` key (``gaussian``, ``exgaussian``, ``uniform``,
        ``los_nlos``, ``mixture``) and that type's parameters, in measurement
        units; ``los_nlos`` and ``mixture`` nest further specifications.
    where : str, default "noise"
        The key path of ``spec`` in the caller's data, used in error messages
        and in ``exc.param``.

    Returns
    -------
    NoiseModel
        The model the specification describes.

    Raises
    ------
    InvalidParameterError
        For a missing or unknown type or key, both ``loc`` and its deprecated
        name ``mean``, or a parameter outside its domain; the message starts
        with the key path (``noise.nlos.tau``), and ``exc.param`` holds the
        key path of the value at fault.

    Examples
    --------
    >>> noise_from_spec({"type": "los_nlos", "alpha": 0.5, "los": {"type": "gaussian", "sigma": 1},
    ...                  "nlos": {"type": "exgaussian", "sigma": 1, "tau": 5}}).weights
    (0.5, 0.5)
    >>> noise_from_spec({"type": "exgaussian", "sigma": 1.0, "tau": 0.0}, "veh")
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: veh: ExGaussian: tau must be > 0, got 0.0 ...
    >>> try:
    ...     noise_from_spec({"type": "los_nlos", "alpha": 0.5, "los": {"type": "gaussian",
    ...                      "sigma": 1.0}, "nlos": {"type": "exgaussian", "sigma": -1.0,
    ...                      "tau": 5.0}}, "veh")
    ... except InvalidParameterError as exc:
    ...     print(exc.param)
    veh.nlos.sigma
    """
    return _from_spec(spec, where, None)


def _from_spec(spec: Mapping, key: str, path: str | None, depth: int = 0) -> NoiseModel:
    """The model of ``spec``, found at ``key`` (a key path) in the file ``path`` (or None)."""
    where = f"{path}: {key}" if path else key

    def error(message: str, param: str = key) -> InvalidParameterError:
        return InvalidParameterError(message, param=param, path=path)

    if not isinstance(spec, Mapping):
        raise error(f"{where}: expected a table with a 'type' key, got {quote(spec)}")
    if depth >= MAX_NESTING:
        raise error(f"{where}: specifications nested more than {MAX_NESTING} levels deep")
    kind = spec.get("type")
    if not isinstance(kind, str) or kind not in _KEYS:
        raise error(
            f"{where}.type: unknown noise type {quote(kind)} (known: {', '.join(sorted(_KEYS))})",
            f"{key}.type",
        )
    if kind == "gaussian" and "mean" in spec:
        spec = _renamed_keys(spec, where, error)
    required, optional = _KEYS[kind]
    keys = set(spec) - {"type"}
    if missing := required - keys:
        raise error(f"{where}: {kind} needs key(s) {', '.join(sorted(missing))}")
    if unknown := keys - required - optional:
        names = sorted(k if isinstance(k, str) and len(k) <= 40 else quote(k) for k in unknown)
        raise error(f"{where}: unknown key(s) {', '.join(names)} for {kind}")
    parts: list[NoiseModel] = []  # the nested models, built first: their errors name themselves
    if kind == "los_nlos":
        parts = [_from_spec(spec[k], f"{key}.{k}", path, depth + 1) for k in ("los", "nlos")]
    elif kind == "mixture":
        comps = spec["components"]
        if not isinstance(comps, list):
            raise error(
                f"{where}.components: expected a list, got {quote(comps)}", f"{key}.components"
            )
        parts = [
            _from_spec(c, f"{key}.components[{i}]", path, depth + 1) for i, c in enumerate(comps)
        ]
    try:
        if kind == "gaussian":
            return Gaussian(spec["sigma"], loc=spec.get("loc", 0.0))
        if kind == "exgaussian":
            return ExGaussian(spec["sigma"], tau=spec["tau"], loc=spec.get("loc", 0.0))
        if kind == "uniform":
            return Uniform(spec["low"], high=spec["high"])
        if kind == "los_nlos":
            return los_nlos(spec["alpha"], *parts)
        return Mixture(parts, weights=spec["weights"])
    except InvalidParameterError as exc:  # the constructor names its own parameter
        raise error(f"{where}: {exc}", f"{key}.{exc.param}" if exc.param else key) from None


def _renamed_keys(spec: Mapping, where: str, error) -> Mapping:
    """A Gaussian ``spec`` with its deprecated key ``mean`` read as ``loc``."""
    if "loc" in spec:
        raise error(f"{where}: give loc (mean is its deprecated name), not both")
    warnings.warn(
        f"{where}.mean: the key 'mean' of a gaussian is deprecated, write 'loc'",
        FutureWarning,
        stacklevel=4,
    )
    renamed = {k: v for k, v in spec.items() if k != "mean"}
    renamed["loc"] = spec["mean"]
    return renamed


def load_noise_file(path: str | Path) -> dict[str, NoiseModel]:
    """Read ``{link_class: model}`` from a TOML or JSON file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file: JSON if its suffix is ``.json``, TOML otherwise. Each top-level
        table is a link class holding one specification (see :func:`noise_from_spec`).

    Returns
    -------
    dict of str to NoiseModel
        One model per link class, in file order.

    Raises
    ------
    InvalidParameterError
        If the file cannot be read or is not UTF-8 text (``exc.path`` set), is
        not valid TOML/JSON (``exc.path``, ``exc.line`` and ``exc.column``),
        holds no link class, or a specification is
        invalid; the message names the file and the key path, and so do
        ``exc.path`` and ``exc.param`` (``"veh.nlos.tau"``).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = pathlib.Path(d) / "noise.toml"
    ...     _ = f.write_text("[sat]\\ntype = 'gaussian'\\nsigma = 10.0\\n")
    ...     load_noise_file(f)
    {'sat': Gaussian(sigma=10.0, loc=0.0)}
    """
    text = read_text(path, what="noise file")
    name = str(path)
    data = parse_json(text, path=name) if suffix(path) == ".json" else parse_toml(text, path=name)
    if not isinstance(data, Mapping) or not data:
        raise InvalidParameterError(
            f"{name}: expected a table of link classes, got {quote(data)}", path=name
        )
    return {str(cls): _from_spec(spec, str(cls), name) for cls, spec in data.items()}
