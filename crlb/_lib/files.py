"""Input files, read one way: bounded size, strict UTF-8, located parse errors, crlb's errors only.

Every reader of crlb (node-link networks, mobile scenarios, noise files, run
configurations, YUMA almanacs, position lists) reads its file with
:func:`read_text` and parses it with :func:`parse_json`, :func:`parse_toml` or
:func:`parse_yaml`. Whatever is wrong with the file, the reader raises a
:class:`~crlb.errors.CrlbError` subclass (chosen by the reader) whose message
starts with the file name and whose ``path``, ``line`` and ``column`` fields
are set where they are known; never ``OSError``, ``UnicodeDecodeError``,
``RecursionError`` or a parser's own exception:

- the path is missing, a directory, unreadable (permission denied, name too
  long, a NUL byte in it), or not a path at all;
- the file is larger than its limit (:data:`MAX_DATA_BYTES` for networks and
  mobile scenarios, :data:`MAX_SETTINGS_BYTES` for everything else): only
  ``limit + 1`` bytes are ever read, so ``/dev/zero`` is refused too;
- the bytes are not UTF-8 (a binary file, or text saved as latin-1): the
  message gives the offset, line and column of the first bad byte (a
  leading UTF-8 byte-order mark is skipped);
- the text is not valid JSON/TOML/YAML (line and column of the parser), is
  nested deeper than the parser can follow, holds an integer of more than
  4300 digits, or repeats a key in one object (JSON and YAML would keep the
  last value silently; TOML refuses it itself);
- YAML aliases (``*name``) are refused, and YAML is read with the safe loader
  only: no tag constructs a Python object.

>>> import pathlib, tempfile
>>> from crlb.errors import InvalidParameterError
>>> bad = pathlib.Path(tempfile.mkdtemp()) / "noise.json"
>>> _ = bad.write_bytes(b'{"veh": "caf\\xe9"}')
>>> try:
...     read_text(bad)
... except InvalidParameterError as exc:
...     print(str(exc)[len(str(bad)):].split(" is invalid")[0], "|", exc.line, exc.column)
: line 1 column 13: not UTF-8 text: byte 0xe9 at offset 12 | 1 13
"""

from __future__ import annotations

import json
import os
import re
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from crlb.errors import CrlbError, InvalidParameterError

from .quote import quote

__all__ = [
    "MAX_DATA_BYTES",
    "MAX_SETTINGS_BYTES",
    "ErrorFactory",
    "file_error",
    "parse_json",
    "parse_toml",
    "parse_yaml",
    "read_json",
    "read_text",
    "suffix",
]

MiB = 2**20
#: Largest network or mobile-scenario file read [bytes]: 512 MiB, about 1.5e6
#: nodes with their links (reading one that large takes about 6 GB and 45 s).
MAX_DATA_BYTES = 512 * MiB
#: Largest noise file, run configuration, almanac or position list read
#: [bytes]: 16 MiB, a thousand times a large real one.
MAX_SETTINGS_BYTES = 16 * MiB

#: Builds the reader's error: ``factory(problem, path=..., line=..., column=...)``.
ErrorFactory = Callable[..., CrlbError]


def file_error(cls: type[CrlbError]) -> ErrorFactory:
    """A factory of ``cls`` errors whose message reads ``"{path}: line L column C: {problem}"``.

    Examples
    --------
    >>> exc = file_error(InvalidParameterError)("Expecting value", path="a.json", line=2, column=5)
    >>> str(exc), exc.line
    ('a.json: line 2 column 5: Expecting value', 2)
    """

    def make(
        problem: str, *, path: str, line: int | None = None, column: int | None = None, **fields
    ) -> CrlbError:
        where = path
        if line is not None:
            where += f": line {line}" + (f" column {column}" if column is not None else "")
        return cls(f"{where}: {problem}", path=path, line=line, column=column, **fields)

    return make


def _factory(error: type[CrlbError] | ErrorFactory) -> ErrorFactory:
    if isinstance(error, type) and issubclass(error, CrlbError):
        return file_error(error)
    return error


def _size(n: int) -> str:
    return f"{n / MiB:.1f} MiB" if n >= MiB else f"{n} bytes"


