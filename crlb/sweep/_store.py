"""On-disk store of a parameter sweep (private helper of :mod:`crlb.sweep`).

A store is a directory::

    study.json        what study this is: task, root seed, version, seeding scheme
    units/*.npz       one file per completed chunk of units, written atomically
    result.nc         the consolidated dataset of the last completed run

A chunk file holds the study fingerprint, the canonical JSON key of each unit's
grid point, each unit's replicate index, and one array per task output whose
first axis runs over the units. Units are identified by their parameter values,
not by their position in a grid, so a store serves any later grid that contains
the same points (an extended grid, more replicates, another order).

Every file is written to a temporary file in the same directory, flushed,
``fsync``-ed and renamed over its final name with :func:`os.replace`, which is
atomic on POSIX and Windows: a kill at any moment leaves either the complete
file or none. A chunk file that cannot be read back, or whose content does not
fit the study (a truncated zip, a bad CRC, a missing member, ragged lengths, a
foreign fingerprint, a unit twice), is renamed to ``*.corrupt`` with a
:class:`SweepStoreWarning`, and its units are computed again. Two chunk files
that hold different values for the same unit make the store inconsistent:
:func:`crlb.sweep.run_sweep` refuses it with a :class:`~crlb.errors.SweepError`
naming both files (see :mod:`crlb.sweep._assemble`).

A store that cannot be written (a read-only directory or file system) is
still read: the units it holds are used, the others are computed and
returned but not saved, with one :class:`SweepStoreWarning` that says so. A
write that fails during a run (the disk is full) does the same from then on.

A store is trusted input. The checks above catch accidents (a kill, a
truncated copy, a file of another study, a task changed without a new
``version``); a chunk file forged to hold wrong values with valid checksums
and the study's fingerprint is not detected.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from crlb._lib.outputs import output_directory, writable_directory
from crlb.errors import InvalidParameterError, SweepStoreWarning

__all__ = ["FORMAT", "Chunk", "Store", "SweepStoreWarning", "canonical_json", "check_store_path"]

FORMAT = "crlb.sweep/1"
"""Version of the seeding scheme and of the store layout; part of every fingerprint."""

_STUDY = "study.json"
_UNITS = "units"
_RESULT = "result.nc"
_OUT = "out:"  # prefix of the output members of a chunk file


def canonical_json(obj: Any) -> str:
    """Deterministic JSON text of ``obj`` (sorted keys, no spaces, ASCII only)."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False
    )


@dataclass(frozen=True)
class Chunk:
    """The units of one chunk file: keys and replicates (length n) and outputs (n, ...)."""

    path: Path
    keys: np.ndarray
    replicates: np.ndarray
    outputs: dict[str, np.ndarray]


def _fsync_dir(path: Path) -> None:
    """Make a rename in ``path`` durable (a no-op where directories cannot be opened)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # Windows: directories cannot be opened; rename is durable there
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path: Path, write: Callable[[str], None]) -> None:
    """Write ``path`` atomically: ``write(tmp)`` fills a temporary file beside it, which is
    synced to disk and renamed over ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


def check_store_path(root: str | os.PathLike[str], *, param: str = "store") -> Path:
    """Check, before any work, that ``root`` can be a store: an existing directory (which
    may be read-only: it is then only read) or a directory that can be created.

    Raises
    ------
    InvalidParameterError
        ``root`` is a file, or it does not exist and cannot be created (the
        message names ``param`` and the path).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.NamedTemporaryFile() as f:
    ...     check_store_path(Path(f.name) / "store", param="--store")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: --store .../store: the directory cannot be created: ...
    """
    p = Path(root)
    if p.is_dir():
        return p
    return output_directory(p, param=param)


