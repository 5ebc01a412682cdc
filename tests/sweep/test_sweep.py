"""Tests of crlb.sweep: determinism (workers, chunking, completion order, grid order,
added replicates, Dask), resumable storage (exceptions, SIGKILL, corrupt files,
fingerprints), errors, summaries and the progress bar.

The oracle of every determinism test is an independent route: the task called
directly with ``default_rng(unit_seed(params, r, seed))``, or a serial
uninterrupted run without a store."""

from __future__ import annotations

import json
import pickle
import random
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

xr = pytest.importorskip("xarray")

from crlb._lib import progress  # noqa: E402
from crlb.errors import CrlbError, InvalidParameterError  # noqa: E402
from crlb.sweep import (  # noqa: E402
    SweepError,
    SweepStoreWarning,
    add_sweep_arguments,
    gaussian_mean_task,
    run_sweep,
    summarize,
    sweep_options,
    unit_seed,
)
from crlb.sweep import _engine as sweep  # noqa: E402
from crlb.sweep._task import task_name  # noqa: E402
from tests.sweep import sweep_tasks  # noqa: E402

ROOT = (
    Path(__file__).resolve().parents[2]
)  # the repository: tests.sweep.sweep_tasks imports from it
GRID = {"a": [0, 1, 2, 3], "b": ["u", "v"]}


def _serial(task=sweep_tasks.mixed_task, grid=GRID, **kw):
    kw.setdefault("replicates", 3)
    return run_sweep(task, grid, workers=1, quiet=True, **kw)


@pytest.fixture
def log(tmp_path, monkeypatch):
    """Path of the call log; ``calls()`` returns the params of every call made since."""
    path = tmp_path / "calls.log"
    monkeypatch.setenv("CRLB_SWEEP_TEST_LOG", str(path))

    def calls():
        return [json.loads(s) for s in path.read_text().splitlines()] if path.exists() else []

    return calls


# ---------------------------------------------------------------------- results and seeds


def test_values_are_the_task_called_with_unit_seeds():
    ds = _serial(seed=7)
    assert ds.x.dims == ("a", "b", "replicate")
    assert ds.v.dims == ("a", "b", "replicate", "v_dim0")
    assert ds.k.dtype == np.int64 and ds.flag.dtype == bool
    for a in GRID["a"]:
        for b in GRID["b"]:
            for r in range(3):
                params = {"a": a, "b": b}
                want = sweep_tasks.mixed_task(
                    params, np.random.default_rng(unit_seed(params, r, seed=7))
                )
                got = ds.sel(a=a, b=b, replicate=r)
                assert got.x.item() == want["x"]  # exact: the same draws
                np.testing.assert_array_equal(got.v.values, want["v"])
                assert got.k.item() == want["k"] and got.flag.item() == want["flag"]
    assert ds.attrs["sweep_task"] == "tests.sweep.sweep_tasks:mixed_task"
    assert ds.attrs["sweep_seed"] == "7"


@pytest.mark.parametrize("chunk_size", [1, 2, 5, 1000])
def test_chunking_does_not_change_results(chunk_size):
    xr.testing.assert_identical(_serial(chunk_size=chunk_size), _serial())


def test_two_workers_give_the_serial_results():
    ref = _serial()
    xr.testing.assert_identical(
        run_sweep(sweep_tasks.mixed_task, GRID, replicates=3, workers=2, chunk_size=1, quiet=True),
        ref,
    )
    xr.testing.assert_identical(
        run_sweep(sweep_tasks.mixed_task, GRID, replicates=3, workers=2, quiet=True), ref
    )


class _Shuffled(sweep.Serial):
    """Serial backend with 6 chunks in flight that completes them in a random order."""

    window = 6
    slots = 3

    def __init__(self):
        self.rand = random.Random(12345)

    def wait(self, fs):
        fs = sorted(fs, key=id)
        pick = fs[self.rand.randrange(len(fs))]
        return {pick}, set(fs) - {pick}


def test_completion_order_does_not_change_results(monkeypatch, tmp_path):
    ref = _serial()
    monkeypatch.setattr(sweep, "Serial", _Shuffled)
    xr.testing.assert_identical(_serial(chunk_size=1), ref)
    xr.testing.assert_identical(_serial(chunk_size=2, store=tmp_path / "s"), ref)


