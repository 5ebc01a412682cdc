"""Sweep stores that disagree with themselves or cannot be written (issue 11, class 9), and
store paths checked before any unit runs (class 5).

The oracle is a serial run without a store; ``log()`` counts the units computed."""

from __future__ import annotations

import errno
import json
import os
import warnings

import numpy as np
import pytest

xr = pytest.importorskip("xarray")

from crlb.errors import InvalidParameterError  # noqa: E402
from crlb.sweep import SweepError, SweepStoreWarning, _store, run_sweep  # noqa: E402
from tests.sweep import sweep_tasks  # noqa: E402

GRID = {"a": [0, 1, 2, 3], "b": ["u", "v"]}


@pytest.fixture
def log(tmp_path, monkeypatch):
    path = tmp_path / "calls.log"
    monkeypatch.setenv("CRLB_SWEEP_TEST_LOG", str(path))
    return lambda: path.read_text().splitlines() if path.exists() else []


def _serial(**kw):
    kw.setdefault("replicates", 3)
    return run_sweep(sweep_tasks.mixed_task, GRID, workers=1, quiet=True, **kw)


def _copy_chunk(src, dst, change=None):
    """Write chunk file ``src`` again as ``dst``, with ``change(members)`` applied."""
    z = dict(np.load(src))
    if change is not None:
        change(z)
    with open(dst, "wb") as f:
        np.savez(f, **z)


# ---------------------------------------------------------------------- conflicting chunks


@pytest.mark.parametrize("name", ["000.npz", "zzz.npz"])  # sorted before or after the original
def test_two_files_with_different_values_for_one_unit_are_refused(tmp_path, name):
    store = tmp_path / "s"
    _serial(store=store, chunk_size=3)
    original = sorted((store / "units").glob("*.npz"))[0]

    def alter(z):
        z["out:x"] = z["out:x"].copy()
        z["out:x"][1] += 1.0

    _copy_chunk(original, store / "units" / name, alter)
    with pytest.raises(SweepError, match="is inconsistent: chunk files") as ei:
        _serial(store=store)
    msg = str(ei.value)
    assert original.name in msg and name in msg and "output 'x' for 1 unit(s)" in msg
    assert "remove the file(s) you do not trust" in msg and ei.value.path == str(store)
    assert ei.value.params is not None and ei.value.replicate is not None


def test_two_files_with_the_same_values_are_accepted(tmp_path, log):
    store = tmp_path / "s"
    ref = _serial(store=store, chunk_size=3)
    original = sorted((store / "units").glob("*.npz"))[0]
    _copy_chunk(original, store / "units" / "copy.npz")  # e.g. two runs raced on one store
    n0 = len(log())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        xr.testing.assert_identical(_serial(store=store), ref)
    assert len(log()) == n0


def test_a_conflict_in_an_array_output_or_a_nan_is_found(tmp_path):
    store = tmp_path / "s"
    _serial(store=store, chunk_size=3)
    original = sorted((store / "units").glob("*.npz"))[0]

    def alter(z):
        z["out:v"] = z["out:v"].copy()
        z["out:v"][2, 1] = np.nan

    _copy_chunk(original, store / "units" / "b.npz", alter)
    with pytest.raises(SweepError, match="different values of output 'v'"):
        _serial(store=store)


def test_a_unit_twice_in_one_file_sets_the_file_aside(tmp_path, log):
    store = tmp_path / "s"
    ref = _serial(store=store, chunk_size=3)
    victim = sorted((store / "units").glob("*.npz"))[0]

    def duplicate(z):
        z["keys"] = np.array([z["keys"][0]] * len(z["keys"]))
        z["replicates"] = np.full(len(z["keys"]), z["replicates"][0])

    _copy_chunk(victim, victim, duplicate)
    n0 = len(log())
    with pytest.warns(SweepStoreWarning, match="a unit appears twice"):
        xr.testing.assert_identical(_serial(store=store), ref)
    assert len(log()) - n0 == 3


# ---------------------------------------------------------------------- unwritable stores


def test_a_read_only_store_is_read_and_says_what_happened(tmp_path, monkeypatch, log):
    store = tmp_path / "s"
    _serial(store=store, replicates=2)
    files = sorted(p.name for p in (store / "units").iterdir())
    result = (store / "result.nc").read_bytes()
    monkeypatch.setattr(_store, "writable_directory", lambda path: False)
    n0 = len(log())
    with pytest.warns(SweepStoreWarning) as rec:
        ds = _serial(store=store)
    (w,) = rec
    msg = str(w.message)
    assert f"the store at {store} is read-only" in msg and "8 unit(s)" in msg
    assert "computed and returned but not saved" in msg and "netCDF" not in msg
    assert w.filename == __file__  # points at the caller
    assert len(log()) - n0 == 8
    xr.testing.assert_identical(ds, _serial())
    assert sorted(p.name for p in (store / "units").iterdir()) == files
    assert (store / "result.nc").read_bytes() == result
    with warnings.catch_warnings():  # nothing left to compute: nothing to say
        warnings.simplefilter("error")
        _serial(store=store, replicates=2)


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes anywhere")
def test_a_store_made_read_only_by_permissions(tmp_path):
    store = tmp_path / "s"
    _serial(store=store, replicates=2)
    for d in (store / "units", store):
        d.chmod(0o555)
    try:
        with pytest.warns(SweepStoreWarning, match="is read-only"):
            ds = _serial(store=store)
    finally:
        for d in (store, store / "units"):
            d.chmod(0o755)
    xr.testing.assert_identical(ds, _serial())


def test_a_write_that_fails_midway_keeps_the_run_going(tmp_path, monkeypatch):
    calls = []
    real = _store.Store.write_chunk

    def full_disk(self, *args):
        calls.append(1)
        if len(calls) > 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, *args)

    monkeypatch.setattr(_store.Store, "write_chunk", full_disk)
    store = tmp_path / "s"
    with pytest.warns(SweepStoreWarning, match="cannot be written any more.*No space left") as rec:
        ds = _serial(store=store, chunk_size=4)
    assert len(rec) == 1 and len(calls) == 3  # one warning, and no more attempts after it
    assert "16 unit(s) not saved yet" in str(rec[0].message)
    xr.testing.assert_identical(ds, _serial())
    assert len(list((store / "units").glob("*.npz"))) == 2


# ---------------------------------------------------------------------- store paths


def test_a_store_path_that_cannot_be_created_fails_before_any_unit(tmp_path, log):
    (tmp_path / "file").write_text("mine")
    with pytest.raises(InvalidParameterError, match=r"store .*file/s.*cannot be created") as ei:
        _serial(store=tmp_path / "file" / "s")
    assert ei.value.param == "store" and log() == []
    assert (tmp_path / "file").read_text() == "mine"


def test_a_new_store_that_cannot_be_written_fails_before_any_unit(tmp_path, monkeypatch, log):
    def refuse(*args, **kw):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(_store, "atomic_write", refuse)
    with pytest.raises(InvalidParameterError, match=r"store=.* cannot be written"):
        _serial(store=tmp_path / "s")
    assert log() == []


def test_the_result_file_warning_says_what_happened(tmp_path, monkeypatch):
    def refuse(self, ds):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(_store.Store, "write_result", refuse)
    with pytest.warns(SweepStoreWarning, match="could not write") as rec:
        _serial(store=tmp_path / "s")
    msg = str(rec[0].message)
    assert "Read-only file system" in msg and "every unit is saved" in msg
    assert "netCDF" not in msg
    assert json.loads((tmp_path / "s" / "study.json").read_text())["format"]
