"""What each command imports: the CLI answers without loading what it does not use.

No wall-clock assertions (the benchmark benchmarks/bench_cli.py measures the
times); these tests pin the imports that the times come from.
"""

import os
import subprocess
import sys

import pytest

import crlb

NETWORK_STACK = ("scipy.linalg", "scipy.sparse", "networkx")
NEVER_FOR_SMALL_COMMANDS = ("numba", "sympy", "matplotlib", "xarray", "dask", "scipy.stats")


def _imports_of(argv: list[str], env: dict | None = None) -> tuple[set[str], str]:
    """Modules loaded by ``crlb ARGV`` in a fresh process (and the BLAS thread setting)."""
    code = (
        "import contextlib, io, os, sys\n"
        "from crlb.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        f"    main({argv!r})\n"
        "print(os.environ.get('OPENBLAS_NUM_THREADS'))\n"
        "print(' '.join(sorted(sys.modules)))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    threads, modules = out.stdout.strip().splitlines()[-2:]
    return set(modules.split()), threads


@pytest.fixture(scope="module")
def network_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("latency") / "net.json"
    crlb.write_network(crlb.random_network(8, 4, radius=0.6, size=1.0, rng=1), path)
    return str(path)


def test_g_loads_neither_the_network_stack_nor_compiled_kernels():
    modules, _ = _imports_of(["g", "--alpha", "0.5", "1.0"])
    assert "crlb.information" in modules
    assert modules.isdisjoint(NETWORK_STACK + NEVER_FOR_SMALL_COMMANDS)
    assert {"crlb.cli._paper", "crlb.cli._design"}.isdisjoint(modules)
    assert {"crlb.noise._fit", "crlb.noise._compare", "crlb.noise._empirical"}.isdisjoint(modules)


def test_dense_bound_loads_no_compiled_kernels(network_file):
    modules, _ = _imports_of(["bound", network_file, "--dense"])
    assert "crlb.bounds" in modules
    assert modules.isdisjoint((*NEVER_FOR_SMALL_COMMANDS, "scipy.spatial"))
    assert "crlb.linalg._selinv" not in modules


def test_cli_asks_for_one_blas_thread_unless_the_user_chose():
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    assert _imports_of(["--version"], env)[1] == "1"
    assert _imports_of(["--version"], {**env, "OMP_NUM_THREADS": "2"})[1] == "None"