def test_grid_order_extension_and_list_form_do_not_change_results():
    ref = _serial()
    other = _serial(grid={"b": ["v", "u"], "a": [5, 3, 2, 1, 0]})
    for name in ref.data_vars:
        np.testing.assert_array_equal(
            other[name].sel(a=GRID["a"], b=GRID["b"]).transpose(*ref[name].dims).values,
            ref[name].values,
        )
    points = [{"b": "v", "a": 2}, {"a": 0, "b": "u"}]
    listed = _serial(grid=points)
    assert listed.x.dims == ("point", "replicate")
    for i, p in enumerate(points):
        np.testing.assert_array_equal(listed.v.isel(point=i).values, ref.v.sel(**p).values)
    # 1 and 1.0 are the same point
    floats = _serial(grid={"a": [0.0, 1.0, 2.0, 3.0], "b": ["u", "v"]})
    np.testing.assert_array_equal(floats.x.values, ref.x.values)


def test_adding_replicates_keeps_the_first_ones(tmp_path, log):
    few = _serial(replicates=3)
    many = _serial(replicates=5)
    xr.testing.assert_identical(many.isel(replicate=slice(0, 3)), few)
    # with a store, only the new replicates are computed
    _serial(replicates=3, store=tmp_path / "s")
    n0 = len(log())
    xr.testing.assert_identical(_serial(replicates=5, store=tmp_path / "s"), many)
    assert len(log()) - n0 == 8 * 2  # 8 points x 2 new replicates


def test_replicates_and_points_get_independent_streams():
    r = 2000
    ds = run_sweep(
        sweep_tasks.normal_task, {"a": [0, 1]}, replicates=r, seed=3, workers=1, quiet=True
    )
    z = ds.z.values
    # N(0,1) draws: the sample mean and correlation are ~N(0, 1/r); 4.5 sigma bounds
    # fail with probability < 1e-5 for correct streams, and surely for shared ones
    assert np.all(np.abs(z.mean(axis=1)) < 4.5 / np.sqrt(r))
    assert abs(np.corrcoef(z[0], z[1])[0, 1]) < 4.5 / np.sqrt(r)
    assert abs(np.corrcoef(z[0, :-1], z[0, 1:])[0, 1]) < 4.5 / np.sqrt(r)  # across replicates
    crn = run_sweep(
        sweep_tasks.normal_task,
        {"a": [0, 1]},
        replicates=5,
        seed=3,
        workers=1,
        quiet=True,
        common_random_numbers=True,
    )
    np.testing.assert_array_equal(crn.z.values[0], crn.z.values[1])
    assert crn.attrs["sweep_common_random_numbers"] == 1
    assert len(np.unique(crn.z.values[0])) == 5


def test_seed_changes_results_and_none_is_recorded():
    a = _serial(seed=0)
    b = _serial(seed=1)
    assert not np.any(a.x.values == b.x.values)
    c = _serial(seed=None)
    d = _serial(seed=int(c.attrs["sweep_seed"]))
    xr.testing.assert_equal(c, d)


def test_unit_seed_keys():
    s = unit_seed({"a": 1, "b": "u"}, 4, seed=9)
    assert s.entropy == 9 and len(s.spawn_key) == 5 and s.spawn_key[-1] == 4
    assert unit_seed({"b": "u", "a": 1.0}, 4, seed=9).spawn_key == s.spawn_key
    assert unit_seed({"a": True, "b": "u"}, 4, seed=9).spawn_key != s.spawn_key
    assert unit_seed({"a": "1", "b": "u"}, 4, seed=9).spawn_key != s.spawn_key
    assert unit_seed({"a": 2}, 4, common_random_numbers=True).spawn_key == (4,)
    with pytest.raises(InvalidParameterError, match="replicate must be an integer >= 0"):
        unit_seed({"a": 1}, -1)


def test_array_outputs_and_dims():
    ds = run_sweep(
        sweep_tasks.mixed_task,
        {"a": [1]},
        replicates=2,
        workers=1,
        quiet=True,
        dims={"v": ("axis",)},
    )
    assert ds.v.dims == ("a", "replicate", "axis") and ds.sizes["axis"] == 3
    with pytest.raises(InvalidParameterError, match=r"dims\['v'\].*1 axes"):
        _serial(grid={"a": [1]}, dims={"v": ("p", "q")})
    with pytest.raises(InvalidParameterError, match=r"dims names outputs .*\['w'\]"):
        _serial(grid={"a": [1]}, dims={"w": ("p",)})
    with pytest.raises(SweepError, match="same shape at every grid point"):
        run_sweep(sweep_tasks.array_task, {"n": [2, 3]}, workers=1, quiet=True)


