"""CLI latency benchmark: every command as a fresh process, against plain Python baselines.

Run ``python benchmarks/bench_cli.py`` (``--quick`` for fewer repeats and no
cold-cache compilation). Each command runs as a new process
(``python -m crlb ...``, what the ``crlb`` script does), several times in
interleaved rounds so that a burst of load on a shared machine hits every
command alike; the table gives the best wall time, the best CPU time (user +
system of the child, steadier than wall time on a loaded machine) and the
wall time as a ratio to ``python -c pass`` and to ``python -c "import numpy"``.

* ``import crlb``, ``crlb --help``, ``crlb g`` (the paper's mixture);
* ``crlb bound`` on 12 and on 100 nodes (the dense path: no compiled kernels);
* ``crlb bound --sparse`` on 100 nodes with a warm numba cache (loading the
  cached kernels), and with an empty cache (``NUMBA_CACHE_DIR`` pointed at a
  new directory: what the first sparse call on a fresh install pays; run
  ``--cold`` times, 2 by default, the best CPU time judged; ``--cold-only``
  runs just that).

Targets (issue 13): ``crlb --help`` and ``crlb g`` under 0.3 s, ``crlb bound``
on 100 nodes under 0.6 s, the first-ever sparse call under 10 s of
compilation, with a message on stderr while it compiles. On a loaded
machine (load average above the number of cores) the wall time of a
single-threaded process exceeds its CPU time by the wait for a core; the CPU
column is then the better estimate of the wall time on an idle machine. The
table judges the wall time (what a user waits for: run it on an idle machine),
the cold-cache line the best CPU time.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import crlb

TARGETS = {"crlb --help": 0.3, "crlb g": 0.3, "crlb bound (100 nodes)": 0.6}


def run_once(argv: list[str], env: dict[str, str] | None = None) -> tuple[float, float, str]:
    """Wall and CPU seconds of one fresh process, and its stderr.

    The process runs in a scratch directory, so that ``crlb`` is the one
    installed or on ``PYTHONPATH``, not a checkout in the current directory.
    """
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run(
        argv, capture_output=True, text=True, env=env, check=True, cwd=tempfile.gettempdir()
    )
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out.stderr


def networks(folder: Path) -> dict[str, Path]:
    """Node-link files of 12 and 100 nodes (radius chosen for an average degree ~10)."""
    files = {}
    for n_agents, n_anchors, radius in ((8, 4, 0.6), (90, 10, 0.2)):
        G = crlb.random_network(n_agents, n_anchors, radius=radius, size=1.0, rng=1)
        path = folder / f"net{n_agents + n_anchors}.json"
        crlb.write_network(G, path)
        files[f"{n_agents + n_anchors}"] = path
    return files


def commands(files: dict[str, Path]) -> dict[str, list[str]]:
    py, cli = [sys.executable], [sys.executable, "-m", "crlb"]
    return {
        "python -c pass": [*py, "-c", "pass"],
        "python -c 'import numpy'": [*py, "-c", "import numpy"],
        "python -c 'import crlb'": [*py, "-c", "import crlb"],
        "crlb --help": [*cli, "--help"],
        "crlb g": [*cli, "g"],
        "crlb bound (12 nodes)": [*cli, "bound", str(files["12"])],
        "crlb bound (100 nodes)": [*cli, "bound", str(files["100"])],
        "crlb bound --sparse (100, warm cache)": [*cli, "bound", str(files["100"]), "--sparse"],
    }


def best_times(cmds: dict[str, list[str]], repeat: int) -> dict[str, tuple[float, float]]:
    """Best wall and best CPU time of each command over ``repeat`` interleaved rounds."""
    for argv in cmds.values():  # warm the OS file cache and the numba cache
        run_once(argv)
    best = {name: (float("inf"), float("inf")) for name in cmds}
    for _ in range(repeat):
        for name, argv in cmds.items():
            wall, cpu, _ = run_once(argv)
            best[name] = (min(best[name][0], wall), min(best[name][1], cpu))
    return best


def cold_compile(argv: list[str]) -> tuple[float, float, str, float]:
    """A run with an empty numba cache, then one that loads what it wrote."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        wall, cpu, stderr = run_once(argv, env)
        warm, _, _ = run_once(argv, env)
    return wall, cpu, stderr.strip(), warm


def _ok(met: bool) -> str:
    return "ok" if met else "MISSED"


def report(best: dict[str, tuple[float, float]]) -> None:
    base, numpy_base = best["python -c pass"][0], best["python -c 'import numpy'"][0]
    print(f"{'command':40} {'wall [s]':>9} {'CPU [s]':>8} {'/pass':>7} {'/numpy':>7}  target")
    for name, (wall, cpu) in best.items():
        target = TARGETS.get(name)
        verdict = (
            "" if target is None else f"< {target:g} s " + ("ok" if wall < target else "MISSED")
        )
        ratios = f"{wall / base:7.1f} {wall / numpy_base:7.2f}"
        print(f"{name:40} {wall:9.3f} {cpu:8.3f} {ratios}  {verdict}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 rounds, no cold-cache run")
    parser.add_argument("--repeat", type=int, default=None, help="rounds (default 7, quick 3)")
    parser.add_argument("--cold", type=int, default=2, help="empty-cache runs (default 2)")
    parser.add_argument("--cold-only", action="store_true", help="only the empty-cache runs")
    args = parser.parse_args(argv)
    repeat = args.repeat or (3 if args.quick else 7)
    print(
        f"python {sys.version.split()[0]}, crlb {crlb.__version__}, {os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.1f}, best of {repeat} fresh processes"
        # without a bytecode cache every process compiles crlb's sources again (+0.04 s on crlb g)
        + (", no .pyc cache (PYTHONDONTWRITEBYTECODE)" if sys.flags.dont_write_bytecode else "")
    )
    with tempfile.TemporaryDirectory() as folder:
        files = networks(Path(folder))
        cmds = commands(files)
        if not args.cold_only:
            report(best_times(cmds, repeat))
        if not args.quick or args.cold_only:
            report_cold(cmds["crlb bound --sparse (100, warm cache)"], args.cold)


def report_cold(argv: list[str], runs: int) -> None:
    """The first sparse call with an empty numba cache, ``runs`` times; the best CPU judged."""
    cpus = []
    for k in range(max(runs, 1)):
        wall, cpu, stderr, warm = cold_compile(argv)
        cpus.append(cpu)
        print(
            f"\nfirst sparse call, empty numba cache (run {k + 1}, load average "
            f"{os.getloadavg()[0]:.1f}): {wall:.1f} s wall, {cpu:.1f} s CPU; "
            f"the next run {warm:.2f} s"
        )
    verdict = "ok" if min(cpus) < 10.0 else "MISSED"
    print(f"first sparse call: best {min(cpus):.1f} s CPU (target < 10 s: {verdict})")
    print(f"its stderr: {stderr or '(nothing)'}")


if __name__ == "__main__":
    main()
