"""The public API: every exported name resolves, and `import crlb` stays light."""

import json
import subprocess
import sys

import pytest

import crlb

HEAVY = ("numba", "sympy", "matplotlib", "xarray", "dask")
# what the lazy top level keeps out of `import crlb` (networkx and scipy load with a function)
SCIPY_AND_GRAPHS = ("numpy", "scipy", "scipy.linalg", "scipy.sparse", "scipy.stats", "networkx")


def _loaded_after(code: str, modules: tuple[str, ...]) -> list[str]:
    """Which of ``modules`` a fresh interpreter has imported after running ``code``."""
    probe = f"{code}\nimport sys; print(sorted(m for m in {modules!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1].replace("'", '"'))


def test_every_exported_name_resolves():
    missing = [name for name in crlb.__all__ if not hasattr(crlb, name)]
    assert missing == []


def test_every_exported_name_resolves_in_a_fresh_process():
    # in a new interpreter, so that no test has imported the defining modules first
    code = (
        "import crlb\n"
        "missing = [n for n in crlb.__all__ if getattr(crlb, n, None) is None]\n"
        "print(missing)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_dir_lists_the_public_names_and_subpackages():
    listing = dir(crlb)
    assert set(crlb.__all__) <= set(listing)
    assert {"gnss", "linalg", "noise", "sweep"} <= set(listing)
    assert len(crlb.__all__) == len(set(crlb.__all__))


def test_lazy_name_is_the_defining_modules_object():
    from crlb.bounds import network_bounds
    from crlb.noise import ExGaussian

    assert crlb.network_bounds is network_bounds and crlb.ExGaussian is ExGaussian


def test_unknown_attribute_raises():
    with pytest.raises(AttributeError, match="no_such_thing"):
        crlb.no_such_thing  # noqa: B018


def test_moved_name_says_where_it_went():
    with pytest.raises(AttributeError, match=r"crlb\.gnss\.read_yuma in crlb 0\.2"):
        crlb.read_yuma  # noqa: B018


def test_import_does_not_load_heavy_optional_modules():
    assert _loaded_after("import crlb", HEAVY) == []


def test_import_does_not_load_numpy_scipy_or_networkx():
    assert _loaded_after("import crlb", SCIPY_AND_GRAPHS) == []


def test_help_does_not_load_numpy_scipy_or_networkx():
    code = (
        "import contextlib, io\n"
        "from crlb.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        "    main(['--help'])"
    )
    assert _loaded_after(code, SCIPY_AND_GRAPHS + HEAVY) == []


def test_subpackage_loads_on_first_use():
    assert _loaded_after("import crlb; crlb.gnss", ("crlb.gnss",)) == ["crlb.gnss"]


def test_theory_modules_are_attributes_as_before_the_lazy_top_level():
    code = "import crlb; assert crlb.mobile.mobile_bounds is crlb.mobile_bounds; crlb.errors"
    assert _loaded_after(code, ("crlb.mobile", "crlb.errors")) == ["crlb.errors", "crlb.mobile"]


def test_new_measurement_models_are_top_level_names():
    from crlb import measurements

    for name in ("Pseudorange", "QuantizedRSS", "Proximity"):
        assert name in crlb.__all__ and name in crlb._LAZY[".measurements"]
        assert getattr(crlb, name) is getattr(measurements, name)


def test_lazy_table_and_all_agree():
    table = {name for names in crlb._LAZY.values() for name in names}
    assert table == set(crlb.__all__)