# ---------------------------------------------------------------------- storage


def test_store_roundtrip_and_skip(tmp_path, log):
    store = tmp_path / "s"
    ds = _serial(store=store)
    n = len(log())
    assert n == 24
    xr.testing.assert_identical(_serial(store=store), ds)
    assert len(log()) == n  # nothing recomputed
    back = xr.load_dataset(store / "result.nc")
    # netCDF3 (scipy engine) stores int64 as int32 and restores booleans: equal values
    xr.testing.assert_equal(back, ds)
    assert back.attrs == ds.attrs
    assert (
        json.loads((store / "study.json").read_text())["task"]
        == "tests.sweep.sweep_tasks:mixed_task"
    )


def test_exception_in_the_middle_then_resume(tmp_path, log, monkeypatch):
    ref = _serial()
    store = tmp_path / "s"
    monkeypatch.setenv("CRLB_SWEEP_TEST_FAIL", "2")
    with pytest.raises(
        SweepError, match=r"raised at point \{'a': 2, 'b': 'u'\}, replicate 0"
    ) as ei:
        _serial(store=store, chunk_size=1)
    assert isinstance(ei.value.__cause__, sweep_tasks.TaskFailure)
    assert ei.value.params == {"a": 2, "b": "u"} and ei.value.replicate == 0
    assert str(store) in str(ei.value)
    done_before = len(log()) - 24 - 1  # after the reference run; the failing call is logged
    assert done_before == 2 * 2 * 3  # a = 0, 1 (point-major order), chunks of one unit
    assert len(list((store / "units").glob("*.npz"))) == done_before
    monkeypatch.delenv("CRLB_SWEEP_TEST_FAIL")
    n0 = len(log())
    xr.testing.assert_identical(_serial(store=store), ref)
    assert len(log()) - n0 == 24 - done_before


