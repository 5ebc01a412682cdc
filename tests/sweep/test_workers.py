"""Local worker processes of crlb.sweep: how many start, which requests are refused, and that
they end with the process that started them (issue 11, class 1: runaway workers).

The oracle of the results is a serial run: the cap changes how many processes
run, never what they compute."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

xr = pytest.importorskip("xarray")

from crlb.errors import InvalidParameterError  # noqa: E402
from crlb.sweep import (  # noqa: E402
    WORKERS_PER_CPU,
    SweepWorkersWarning,
    _engine,
    _workers,
    add_sweep_arguments,
    run_sweep,
    sweep_options,
    usable_cpus,
)
from tests.sweep import sweep_tasks  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def started(monkeypatch):
    """The worker counts of every process pool run_sweep starts (the pools still run)."""
    counts: list[int] = []
    real = _engine.Processes

    def recording(workers):
        counts.append(workers)
        return real(workers)

    monkeypatch.setattr(_engine, "Processes", recording)
    return counts


def _serial(grid, **kw):
    return run_sweep(sweep_tasks.normal_task, grid, workers=1, quiet=True, **kw)


def test_a_million_workers_start_a_few_processes(monkeypatch, started):
    monkeypatch.setattr(_workers, "usable_cpus", lambda: 1)
    grid = {"a": list(range(20))}
    with pytest.warns(SweepWorkersWarning, match=r"workers=1000000 is more than 4 x the 1 usable"):
        ds = run_sweep(sweep_tasks.normal_task, grid, workers=10**6, chunk_size=1, quiet=True)
    assert started == [WORKERS_PER_CPU]
    xr.testing.assert_identical(ds, _serial(grid))


@pytest.mark.parametrize(
    ("units", "chunk_size", "expected"),
    [(3, None, 3), (5, 2, 3), (40, 20, 2), (1, None, None), (20, 20, None)],  # None: in-process
)
def test_never_more_processes_than_units_to_compute(started, units, chunk_size, expected):
    grid = {"a": list(range(units))}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # capping at the units is silent
        ds = run_sweep(sweep_tasks.normal_task, grid, workers=8, chunk_size=chunk_size, quiet=True)
    assert started == ([] if expected is None else [expected])
    xr.testing.assert_identical(ds, _serial(grid))


def test_the_cap_counts_the_units_left_in_the_store(tmp_path, started):
    store = tmp_path / "s"
    _serial({"a": list(range(6))}, store=store)
    run_sweep(sweep_tasks.normal_task, {"a": list(range(8))}, workers=8, store=store, quiet=True)
    assert started == [2]


@pytest.mark.parametrize("bad", [0, -3, 2.5, 2.0, "2", True])
def test_bad_worker_counts_are_refused(bad):
    with pytest.raises(InvalidParameterError, match="workers must be an integer >= 1"):
        run_sweep(sweep_tasks.normal_task, {"a": [1, 2]}, workers=bad, quiet=True)


def test_the_rule_in_numbers(monkeypatch):
    monkeypatch.setattr(_workers, "usable_cpus", lambda: 2)
    assert _workers.worker_count(10**6, units=3) == (3, None)
    assert _workers.worker_count(5, units=100) == (5, None)
    n, why = _workers.worker_count(10**6, units=100)
    assert n == 8 and "using 8 worker processes" in why
    assert _workers.worker_count(100, units=5)[1] is None  # the units bind first: no word
    assert 1 <= usable_cpus() <= (os.cpu_count() or 1)


def test_command_line_caps_with_a_note_and_refuses_zero(monkeypatch, capsys, tmp_path):
    import argparse

    monkeypatch.setattr(_workers, "usable_cpus", lambda: 2)
    p = argparse.ArgumentParser()
    add_sweep_arguments(p)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        opts = sweep_options(p.parse_args(["--workers", "1000000"]))
    assert opts["workers"] == 8
    err = capsys.readouterr().err
    assert err.startswith("note: --workers 1000000 is more than 4 x the 2 usable CPU(s)")
    assert "Warning" not in err
    for bad, what in (("0", "--workers"), ("-1", "--workers")):
        with pytest.raises(InvalidParameterError, match=f"{what} must be an integer >= 1") as ei:
            sweep_options(p.parse_args(["--workers", bad]))
        assert ei.value.param == what
    with pytest.raises(InvalidParameterError, match="--chunk-size must be an integer >= 1"):
        sweep_options(p.parse_args(["--chunk-size", "0"]))
    (tmp_path / "file").write_text("x")
    with pytest.raises(InvalidParameterError, match=r"--store .*file.*is a file") as ei:
        sweep_options(p.parse_args(["--store", str(tmp_path / "file" / "s")]))
    assert ei.value.param == "--store"


# ---------------------------------------------------------------------- the parent dies


def _state(pid: int) -> str | None:
    """The process state letter (``"Z"``: a zombie, dead), None when it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return None
    return text.rsplit(")", 1)[1].split()[0]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("route", ["death-signal", "watchdog"])
def test_workers_exit_when_the_parent_is_killed(tmp_path, route):
    log = tmp_path / "pids.log"
    script = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from crlb.sweep import _workers, run_sweep\n"
        "from tests.sweep import sweep_tasks\n"
        f"if {route == 'watchdog'!r}:\n"
        "    _workers._death_signal = lambda: False  # the portable fallback alone\n"
        "run_sweep(sweep_tasks.pid_task, {'a': list(range(2000))}, workers=2, chunk_size=1,\n"
        "          quiet=True)\n"
    )
    env = {**os.environ, "CRLB_SWEEP_TEST_LOG": str(log)}
    proc = subprocess.Popen([sys.executable, "-c", script, str(ROOT)], env=env)
    deadline = time.monotonic() + 120
    pids: set[int] = set()
    try:
        while len(pids) < 2:  # both workers are computing
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline, "the workers did not start in 120 s"
            time.sleep(0.05)
            if log.exists():
                pids = {json.loads(s)["pid"] for s in log.read_text().splitlines() if s}
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(60)
    assert proc.returncode == -signal.SIGKILL
    deadline = time.monotonic() + 10  # the watchdog polls every 0.5 s
    alive = pids
    while alive and time.monotonic() < deadline:
        alive = {p for p in pids if _state(p) not in (None, "Z", "X")}
        time.sleep(0.05)
    for p in alive:  # do not leave them behind if the test fails
        os.kill(p, signal.SIGKILL)
    assert not alive, f"worker processes {sorted(alive)} outlived their parent"
