"""crlb._lib.special against mpmath (40 digits) and scipy.special.

The claim (module docstring): relative error at most ERFCX_TOL for erfcx and
LOG_NDTR_TOL for log_ndtr wherever the result is a normal float. The grids are
dense in the regions where the formula changes (the Taylor piece, the binade
tables, the continued fraction, the reflection for x < 0; the two branches of
log_ndtr) and random in between.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest
import scipy.special as sc

from crlb._lib import special
from crlb._lib.special import erfcx, expit, log_ndtr, logit

ROOT = Path(__file__).resolve().parents[2]

EPS = np.finfo(float).eps  # 2.2e-16
# 2 ulp of a result in [1, 2) (erfcx of x < 0 rounds 2 exp(x^2) and the difference)
ERFCX_TOL = 4.5e-16
# 3 ulp: log1p(-q) with q = erfcx(x/sqrt 2) exp(-x^2/2) / 2 rounds four times
LOG_NDTR_TOL = 6.7e-16
TINY = np.finfo(float).tiny  # smallest normal float
SUBNORMAL = 5e-324


def mp_erfcx(x: float) -> float:
    with mp.workdps(40):
        v = mp.mpf(x)
        if v > 1e8:  # mpmath's erfc overflows near 1e300; the asymptotic series is exact here
            w = 1 / (2 * v * v)
            return float((1 - w * (1 - 3 * w * (1 - 5 * w))) / (mp.sqrt(mp.pi) * v))
        return float(mp.exp(v * v) * mp.erfc(v))


def mp_log_ndtr(x: float) -> float:
    with mp.workdps(40):
        v = mp.mpf(x)
        # log1p(-Phi(-x)) for x > 0: Phi(x) itself rounds to 1 at 40 digits beyond x = 13
        return float(mp.log(mp.ncdf(v)) if v < 0 else mp.log1p(-mp.ncdf(-v)))


def erfcx_grid() -> np.ndarray:
    rng = np.random.default_rng(20261217)
    edges = 2.0 ** np.arange(-4, 7)  # ends of the piece at 0, the binades, the CF start
    neg = edges[edges < 26.0]  # erfcx(-x) overflows from x = 26.63
    return np.concatenate(
        [
            np.linspace(-26.62, 0.0, 1500),
            np.linspace(0.0, 70.0, 2500),
            rng.uniform(-26.62, 70.0, 1500),
            np.geomspace(1e-300, 1e300, 600),
            -np.geomspace(1e-300, 26.62, 300),
            np.concatenate([np.nextafter(edges, 0.0), edges, np.nextafter(edges, np.inf)]),
            np.concatenate([-np.nextafter(neg, 0.0), -neg, -np.nextafter(neg, np.inf)]),
        ]
    )


def log_ndtr_grid() -> np.ndarray:
    rng = np.random.default_rng(17)
    return np.concatenate(
        [
            np.linspace(-40.0, 37.5, 3000),
            rng.uniform(-40.0, 37.5, 1500),
            np.geomspace(1e-300, 37.5, 400),
            -np.geomspace(1e-300, 1e150, 600),
        ]
    )


@pytest.fixture(scope="module")
def erfcx_ref() -> tuple[np.ndarray, np.ndarray]:
    x = erfcx_grid()
    return x, np.array([mp_erfcx(v) for v in x])


@pytest.fixture(scope="module")
def log_ndtr_ref() -> tuple[np.ndarray, np.ndarray]:
    x = log_ndtr_grid()
    return x, np.array([mp_log_ndtr(v) for v in x])


def rel_err(a: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.abs(a - ref) / np.abs(ref)


# --- against mpmath ---------------------------------------------------------


def test_erfcx_against_mpmath(erfcx_ref):
    x, ref = erfcx_ref
    assert np.all(np.isfinite(ref)) and np.all(ref > TINY)  # the grid stays in the normal range
    err = rel_err(erfcx(x), ref)
    assert err.max() <= ERFCX_TOL, (err.max(), x[err.argmax()])


def test_log_ndtr_against_mpmath(log_ndtr_ref):
    x, ref = log_ndtr_ref
    assert np.all(np.abs(ref) > TINY)
    err = rel_err(log_ndtr(x), ref)
    assert err.max() <= LOG_NDTR_TOL, (err.max(), x[err.argmax()])


def test_log_ndtr_subnormal_tail():
    # log Phi(x) = -Phi(-x) is subnormal from x = 37.5 and 0 (-0.0) from 38.5: absolute error
    # of a few subnormal units (scipy returns -0.0 there already)
    x = np.linspace(37.5, 38.6, 200)
    ref = np.array([mp_log_ndtr(v) for v in x])
    assert np.all(np.abs(log_ndtr(x) - ref) <= 2 * SUBNORMAL)


def test_erfcx_huge_and_subnormal_results():
    # erfcx(x) ~ 1/(sqrt(pi) x): subnormal from x = 2.6e307; inf -> 0
    x = np.array([1e300, 1e307, 1e308, np.finfo(float).max])
    ref = np.array([mp_erfcx(v) for v in x])
    assert np.all(np.abs(erfcx(x) - ref) <= np.maximum(ERFCX_TOL * ref, 2 * SUBNORMAL))


# --- against scipy ------------------------------------------------------------


def test_erfcx_against_scipy(erfcx_ref):
    x, ref = erfcx_ref
    ours, theirs = erfcx(x), sc.erfcx(x)
    # for x >= -1 scipy is itself within 4 ulp: the two agree to ERFCX_TOL + 4 eps
    keep = x >= -1.0
    assert np.all(rel_err(ours[keep], theirs[keep]) <= ERFCX_TOL + 4 * EPS)
    # below, scipy's exp(x*x) carries x^2 eps (3.6e-15 at x = -6); ours does not
    assert rel_err(ours, ref).max() < rel_err(theirs, ref).max()


def test_log_ndtr_against_scipy(log_ndtr_ref):
    x, ref = log_ndtr_ref
    ours, theirs = log_ndtr(x), sc.log_ndtr(x)
    keep = x <= 1.0  # for larger x scipy loses up to 1e3 ulp (2.4e-13 at x = 37)
    assert np.all(rel_err(ours[keep], theirs[keep]) <= LOG_NDTR_TOL + 4 * EPS)
    assert rel_err(ours, ref).max() < rel_err(theirs, ref).max()


def test_expit_logit_against_scipy():
    x = np.concatenate([np.linspace(-800.0, 800.0, 4001), [0.0, -0.0, np.inf, -np.inf]])
    # three roundings each; below x = -708 scipy flushes to 0 what is subnormal here
    np.testing.assert_allclose(expit(x), sc.expit(x), rtol=4 * EPS, atol=TINY)
    p = np.concatenate([np.linspace(0.0, 1.0, 2001), [1e-300, 1 - EPS / 2]])
    want, got = sc.logit(p), logit(p)
    assert np.array_equal(np.isinf(got), np.isinf(want))
    finite = np.isfinite(want)
    # log p - log1p(-p): absolute error ~2 eps where the log-odds is near 0 (p near 1/2)
    np.testing.assert_allclose(got[finite], want[finite], rtol=4 * EPS, atol=4 * EPS)


# --- special values, shapes ---------------------------------------------------


def test_special_values():
    x = np.array([0.0, -0.0, 5e-324, -5e-324, np.inf, -np.inf, np.nan, -26.62, -26.64, -1e300])
    got = erfcx(x)
    np.testing.assert_array_equal(got[:6], [1.0, 1.0, 1.0, 1.0, 0.0, np.inf])
    assert np.isnan(got[6])
    assert np.isfinite(got[7]) and got[8] == np.inf and got[9] == np.inf
    got = log_ndtr(np.array([0.0, -0.0, np.inf, -np.inf, np.nan, -1e300, 1e300, 5e-324]))
    np.testing.assert_array_equal(got[[0, 1, 7]], -np.log(2.0))
    assert got[2] == 0.0 and got[3] == -np.inf and np.isnan(got[4])
    assert got[5] == -np.inf and got[6] == 0.0
    assert np.isnan(expit(np.nan)) and np.isnan(logit(np.nan))
    np.testing.assert_array_equal(logit(np.array([0.0, 1.0])), [-np.inf, np.inf])
    assert np.isnan(logit(1.5)) and np.isnan(logit(-0.5))


@pytest.mark.parametrize("f", [erfcx, log_ndtr, expit, logit])
def test_shapes_and_scalars(f):
    assert isinstance(f(0.25), np.floating) and np.ndim(f(0.25)) == 0
    x = np.linspace(0.05, 0.95, 12).reshape(3, 4)
    assert f(x).shape == (3, 4)
    np.testing.assert_array_equal(f(x)[1], f(x[1]))
    assert f(np.array([])).shape == (0,)
    np.testing.assert_array_equal(f([0.5, 0.25]), f(np.array([0.5, 0.25])))


def test_inputs_are_not_modified():
    x = np.array([-3.0, 0.01, 1.0, 100.0])
    before = x.copy()
    for f in (erfcx, log_ndtr, expit, logit):
        f(x)
    np.testing.assert_array_equal(x, before)


# --- the tables are what the generator makes ------------------------------------


def _generator():
    spec = importlib.util.spec_from_file_location("gen", ROOT / "tools" / "gen_special_coeffs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_tables_regenerate():
    gen = _generator()
    assert special._c.SPLIT == gen.SPLIT
    n_rows = len(gen.EXPONENTS) * gen.SPLIT
    table = special._TABLE
    assert table.shape == (n_rows + 1, gen.DEGREE + 1)
    assert tuple(gen.zero_row()) == tuple(table[-1])
    assert table[-1, 0] == 1.0  # so erfcx(0) = 1 exactly
    for row in (0, 37, n_rows - 1):  # a few rows: the whole table takes a few seconds
        e, j = gen.EXPONENTS[row // gen.SPLIT], row % gen.SPLIT
        assert tuple(gen.binade_row(e, j)) == tuple(table[row])


def test_table_pieces_are_continuous():
    # neighbouring pieces agree at their common end to a few ulp
    t = special._TABLE[:-1].T  # (degree + 1, binade pieces); the last row is [0, 1/16)
    right = t.sum(axis=0)[:-1]  # p(t = 1) of each piece
    left = (t * (-1.0) ** np.arange(t.shape[0])[:, None]).sum(axis=0)[1:]  # p(t = -1) of next
    np.testing.assert_allclose(left, right, rtol=8 * EPS)


# --- the point of it: crlb g without scipy.special -------------------------------


def test_crlb_g_does_not_import_scipy_special(tmp_path):
    code = (
        "import runpy, sys\n"
        "sys.argv = ['crlb', 'g']\n"
        "try:\n"
        "    runpy.run_module('crlb', run_name='__main__')\n"
        "except SystemExit as e:\n"
        "    assert not e.code, e.code\n"
        "print(sorted(m for m in sys.modules if m.startswith('scipy')))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr
    assert "g [1/m^2]" in out.stdout
    loaded = out.stdout.strip().splitlines()[-1]
    assert "'scipy.special'" not in loaded, loaded  # (in fact no scipy module at all, now)