def test_exception_on_workers_keeps_completed_units(tmp_path, log, monkeypatch):
    ref = _serial()
    store = tmp_path / "s"
    monkeypatch.setenv("CRLB_SWEEP_TEST_FAIL", "3")
    with pytest.raises(SweepError, match=r"raised at point \{'a': 3") as ei:
        run_sweep(
            sweep_tasks.mixed_task,
            GRID,
            replicates=3,
            workers=2,
            chunk_size=2,
            store=store,
            quiet=True,
        )
    assert any("TaskFailure" in note for note in ei.value.__notes__)  # worker traceback
    assert isinstance(ei.value.__cause__, sweep_tasks.TaskFailure)
    stored = sum(len(np.load(p)["keys"]) for p in (store / "units").glob("*.npz"))
    # chunks start in order, so every chunk before the first failing one had started and
    # is drained; every unit with a = 3 fails: exactly the 18 units with a < 3 are stored
    assert stored == 3 * 2 * 3
    monkeypatch.delenv("CRLB_SWEEP_TEST_FAIL")
    n0 = len(log())
    xr.testing.assert_identical(_serial(store=store), ref)
    assert len(log()) - n0 == 24 - stored


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_sigkill_then_resume(tmp_path, log):
    store = tmp_path / "s"
    grid = {"a": list(range(10))}
    script = (
        "import sys; sys.path.insert(0, sys.argv[2])\n"
        "from tests.sweep import sweep_tasks\n"
        "from crlb.sweep import run_sweep\n"
        f"run_sweep(sweep_tasks.slow_task, {grid!r}, replicates=4, store=sys.argv[1],\n"
        "          workers=1, chunk_size=1, quiet=True)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script, str(store), str(ROOT)])
    deadline = time.monotonic() + 120
    try:
        while len(list(store.glob("units/*.npz"))) < 5:
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline, "the sweep wrote no chunk in 120 s"
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(60)
    assert proc.returncode == -signal.SIGKILL
    n_stored = len(list(store.glob("units/*.npz")))
    assert 5 <= n_stored < 40
    n0 = len(log())
    resumed = run_sweep(
        sweep_tasks.slow_task, grid, replicates=4, store=store, workers=1, quiet=True
    )
    assert len(log()) - n0 == 40 - n_stored
    fresh = run_sweep(sweep_tasks.slow_task, grid, replicates=4, workers=2, quiet=True)
    xr.testing.assert_identical(resumed, fresh)


def _corrupt(kind, path, other_store):
    data = path.read_bytes()
    if kind == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif kind == "garbage":
        path.write_bytes(b"not a zip file at all")
    elif kind == "flipped":  # one byte of the output payload changed: the zip CRC catches it
        z = dict(np.load(path))
        blob = bytearray(data)
        needle = z["out:x"].tobytes()
        i = bytes(blob).find(needle)
        assert i > 0
        blob[i] ^= 0xFF
        path.write_bytes(bytes(blob))
    elif kind == "foreign":  # a valid chunk file of another study
        foreign = next((other_store / "units").glob("*.npz"))
        path.write_bytes(foreign.read_bytes())
    elif kind == "missing_member":
        z = dict(np.load(path))
        del z["replicates"]
        np.savez(path, **z)
    elif kind == "ragged":
        z = dict(np.load(path))
        z["out:x"] = z["out:x"][:-1]
        np.savez(path, **z)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "strings":
        z = dict(np.load(path))
        z["out:x"] = z["out:x"].astype(str)
        np.savez(path, **z)


@pytest.mark.parametrize(
    "kind",
    ["truncated", "garbage", "flipped", "foreign", "missing_member", "ragged", "empty", "strings"],
)
def test_corrupt_chunk_is_detected_and_recomputed(tmp_path, log, kind):
    store = tmp_path / "s"
    other = tmp_path / "other"
    _serial(store=other, version="other study")
    ref = _serial(store=store, chunk_size=3)
    victim = sorted((store / "units").glob("*.npz"))[1]
    n_units = 3
    _corrupt(kind, victim, other)
    n0 = len(log())
    with pytest.warns(SweepStoreWarning, match="unreadable or foreign"):
        again = _serial(store=store)
    xr.testing.assert_identical(again, ref)
    assert len(log()) - n0 == n_units
    assert victim.with_name(victim.name + ".corrupt").exists()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        n1 = len(log())
        xr.testing.assert_identical(_serial(store=store), ref)  # healed: no warning
        assert len(log()) == n1


def test_store_refuses_another_study(tmp_path):
    store = tmp_path / "s"
    _serial(store=store, version="1")
    with pytest.raises(InvalidParameterError, match=r"different study \(version: '1' stored, '2'"):
        _serial(store=store, version="2")
    with pytest.raises(InvalidParameterError, match=r"different study.*seed"):
        _serial(store=store, version="1", seed=5)
    with pytest.raises(InvalidParameterError, match=r"different study.*task"):
        run_sweep(sweep_tasks.normal_task, GRID, store=store, version="1", workers=1, quiet=True)
    with pytest.raises(InvalidParameterError, match=r"different study.*common_random_numbers"):
        _serial(store=store, version="1", common_random_numbers=True)
    fresh = _serial(version="2")
    xr.testing.assert_identical(_serial(store=store, version="2", overwrite=True), fresh)
    assert json.loads((store / "study.json").read_text())["version"] == "2"


# ---------------------------------------------------------------------- stable task names

# The fingerprint strings crlb 0.1 stores hold (module:qualname before the subpackage
# layout, `git show 4e89f05~1:crlb/sweep.py`), and the tasks that carry them now.
OLD_TASK_NAMES = {
    ("crlb.scaling._study", "anchor_law_task"): "crlb.montecarlo:anchor_law_task",
    ("crlb.scaling._study", "agent_law_task"): "crlb.montecarlo:agent_law_task",
    ("crlb.design._design", "design_task"): "crlb.design:design_task",
    ("crlb.vehicular._experiment", "section6_task"): "crlb.simulate:section6_task",
    ("crlb.sweep", "gaussian_mean_task"): "crlb.sweep:gaussian_mean_task",
    ("crlb.paper.checks.check_agent_law", "angle_moments_task"): (
        "paper_checks.check_agent_law:angle_moments_task"
    ),
    ("crlb.paper.checks.check_heterogeneous", "heterogeneous_task"): (
        "paper_checks.check_heterogeneous:heterogeneous_task"
    ),
    ("crlb.paper.checks.check_mobile", "ins_score_task"): (
        "paper_checks.check_mobile:ins_score_task"
    ),
    ("crlb.paper.checks.check_separation", "score_task"): (
        "paper_checks.check_separation:score_task"
    ),
}


@pytest.mark.parametrize(("where", "old"), OLD_TASK_NAMES.items(), ids=lambda x: str(x))
def test_package_tasks_keep_their_pre_restructure_names(where, old):
    import importlib

    module, attr = where
    function = getattr(importlib.import_module(module), attr)
    assert task_name(function) == old
    assert pickle.loads(pickle.dumps(function)) is function  # still sent by reference


def test_untagged_task_is_named_module_and_qualname():
    assert task_name(sweep_tasks.normal_task) == "tests.sweep.sweep_tasks:normal_task"
    assert task_name(sweep_tasks.moved_task) == "tests.sweep.old_module:renamed_task"


def test_store_of_a_moved_task_resumes(tmp_path, log):
    store = tmp_path / "s"
    ds = run_sweep(sweep_tasks.moved_task, GRID, replicates=2, store=store, workers=1, quiet=True)
    assert ds.attrs["sweep_task"] == "tests.sweep.old_module:renamed_task"
    assert json.loads((store / "study.json").read_text())["task"] == ds.attrs["sweep_task"]
    n = len(log())
    again = run_sweep(
        sweep_tasks.moved_task, GRID, replicates=2, store=store, workers=1, quiet=True
    )
    xr.testing.assert_identical(again, ds)
    assert len(log()) == n  # nothing recomputed


def _old_store(root: Path, task: str, seed: int, units: dict[tuple[str, int], dict]) -> None:
    """A store as crlb 0.1 wrote it, built by hand: study.json with the fingerprint (SHA-256
    of the canonical JSON of the study), and one chunk file with ``units``."""
    import hashlib

    study = {
        "format": "crlb.sweep/1",
        "task": task,
        "seed": str(seed),
        "version": "",
        "common_random_numbers": False,
    }
    text = json.dumps(study, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    fingerprint = hashlib.sha256(text.encode()).hexdigest()
    (root / "units").mkdir(parents=True)
    (root / "study.json").write_text(json.dumps({**study, "fingerprint": fingerprint}, indent=1))
    keys = [k for k, _ in units]
    names = next(iter(units.values()))
    np.savez(
        root / "units" / "chunk.npz",
        fingerprint=np.array(fingerprint),
        keys=np.array(keys, dtype=str),
        replicates=np.array([r for _, r in units], dtype=np.int64),
        **{f"out:{n}": np.array([u[n] for u in units.values()]) for n in names},
    )


def test_store_written_with_the_old_fingerprint_resumes(tmp_path):
    store = tmp_path / "old"
    # replicate 0 of both points as 0.1 stored them (marked values, to see they are reused)
    stored = {
        ('{"n":4,"sigma":0.5}', 0): {"error": 123.0, "sq_error": 123.0**2},
        ('{"n":16,"sigma":0.5}', 0): {"error": 321.0, "sq_error": 321.0**2},
    }
    _old_store(store, "crlb.sweep:gaussian_mean_task", 1, stored)
    grid = {"n": [4, 16], "sigma": [0.5]}
    ds = run_sweep(gaussian_mean_task, grid, replicates=2, seed=1, store=store, workers=1)
    assert ds.error.sel(n=4, sigma=0.5, replicate=0).item() == 123.0
    assert ds.error.sel(n=16, sigma=0.5, replicate=0).item() == 321.0
    for n in (4, 16):  # replicate 1 is computed: the task with its unit seed
        params = {"n": n, "sigma": 0.5}
        want = gaussian_mean_task(params, np.random.default_rng(unit_seed(params, 1, seed=1)))
        assert ds.error.sel(n=n, sigma=0.5, replicate=1).item() == want["error"]
    assert not list((store / "units").glob("*.corrupt"))  # the old chunk is not foreign


def test_task_decorator_checks_its_name():
    from crlb.sweep import task

    for bad in ("", "  ", None, 3):
        with pytest.raises(InvalidParameterError, match="non-empty string"):
            task(bad)
    with pytest.raises(InvalidParameterError, match="decorates a function"):
        task("x:y")(42)


def test_store_directory_checks(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(
        InvalidParameterError, match="non-empty directory that is not a sweep store"
    ):
        _serial(store=tmp_path)
    assert (tmp_path / "notes.txt").read_text() == "mine"
    with pytest.raises(InvalidParameterError, match="is a file"):
        _serial(store=tmp_path / "notes.txt")
    with pytest.raises(InvalidParameterError, match="a store needs a fixed seed"):
        _serial(store=tmp_path / "s", seed=None)
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "study.json").write_text("{not json")
    with pytest.raises(InvalidParameterError, match="cannot read"):
        _serial(store=tmp_path / "bad")


def test_unwritable_result_file_is_a_warning(tmp_path, monkeypatch):
    def refuse(self, ds):
        raise ValueError("could not safely cast array from int64 to int32")

    monkeypatch.setattr(sweep.Store, "write_result", refuse)
    with pytest.warns(SweepStoreWarning, match=r"could not write .*result.nc.*int32"):
        ds = _serial(store=tmp_path / "s")
    xr.testing.assert_identical(ds, _serial())


def test_store_serves_a_larger_grid(tmp_path, log):
    store = tmp_path / "s"
    _serial(grid={"a": [0, 1], "b": ["u"]}, store=store)
    n0 = len(log())
    ds = _serial(store=store)
    assert len(log()) - n0 == 24 - 6
    xr.testing.assert_identical(ds, _serial())


def test_inconsistent_stored_outputs_are_reported(tmp_path):
    store = tmp_path / "s"
    _serial(store=store, grid={"a": [0]})
    p = next((store / "units").glob("*.npz"))
    z = dict(np.load(p))
    z["out:extra"] = z["out:x"]
    np.savez(p, **z)
    with pytest.raises(SweepError, match=r"has outputs .*extra.*pass a new version="):
        _serial(store=store, grid={"a": [0, 1]})


# ---------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    ("grid", "match"),
    [
        ({}, "grid is empty"),
        ([], "grid is an empty list"),
        ({"a": []}, r"grid\['a'\] is an empty list"),
        ({"a": 3}, r"grid\['a'\] must be a list of values, got 3"),
        ({"a": "abc"}, r"grid\['a'\] must be a list"),
        ({"a": {1, 2}}, "a set has no order"),
        ({"a": np.zeros((2, 2))}, "must be 1-D"),
        ({"a": [1, 1.0]}, "twice"),
        ({"a": [1, "x"]}, "mixes number and str"),
        ({"a": [1, object()]}, "type object"),
        ({"a": [float("nan")]}, "non-finite"),
        ({"replicate": [1]}, "reserved"),
        ({"": [1]}, "non-empty strings"),
        ({"zz": [1]}, r"does not take parameter\(s\) 'zz'; it takes: a, b, c"),
        ([{"a": 1}, {"b": 2}], r"grid\[1\].*parameters of grid\[0\]"),
        ([{"a": 1}, {"a": "x"}], "mixes"),
        ([3], r"grid\[0\] must be a non-empty dict"),
        ("a", "grid must be a dict"),
    ],
)
def test_bad_grids(grid, match):
    with pytest.raises(InvalidParameterError, match=match):
        _serial(grid=grid)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"replicates": 0}, "replicates must be an integer >= 1, got 0"),
        ({"replicates": True}, "replicates must be an integer"),
        ({"replicates": 2.0}, "replicates must be an integer"),
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"workers": 0}, "workers must be an integer >= 1"),
        ({"chunk_size": 0}, "chunk_size must be an integer >= 1"),
        ({"version": 3}, "version must be a string"),
        ({"workers": 2, "scheduler": "tcp://127.0.0.1:1"}, "not both"),
    ],
)
def test_bad_arguments(kw, match):
    kw.setdefault("workers", 1)
    with pytest.raises(InvalidParameterError, match=match):
        run_sweep(sweep_tasks.mixed_task, GRID, quiet=True, **kw)
    with pytest.raises(InvalidParameterError, match="task must be callable"):
        run_sweep(3, GRID)


