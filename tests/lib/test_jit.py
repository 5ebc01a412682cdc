"""The compile notice: printed once on a cold numba cache, silent once the cache is warm."""

import subprocess
import sys
import textwrap

import pytest

from crlb._lib.jit import announce_compilation, cold_kernels

pytest.importorskip("numba")

KERNELS = """
from numba import njit


@njit(cache=True)
def used(x):
    return x + 1


@njit(cache=True)
def unused(x):
    return x - 1
"""

RUN = """
import io, sys
import coldpkg.kern
from crlb._lib.jit import announce_compilation
out = io.StringIO()
printed = announce_compilation("coldpkg", "the test kernels", seconds="1 s", stream=out)
coldpkg.kern.used(1)
print(printed, out.getvalue().strip())
"""


def _run(tmp_path):
    env_path = f"{tmp_path}"
    code = f"import sys; sys.path.insert(0, {env_path!r})\n" + RUN
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_notice_on_cold_cache_only(tmp_path):
    pkg = tmp_path / "coldpkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "kern.py").write_text(textwrap.dedent(KERNELS))
    first = _run(tmp_path)
    assert first.startswith("True crlb: compiling the test kernels with numba (about 1 s;")
    # `used` is cached now; `unused` never compiled, but one warm kernel means
    # an installed cache: no notice for the odd kernel no run has needed
    assert _run(tmp_path) == "False"


def test_modules_without_kernels_are_silent():
    import json

    assert cold_kernels([json]) == ([], 0)
    assert announce_compilation("json", "nothing", seconds="0 s") is False


CALLER = """
from numba import njit


@njit(cache=False)
def inner(x):
    return 2 * x


@njit(cache=False)
def outer(x):
    return inner(x) + 1
"""


def test_plain_python_twins_call_each_other_and_compile_nothing(tmp_path, monkeypatch):
    from crlb._lib.jit import numba_kernels, plain_python

    (tmp_path / "twinkern.py").write_text(textwrap.dedent(CALLER))
    monkeypatch.syspath_prepend(str(tmp_path))
    import twinkern

    twins = plain_python(twinkern)
    assert twins.outer(3) == 7
    assert not twinkern.outer.overloads and not twinkern.inner.overloads  # nothing compiled
    assert numba_kernels(twinkern).outer is twinkern.outer
    assert twinkern.outer(3) == 7  # the compiled route agrees