class Store:
    """A sweep store directory bound to one study.

    Parameters
    ----------
    root : path
        The store directory; created if missing. An existing directory must be
        empty or a store.
    study : mapping
        JSON-serializable description of the study (task, seed, version, ...);
        its canonical JSON is hashed into the fingerprint.
    overwrite : bool
        Discard the stored results of whatever study the directory holds.

    Attributes
    ----------
    writable : bool
        Whether completed chunks are saved. False for a store that cannot be
        written (it is only read), or after a write failed.

    Raises
    ------
    InvalidParameterError
        If the directory holds another study (and ``overwrite`` is false), is
        not a store, is a file, or cannot be created; or is a new or empty
        directory that cannot be written.
    """

    def __init__(self, root: str | os.PathLike[str], study: Mapping[str, Any], *, overwrite: bool):
        self.root = Path(root)
        self.study = dict(study)
        self.fingerprint = hashlib.sha256(canonical_json(self.study).encode()).hexdigest()
        self.units = self.root / _UNITS
        if self.root.exists() and not self.root.is_dir():
            raise InvalidParameterError(
                f"store={str(self.root)!r} is a file, not a directory",
                param="store",
                path=str(self.root),
            )
        check_store_path(self.root)
        study_file = self.root / _STUDY
        if study_file.exists():
            if overwrite:
                try:
                    self._clear()
                except OSError as exc:
                    raise InvalidParameterError(
                        f"store={str(self.root)!r}: cannot discard the stored results "
                        f"({exc.strerror or exc})",
                        param="store",
                        path=str(self.root),
                    ) from exc
            else:
                self._check(study_file)
        elif self.root.exists() and any(self.root.iterdir()):
            raise InvalidParameterError(
                f"store={str(self.root)!r} is a non-empty directory that is not a sweep store "
                f"(it has no {_STUDY}); give a new or empty directory",
                param="store",
                path=str(self.root),
            )
        self.writable = self._prepare(study_file)

    def _prepare(self, study_file: Path) -> bool:
        """Make ``units/`` and ``study.json`` if missing; whether the store can be written."""
        try:
            self.units.mkdir(parents=True, exist_ok=True)
            if not study_file.exists():
                text = json.dumps({**self.study, "fingerprint": self.fingerprint}, indent=1)
                atomic_write(study_file, lambda tmp: Path(tmp).write_text(text))
        except OSError as exc:
            if not study_file.exists():  # nothing to read, and nothing can be saved
                raise InvalidParameterError(
                    f"store={str(self.root)!r} cannot be written ({exc.strerror or exc})",
                    param="store",
                    path=str(self.root),
                ) from exc
            return False
        return writable_directory(self.units)

    def read_only_warning(self, n_units: int, why: str, *, stacklevel: int) -> None:
        """Warn that ``n_units`` units are computed but not saved, and stop saving."""
        self.writable = False
        warnings.warn(
            f"sweep store: the store at {self.root} {why}: the units it holds are used; the "
            f"{n_units} unit(s) not saved yet are computed and returned but not saved",
            SweepStoreWarning,
            stacklevel=stacklevel + 1,
        )

    def _check(self, study_file: Path) -> None:
        try:
            stored = json.loads(study_file.read_text())
            if not isinstance(stored, dict):
                raise ValueError("not a JSON object")
        except (OSError, ValueError) as exc:
            raise InvalidParameterError(
                f"store={str(self.root)!r}: cannot read {study_file}: {exc}; "
                "pass overwrite=True to discard the store"
            ) from exc
        differ = [
            f"{k}: {stored.get(k)!r} stored, {v!r} requested"
            for k, v in self.study.items()
            if stored.get(k) != v
        ]
        if differ:
            raise InvalidParameterError(
                f"store={str(self.root)!r} holds the results of a different study "
                f"({'; '.join(differ)}); use another store directory, change nothing, "
                "or pass overwrite=True to discard the stored results"
            )

    def _clear(self) -> None:
        """Remove the files this module writes (and nothing else)."""
        if self.units.is_dir():
            for p in self.units.iterdir():
                if p.suffix in (".npz", ".corrupt", ".tmp"):
                    p.unlink()
        for name in (_STUDY, _RESULT):
            with contextlib.suppress(FileNotFoundError):
                (self.root / name).unlink()

    # ------------------------------------------------------------------ chunks

    def chunks(self) -> Iterator[Chunk]:
        """Every valid chunk file of the store; invalid ones are set aside with a warning."""
        for path in sorted(self.units.glob("*.npz")):
            try:
                chunk = self._read(path)
            except Exception as exc:  # any failure to read a file means: compute it again
                bad = path.with_name(path.name + ".corrupt")
                moved = f"moved to {bad.name}"
                try:
                    os.replace(path, bad)
                except OSError:  # a read-only store: leave it, skip it
                    moved = "left in place (the store is read-only)"
                warnings.warn(
                    f"sweep store: chunk file {path} is unreadable or foreign ({exc}); "
                    f"{moved}, its units are computed again",
                    SweepStoreWarning,
                    stacklevel=3,
                )
                continue
            yield chunk

    def _read(self, path: Path) -> Chunk:
        with np.load(path, allow_pickle=False) as z:
            members = {name: z[name] for name in z.files}  # reads all: CRCs are checked here
        for name in ("fingerprint", "keys", "replicates"):
            if name not in members:
                raise ValueError(f"member {name!r} missing")
        if str(members["fingerprint"]) != self.fingerprint:
            raise ValueError("fingerprint of another study")
        keys, reps = members["keys"], members["replicates"]
        if keys.ndim != 1 or keys.dtype.kind != "U":
            raise ValueError("keys is not a 1-D string array")
        if reps.ndim != 1 or reps.dtype.kind not in "iu" or len(reps) != len(keys):
            raise ValueError("replicates is not an integer array as long as keys")
        if len(keys) == 0 or (reps < 0).any():
            raise ValueError("no units or a negative replicate")
        if len({(str(k), int(r)) for k, r in zip(keys, reps)}) != len(keys):
            raise ValueError("a unit appears twice")
        outputs = {n[len(_OUT) :]: a for n, a in members.items() if n.startswith(_OUT)}
        if not outputs:
            raise ValueError("no outputs")
        for name, a in outputs.items():
            if a.ndim == 0 or len(a) != len(keys):
                raise ValueError(f"output {name!r} does not have one row per unit")
            if a.dtype.kind not in "biuf":
                raise ValueError(f"output {name!r} has dtype {a.dtype}, not a real number type")
        return Chunk(path, keys, reps, outputs)

    def write_chunk(
        self, keys: Sequence[str], replicates: Sequence[int], outputs: Mapping[str, np.ndarray]
    ) -> Path:
        """Write one completed chunk atomically; its name is a hash of its units."""
        ident = hashlib.sha256(
            canonical_json([self.fingerprint, list(keys), list(replicates)]).encode()
        )
        path = self.units / f"{ident.hexdigest()[:32]}.npz"
        members = {
            "fingerprint": np.array(self.fingerprint),
            "keys": np.array(list(keys), dtype=str),
            "replicates": np.asarray(replicates, dtype=np.int64),
            **{_OUT + name: np.asarray(a) for name, a in outputs.items()},
        }

        def write(tmp: str) -> None:
            with open(tmp, "wb") as f:  # a file object: savez would append .npz to a name
                np.savez(f, **members)

        atomic_write(path, write)
        return path

    def write_result(self, ds: Any) -> Path:
        """Write the consolidated dataset to ``result.nc`` atomically."""
        path = self.root / _RESULT
        atomic_write(path, ds.to_netcdf)
        return path