def test_task_error_names_point_replicate_and_seed():
    with pytest.raises(
        SweepError, match=r"point \{'a': 2\}, replicate 0 \(seed np.random.SeedSeq"
    ) as ei:
        run_sweep(sweep_tasks.raising_task, {"a": [0, 1, 2]}, workers=1, quiet=True, seed=4)
    err = ei.value
    assert isinstance(err, CrlbError) and err.seed.entropy == 4
    # the seed in the error reproduces the failure (and its message) in-process
    with pytest.raises(sweep_tasks.TaskFailure) as again:
        sweep_tasks.raising_task(err.params, np.random.default_rng(err.seed))
    assert str(again.value) in str(err)


def test_unpicklable_things_on_workers():
    def local_task(params, rng):
        return {"z": 1.0}

    with pytest.raises(InvalidParameterError, match="cannot be sent to worker processes"):
        run_sweep(local_task, {"a": [1, 2, 3]}, workers=2, quiet=True)
    assert run_sweep(local_task, {"a": [1, 2, 3]}, workers=1, quiet=True).z.shape == (3, 1)
    with pytest.raises(SweepError, match="_Unpicklable: unpicklable at"):
        run_sweep(sweep_tasks.unpicklable_error_task, {"a": [1, 2]}, workers=2, quiet=True)