def read_text(
    path: str | os.PathLike[str],
    *,
    error: type[CrlbError] | ErrorFactory = InvalidParameterError,
    limit: int = MAX_SETTINGS_BYTES,
    what: str = "file",
) -> str:
    """The text of the file ``path``, decoded as strict UTF-8.

    Parameters
    ----------
    path : str or path-like
        The file.
    error : CrlbError subclass or callable, optional
        The error to raise (a class taking a message and the fields, or an
        :data:`ErrorFactory`); :class:`~crlb.errors.InvalidParameterError`
        by default.
    limit : int, optional
        Largest size accepted [bytes] (:data:`MAX_SETTINGS_BYTES` by default).
    what : str, optional
        What the file is, for the size message (``"network file"``).

    Returns
    -------
    str
        The text, without a leading byte-order mark.

    Raises
    ------
    CrlbError
        Of the kind ``error`` makes, with ``path`` set (and ``line`` and
        ``column`` for undecodable bytes): see the module notes.

    Examples
    --------
    >>> try:
    ...     read_text("/nonexistent/net.json")
    ... except InvalidParameterError as exc:
    ...     print(exc, "|", exc.path)
    /nonexistent/net.json: no such file | /nonexistent/net.json
    """
    make = _factory(error)
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidParameterError(
            f"a file path must be a str or path-like, got {type(path).__name__} {quote(path)}",
            param="path",
        )
    name = os.fspath(path)
    if isinstance(name, bytes):
        name = os.fsdecode(name)
    data = _read_bytes(name, limit, what, make)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _decode_error(name, data, exc, make) from None
    return text[1:] if text.startswith("\ufeff") else text


def _read_bytes(name: str, limit: int, what: str, make: ErrorFactory) -> bytes:
    """At most ``limit`` bytes of the file ``name``, or the reader's error."""
    try:
        with open(name, "rb") as f:
            data = f.read(limit + 1)
            size = os.fstat(f.fileno()).st_size
    except FileNotFoundError:
        raise make("no such file", path=name) from None
    except IsADirectoryError:
        raise make("is a directory, not a file", path=name) from None
    except PermissionError:
        raise make("permission denied", path=name) from None
    except OSError as exc:
        raise make(f"cannot read it ({exc.strerror or exc})", path=name) from None
    except ValueError:  # a NUL byte in the name
        raise make("cannot read it (the path contains a NUL byte)", path=name) from None
    if len(data) > limit:
        actual = f" ({_size(size)})" if size > limit else ""
        raise make(
            f"larger than the {_size(limit)} accepted for a {what}{actual}; is it the right file?",
            path=name,
        )
    return data


def _decode_error(name: str, data: bytes, exc: UnicodeDecodeError, make: ErrorFactory):
    at = exc.start
    line = data.count(b"\n", 0, at) + 1
    column = at - (data.rfind(b"\n", 0, at) + 1) + 1
    return make(
        f"not UTF-8 text: byte 0x{data[at]:02x} at offset {at} is invalid; is it a binary "
        "file, or text saved in another encoding such as latin-1? Save it as UTF-8",
        path=name,
        line=line,
        column=column,
    )


# --------------------------------------------------------------------------- parsers


_TOO_DEEP = "nested too deeply to parse ({} inside each other, hundreds of levels deep)"


_DUPLICATE = object()  # first argument of the ValueError the JSON object hook raises


def _unique_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    obj = dict(pairs)
    if len(obj) != len(pairs):
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise ValueError(_DUPLICATE, key)
            seen.add(key)
    return obj


def _digits_error(exc: ValueError) -> str | None:
    """The message of Python's limit on the digits of an integer, in the reader's words."""
    if "integer string conversion" in str(exc):
        return "a number has more than 4300 digits"
    return None


def parse_json(
    text: str, *, path: str, error: type[CrlbError] | ErrorFactory = InvalidParameterError
) -> Any:
    """Parse JSON text read from the file ``path``.

    ``NaN`` and ``Infinity`` are read as Python's JSON reader reads them
    (a network's ``torus`` may be infinite along an axis); whether a value
    may be non-finite is for the reader of each key to decide.

    Raises
    ------
    CrlbError
        Of the kind ``error`` makes: a syntax error (``line`` and ``column``
        set), a key repeated in one object, nesting too deep to parse, or an
        integer of more than 4300 digits.

    Examples
    --------
    >>> parse_json('{"a": [1, 2.5, null]}', path="a.json")
    {'a': [1, 2.5, None]}
    >>> parse_json('{"anchor": false, "anchor": true}', path="a.json")
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: a.json: the key 'anchor' appears twice in one object
    """
    make = _factory(error)
    try:
        return json.loads(text, object_pairs_hook=_unique_object)
    except json.JSONDecodeError as exc:
        raise make(exc.msg, path=path, line=exc.lineno, column=exc.colno) from None
    except RecursionError:
        raise make(_TOO_DEEP.format("arrays or objects"), path=path) from None
    except ValueError as exc:
        if exc.args and exc.args[0] is _DUPLICATE:
            problem = f"the key {quote(exc.args[1])} appears twice in one object"
        else:
            problem = _digits_error(exc) or str(exc)
        raise make(problem, path=path) from None


