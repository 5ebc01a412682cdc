"""Analytic gradients of the measurement models against central finite differences."""

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.measurements import RSS, Bearing, Elevation, Range, default_modalities

# Central differences with step h have truncation error O(h^2 f''') ~ 1e-10 for
# these smooth functions at distances ~1-10 m, and rounding error ~eps/h ~ 1e-11.
H = 1e-5
RTOL = 1e-7


def numeric_gradient(model, diff, **params):
    grad = np.empty_like(diff)
    for j in range(diff.shape[1]):
        step = np.zeros(diff.shape[1])
        step[j] = H
        fp, fm = model.value(diff + step, **params), model.value(diff - step, **params)
        if isinstance(model, (Bearing,)):
            delta = np.angle(np.exp(1j * (fp - fm)))  # unwrap across the branch cut
        else:
            delta = fp - fm
        grad[:, j] = delta / (2 * H)
    return grad


@pytest.mark.parametrize("model", [Range(), Bearing(), RSS(), Elevation()], ids=lambda m: m.name)
@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_matches_finite_differences(model, dim):
    if isinstance(model, Elevation) and dim == 2:
        pytest.skip("elevation is a 3-D measurement")
    rng = np.random.default_rng(7)
    diff = rng.uniform(-10, 10, size=(50, dim))
    diff = diff[np.linalg.norm(diff[:, :2], axis=1) > 0.5]
    params = (
        {"path_loss_exponent": rng.uniform(1.5, 4, size=len(diff))}
        if isinstance(model, RSS)
        else {}
    )
    analytic = model.gradient(diff, **params)
    numeric = numeric_gradient(model, diff, **params)
    scale = np.max(np.abs(analytic), axis=1, keepdims=True)
    np.testing.assert_allclose(analytic / scale, numeric / scale, atol=RTOL)


def test_range_gradient_is_unit_direction():
    diff = np.array([[3.0, 4.0, 12.0]])
    np.testing.assert_allclose(Range().gradient(diff), diff / 13.0, rtol=1e-15)


def test_bearing_has_no_information_along_the_line_of_sight():
    rng = np.random.default_rng(0)
    diff = rng.normal(size=(20, 2))
    g = Bearing().gradient(diff)
    np.testing.assert_allclose(np.sum(g * diff, axis=1), 0.0, atol=1e-12)


def test_rss_value_and_gradient_scale_with_exponent():
    diff = np.array([[10.0, 0.0]])
    assert RSS(p0=-40.0).value(diff, path_loss_exponent=3.0)[0] == pytest.approx(-70.0)
    g2 = RSS().gradient(diff, path_loss_exponent=2.0)
    g4 = RSS().gradient(diff, path_loss_exponent=4.0)
    np.testing.assert_allclose(g4, 2 * g2)
    np.testing.assert_allclose(g2[0, 0], -20 / np.log(10) / 10.0)


def test_degenerate_links_are_flagged():
    diff = np.array([[0.0, 0.0, 5.0], [1.0, 0.0, 0.0]])
    assert Range().degenerate(diff).tolist() == [False, False]
    assert Bearing().degenerate(diff).tolist() == [True, False]
    assert Range().degenerate(np.zeros((1, 2))).tolist() == [True]


def test_elevation_needs_3d():
    with pytest.raises(InvalidParameterError, match="3-D"):
        Elevation().gradient(np.ones((2, 2)))


def test_registry_names():
    names = {"range", "bearing", "elevation", "rss", "qrss", "proximity"}
    assert set(default_modalities()) == names


# ----------------------------------------------- extreme magnitudes (issue 11, class 4)


def test_norm_neither_overflows_nor_underflows():
    from crlb.measurements import norm

    d = np.array([[3e300, 4e300], [3e-300, 4e-300], [3.0, 4.0], [0.0, 0.0], [1e308, 1e308]])
    np.testing.assert_allclose(norm(d), [5e300, 5e-300, 5.0, 0.0, np.sqrt(2) * 1e308], rtol=1e-15)
    assert norm(np.array([3e-320, 4e-320])) == norm(np.array([3e-320, 4e-320]))  # 0-d: no error
    assert norm(np.zeros((0, 2))).shape == (0,)


@pytest.mark.parametrize("scale", [1e-300, 1e-160, 1e160, 1e300])
def test_gradients_at_extreme_separations(scale):
    """The range gradient is a unit vector at any separation (np.linalg.norm overflowed to inf
    at 1e200 and underflowed to 0 at 1e-200, giving 0 or nan); the others scale as 1/d."""
    rng = np.random.default_rng(3)
    diff = rng.uniform(-1, 1, size=(20, 3))
    ref = {m.name: m.gradient(diff) for m in (Range(), Bearing(), RSS(), Elevation())}
    np.testing.assert_allclose(Range().gradient(scale * diff), ref["range"], rtol=1e-15)
    for m in (Bearing(), RSS(), Elevation()):
        with np.errstate(over="ignore", under="ignore"):
            expect = ref[m.name] / scale
        got = m.gradient(scale * diff)
        ok = np.isfinite(expect) & (np.abs(expect) > 1e-300)
        np.testing.assert_allclose(got[ok], expect[ok], rtol=1e-13)
    assert not Range().degenerate(scale * diff).any()


def test_rss_p0_must_be_a_number():
    assert RSS(p0=-40).p0 == -40.0
    for bad in ("0", None, True, float("nan"), float("inf")):
        with pytest.raises(InvalidParameterError, match="p0"):
            RSS(p0=bad)