def test_dead_worker_is_reported():
    with pytest.raises(SweepError, match="a worker process died"):
        run_sweep(sweep_tasks.dying_task, {"a": [0, 1, 2]}, workers=2, chunk_size=1, quiet=True)


@pytest.mark.parametrize(
    ("kinds", "match"),
    [
        (["string"], "invalid result.*'z' = 'one'.*not a real number"),
        (["complex"], "invalid result.*'z'"),
        (["ragged"], "invalid result"),
        (["empty"], "non-empty dict"),
        (["list"], "non-empty dict of name -> value, got"),
        (["ok", "shape"], "shape"),
        (["ok", "names"], "outputs"),
        (["clash"], "has the name of a dimension"),
    ],
)
def test_invalid_outputs(kinds, match):
    for chunk_size in (1, 10):  # inconsistency within a chunk and across chunks
        with pytest.raises(SweepError, match=match):
            run_sweep(
                sweep_tasks.bad_output_task,
                {"kind": kinds},
                workers=1,
                chunk_size=chunk_size,
                quiet=True,
            )


def test_missing_distributed_gives_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import now raises ImportError
    with pytest.raises(ImportError, match=r"crlb\[dask\]"):
        run_sweep(sweep_tasks.normal_task, {"a": [1]}, scheduler="tcp://127.0.0.1:1", quiet=True)