def read_json(
    path: str | os.PathLike[str],
    *,
    error: type[CrlbError] | ErrorFactory = InvalidParameterError,
    limit: int = MAX_SETTINGS_BYTES,
    what: str = "JSON file",
) -> Any:
    """:func:`read_text` then :func:`parse_json`: the parsed JSON file ``path``.

    Examples
    --------
    >>> import tempfile
    >>> bad = Path(tempfile.mkdtemp()) / "bad.json"
    >>> _ = bad.write_text('{"nodes": [1,\\n  2,,\\n]}')
    >>> try:
    ...     read_json(bad)
    ... except InvalidParameterError as exc:
    ...     print(exc.line, exc.column, str(exc).endswith("line 2 column 5: Expecting value"))
    2 5 True
    """
    text = read_text(path, error=error, limit=limit, what=what)
    return parse_json(text, path=os.fspath(path), error=error)


_TOML_AT = re.compile(r"\(at line (\d+), column (\d+)\)$")


def parse_toml(
    text: str, *, path: str, error: type[CrlbError] | ErrorFactory = InvalidParameterError
) -> dict[str, Any]:
    """Parse TOML text read from the file ``path``.

    Raises
    ------
    CrlbError
        Of the kind ``error`` makes: a syntax error (``line`` and ``column``
        set; TOML itself refuses a repeated key), nesting too deep to parse,
        or an integer of more than 4300 digits.

    Examples
    --------
    >>> parse_toml("seed = 3", path="run.toml")
    {'seed': 3}
    >>> try:
    ...     parse_toml("seed = 3\\nseed = 4\\n", path="run.toml")
    ... except InvalidParameterError as exc:
    ...     print(exc.line, exc.column)
    2 9
    """
    make = _factory(error)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        m = _TOML_AT.search(message)
        line = getattr(exc, "lineno", None) or (int(m[1]) if m else None)
        column = getattr(exc, "colno", None) or (int(m[2]) if m else None)
        problem = _TOML_AT.sub("", message).strip() if m else message
        raise make(problem, path=path, line=line, column=column) from None
    except RecursionError:
        raise make(_TOO_DEEP.format("arrays or tables"), path=path) from None
    except ValueError as exc:
        raise make(_digits_error(exc) or str(exc), path=path) from None


def parse_yaml(
    text: str, *, path: str, error: type[CrlbError] | ErrorFactory = InvalidParameterError
) -> Any:
    """Parse YAML text read from the file ``path`` (PyYAML's safe loader, no aliases).

    Raises
    ------
    CrlbError
        Of the kind ``error`` makes: PyYAML is not installed, a syntax error
        (``line`` and ``column`` set), a tag other than YAML's plain types
        (no Python object is ever built), an alias, a repeated key, nesting
        too deep, or an integer of more than 4300 digits.

    Examples
    --------
    >>> parse_yaml("seed: 3\\nscenario: {sigma_r: 2.0}", path="run.yaml")
    {'seed': 3, 'scenario': {'sigma_r': 2.0}}
    >>> try:
    ...     parse_yaml("a: &x [1]\\nb: *x\\n", path="run.yaml")
    ... except InvalidParameterError as exc:
    ...     print(exc)
    run.yaml: line 2 column 4: aliases (*name) are not accepted
    """
    make = _factory(error)
    try:
        import yaml
    except ImportError:
        raise make("reading YAML needs PyYAML (pip install pyyaml); use TOML", path=path) from None
    try:
        return yaml.load(text, Loader=_strict_loader(yaml))  # a SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = ", ".join(str(s) for s in (exc.context, exc.problem) if s)
        line, column = (mark.line + 1, mark.column + 1) if mark is not None else (None, None)
        raise make(problem or "invalid YAML", path=path, line=line, column=column) from None
    except yaml.YAMLError as exc:
        raise make(f"invalid YAML ({quote(str(exc))})", path=path) from None
    except RecursionError:
        raise make(_TOO_DEEP.format("lists or mappings"), path=path) from None
    except ValueError as exc:
        raise make(_digits_error(exc) or str(exc), path=path) from None


_LOADER: dict[str, type] = {}


def _strict_loader(yaml) -> type:
    """PyYAML's SafeLoader without aliases and with repeated keys refused (built once)."""
    if "loader" in _LOADER:
        return _LOADER["loader"]

    class StrictLoader(yaml.SafeLoader):
        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise yaml.composer.ComposerError(
                    None, None, "aliases (*name) are not accepted", mark
                )
            return super().compose_node(parent, index)

        def construct_mapping(self, node, deep=False):
            mapping = super().construct_mapping(node, deep=deep)
            if len(mapping) != len(node.value):
                seen = set()
                for key_node, _ in node.value:
                    key = self.construct_object(key_node, deep=True)
                    if key in seen:
                        raise yaml.constructor.ConstructorError(
                            None,
                            None,
                            f"the key {quote(key)} appears twice in one mapping",
                            key_node.start_mark,
                        )
                    seen.add(key)
            return mapping

    _LOADER["loader"] = StrictLoader
    return StrictLoader


def suffix(path: str | os.PathLike[str]) -> str:
    """The lower-case suffix of ``path`` (``".json"``), for readers that choose a parser by it."""
    return Path(os.fspath(path)).suffix.lower() if isinstance(path, (str, os.PathLike)) else ""
