"""Fuzz the fits: any finite errors give a fit or a CrlbError, never another exception or a warning.

Errors at every magnitude (1e-300 m to 1e300 m, a few distinct values, huge
outliers among ordinary readings) for every family of :data:`crlb.noise.FAMILIES`,
with and without labels; a fit that succeeds has finite estimates inside their
domains, finite ordered intervals and a finite positive g.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from crlb.noise import FAMILIES, ExGaussian, Gaussian, fit_noise, los_nlos
from tests.fuzz._profile import fuzz_settings
from tests.fuzz._readers import outcome

BASE = los_nlos(0.6, Gaussian(1.0), ExGaussian(1.0, tau=5.0)).sample(400, rng=0)
MAGNITUDES = st.sampled_from([1e-300, 1e-150, 1e-8, 1.0, 1e8, 1e150, 1e300])


@st.composite
def error_arrays(draw) -> np.ndarray:
    """Plausible errors scaled and shifted to any magnitude, some replaced by extremes."""
    n = draw(st.sampled_from([0, 1, 5, 30, 60, 120, 400]))
    x = BASE[:n] * draw(MAGNITUDES) + draw(st.sampled_from([0.0, 1.0, -1e6, 1e300]))
    x = x.copy()
    for _ in range(draw(st.integers(0, 3))):
        if n:
            i = draw(st.integers(0, n - 1))
            x[i] = draw(st.floats(allow_nan=False, allow_infinity=False))
    if n and draw(st.booleans()):
        with np.errstate(all="ignore"):  # rounding 1e307 overflows inside numpy
            rounded = np.round(x, draw(st.integers(-2, 2)))  # few distinct values
        x = np.where(np.isfinite(rounded), rounded, x)
    return x


@fuzz_settings(max_examples=60)
@given(x=error_arrays(), name=st.sampled_from(list(FAMILIES)), labelled=st.booleans())
def test_any_errors_give_a_fit_or_a_crlb_error(x, name, labelled):
    mixture = name not in ("gaussian", "exgaussian")
    labels = np.arange(x.size) % 3 != 0 if labelled and mixture else None
    fit = outcome(lambda: fit_noise(x, name, labels))
    if fit is None:
        return
    assert np.all(np.isfinite(fit.estimate)) and np.all(np.isfinite(fit.interval))
    assert np.all(fit.interval[:, 0] <= fit.interval[:, 1])
    assert math.isfinite(fit.g) and fit.g > 0.0
    assert fit.g_interval[0] <= fit.g <= fit.g_interval[1]
    for n, v in zip(fit.names, fit.estimate):
        if n == "alpha":
            assert 0.0 < v < 1.0
        elif n not in ("loc", "nlos_loc"):
            assert v > 0.0