# ---------------------------------------------------------------------- summaries, progress


def test_summarize_against_numpy():
    ds = _serial(replicates=7)
    s = summarize(ds)
    x = ds.x.values
    np.testing.assert_allclose(s.x_mean.values, x.mean(axis=-1), rtol=1e-15)
    np.testing.assert_allclose(
        s.x_sem.values, x.std(axis=-1, ddof=1) / np.sqrt(7), rtol=1e-14
    )  # float64 reductions in a different order: a few ulp
    np.testing.assert_allclose(s.flag_mean.values, ds.flag.values.mean(axis=-1), rtol=1e-15)
    assert s.v_mean.dims == ("a", "b", "v_dim0")
    assert s.attrs["summarized_replicates"] == 7 and "replicate" not in s.dims
    one = summarize(_serial(replicates=1))
    assert np.isnan(one.x_sem.values).all() and np.isfinite(one.x_mean.values).all()
    with pytest.raises(InvalidParameterError, match="dim='trial' is not a dimension"):
        summarize(ds, dim="trial")


def test_summarize_inf_without_warnings():
    ds = xr.Dataset({"r": (("a", "replicate"), [[1.0, np.inf], [2.0, 4.0]])})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = summarize(ds)
    assert s.r_mean.values[0] == np.inf and np.isnan(s.r_sem.values[0])
    assert s.r_mean.values[1] == 3.0 and s.r_sem.values[1] == pytest.approx(1.0, rel=1e-15)


def test_gaussian_mean_task_attains_the_crlb():
    ds = run_sweep(
        gaussian_mean_task,
        {"n": [3, 30], "sigma": [0.1, 1.0]},
        replicates=2000,
        seed=11,
        workers=1,
        quiet=True,
    )
    s = summarize(ds)
    crlb = s.sigma**2 / s.n
    z = (s.sq_error_mean - crlb) / s.sq_error_sem
    assert float(abs(z).max()) < 4.5  # 4 points, each z ~ N(0, 1): P(fail) < 3e-5


class _FakeTTY:
    def __init__(self):
        self.text = []

    def isatty(self):
        return True

    def write(self, s):
        self.text.append(s)

    def flush(self):
        pass


def test_progress_bar_only_on_a_terminal(monkeypatch, capsys):
    tqdm = pytest.importorskip("tqdm")
    _serial()
    assert capsys.readouterr().err == ""  # not a TTY under pytest
    fake = _FakeTTY()
    monkeypatch.setattr(sys, "stderr", fake)
    silent = progress.progress_bar(10, desc="t", show=False)  # quiet=True
    assert not isinstance(silent, tqdm.tqdm)
    bar = progress.progress_bar(10, initial=4, desc="t")  # quiet=False, on a terminal
    assert isinstance(bar, tqdm.tqdm) and bar.n == 4
    bar.close()
    with progress.silenced():  # e.g. crlb check --json: never a bar
        assert not isinstance(progress.progress_bar(10, desc="t", show=True), tqdm.tqdm)
    fake.text.clear()
    monkeypatch.setattr(sweep, "_CHUNK_SECONDS", 0.01)
    run_sweep(sweep_tasks.slow_task, {"a": list(range(30))}, workers=1, quiet=False)
    assert "30/30" in "".join(fake.text)  # shown once the sweep lasts over a second
    fake.text.clear()
    run_sweep(sweep_tasks.slow_task, {"a": list(range(30))}, workers=1, quiet=True)
    with progress.silenced():
        run_sweep(sweep_tasks.slow_task, {"a": list(range(30))}, workers=1, quiet=False)
    assert fake.text == []  # quiet, or silenced (crlb check --json): no bar


# ---------------------------------------------------------------------- Dask


@pytest.fixture(scope="module")
def dask_cluster():
    distributed = pytest.importorskip("distributed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        cluster = distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
        )
    client = distributed.Client(cluster, set_as_default=False)
    try:
        # nothing is installed on the workers for the tests: they are spawned with this
        # process's sys.path (tests/ included), so they import sweep_tasks by reference
        yield cluster, client
    finally:
        client.close()
        cluster.close()


def test_dask_backend_matches_serial(dask_cluster, tmp_path):
    cluster, client = dask_cluster
    ref = _serial()
    # a task function pickled by reference, imported on the workers
    assert b"sweep_tasks" in pickle.dumps(sweep_tasks.mixed_task)
    by_client = run_sweep(
        sweep_tasks.mixed_task, GRID, replicates=3, scheduler=client, chunk_size=1, quiet=True
    )
    xr.testing.assert_identical(by_client, ref)
    by_address = run_sweep(
        sweep_tasks.mixed_task,
        GRID,
        replicates=3,
        scheduler=cluster.scheduler_address,
        store=tmp_path / "s",
        quiet=True,
    )
    xr.testing.assert_identical(by_address, ref)
    assert client.status == "running"  # a given client is left open
    # the store written through Dask resumes serially without recomputation
    xr.testing.assert_identical(_serial(store=tmp_path / "s"), ref)
    # built-in tasks of the package need no path setup
    builtin = run_sweep(
        gaussian_mean_task,
        {"n": [2, 4], "sigma": [1.0]},
        replicates=4,
        scheduler=client,
        quiet=True,
    )
    expect = run_sweep(
        gaussian_mean_task, {"n": [2, 4], "sigma": [1.0]}, replicates=4, workers=1, quiet=True
    )
    xr.testing.assert_identical(builtin, expect)


def test_dask_task_error(dask_cluster):
    _, client = dask_cluster
    with pytest.raises(SweepError, match=r"raised at point \{'a': 2\}, replicate 0") as ei:
        run_sweep(sweep_tasks.raising_task, {"a": [0, 1, 2]}, scheduler=client, quiet=True)
    assert isinstance(ei.value.__cause__, sweep_tasks.TaskFailure)


def test_dask_bad_scheduler_argument():
    pytest.importorskip("distributed")
    with pytest.raises(InvalidParameterError, match="scheduler must be a Dask scheduler address"):
        run_sweep(sweep_tasks.normal_task, {"a": [1]}, scheduler=42, quiet=True)


def test_command_line_options_drive_run_sweep(tmp_path):
    import argparse

    p = argparse.ArgumentParser()
    add_sweep_arguments(p, seed=2012)
    args = p.parse_args(["--workers", "1", "--store", str(tmp_path / "s"), "--chunk-size", "2"])
    ds = run_sweep(sweep_tasks.mixed_task, GRID, replicates=3, **sweep_options(args))
    xr.testing.assert_identical(ds, _serial(seed=2012))
    assert (tmp_path / "s" / "result.nc").exists()
    assert p.parse_args([]).seed == 2012


def test_dask_unreachable_scheduler():
    pytest.importorskip("distributed")
    import dask

    # nothing listens on this loopback port: the connection is refused until the timeout
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        with pytest.raises(SweepError, match="cannot connect to the Dask scheduler at 'tcp://127"):
            run_sweep(
                sweep_tasks.normal_task, {"a": [1]}, scheduler="tcp://127.0.0.1:9", quiet=True
            )
