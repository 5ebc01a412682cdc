"""Tests of crlb.scaling.Field: geometry, validation, sampling, sweep specifications."""

from __future__ import annotations

import numpy as np
import pytest

from crlb.errors import InvalidParameterError
from crlb.scaling import Field, uniform_deployments

L_SHAPE = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]


def test_areas_bounds_and_orientation():
    assert Field.square(3.0).area == 9.0
    assert Field.rectangle(4.0, 0.5).area == 2.0
    f = Field.polygon(L_SHAPE[::-1])  # clockwise in, counter-clockwise out
    assert f.area == pytest.approx(3.0, rel=1e-15)
    assert f.bounds == (0.0, 0.0, 2.0, 2.0)
    assert f.vertices.flags.writeable is False


def test_contains_non_convex():
    f = Field.polygon(L_SHAPE)
    pts = np.array([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5], [-0.1, 0.5], [2.5, 0.5]])
    assert f.contains(pts).tolist() == [True, True, True, False, False, False]
    assert Field.torus(1.0).contains(np.array([[5.0, -3.0]])).all()


@pytest.mark.parametrize(
    "vertices, match",
    [
        ([(0, 0), (1, 0)], "at least 3"),
        ([(0, 0), (1, 0), (2, 0)], "zero area"),
        ([(0, 0), (3, 0), (3, 2), (1, -1), (0, 2)], "not simple"),  # an edge crosses another
        ([(0, 0), (1, 0), (np.nan, 1)], "finite"),
    ],
)
def test_invalid_polygons(vertices, match):
    with pytest.raises(InvalidParameterError, match=match) as exc:
        Field.polygon(vertices)
    assert exc.value.param == "vertices"


def test_closing_vertex_is_dropped():
    f = Field.polygon([(0, 0), (1, 0), (1, 1), (0, 0)])
    assert len(f.vertices) == 3


def test_triangulation_covers_the_polygon():
    rng = np.random.default_rng(0)
    for verts in (L_SHAPE, [(0, 0), (4, 0), (4, 3), (2, 1), (0, 3)], [(0, 0), (1, 0), (0, 1)]):
        f = Field.polygon(verts)
        t = f.triangles()
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        areas = 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
        assert np.all(areas > 0) and areas.sum() == pytest.approx(f.area, rel=1e-12)
        # every triangle's centroid is inside the field
        assert f.contains(t.mean(axis=1)).all()
        x = f.sample(rng, 50)
        assert f.contains(x).all()


def test_square_and_torus_sample_as_the_original_studies():
    # the square [0, L]^2 draws exactly what uniform_deployments drew before fields existed
    old = uniform_deployments(4, (3, 5), 10.0, rng=7)
    box = Field.polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
    for f in (Field.square(10.0), Field.torus(10.0), box):
        new = uniform_deployments(4, (3, 5), 1.0, rng=7, field=f)
        for a, b in zip(old, new):
            np.testing.assert_array_equal(a, b)


def test_polygon_sampling_is_uniform():
    f = Field.polygon(L_SHAPE)
    x = f.sample(np.random.default_rng(1), 60_000)
    assert f.contains(x).all()
    # each of the three unit squares holds a third of the points (binomial s.e. ~ 0.0019)
    counts = [np.mean((x[:, 0] // 1 == i) & (x[:, 1] // 1 == j)) for i, j in ((0, 0), (1, 0),
                                                                              (0, 1))]  # fmt: skip
    np.testing.assert_allclose(counts, 1 / 3, atol=5 * 0.0019)


def test_spec_round_trip():
    for f in (
        Field.square(100.0),
        Field.torus(50.0),
        Field.rectangle(200.0, 50.0),
        Field.polygon(np.array(L_SHAPE) * 57.7),
    ):
        spec, size = f.spec()
        g = Field.from_spec(spec, size)
        assert g.kind == f.kind
        np.testing.assert_allclose(g.vertices, f.vertices, rtol=1e-15, atol=1e-12)
    assert Field.square(100.0).spec() == ("square", 100.0)
    with pytest.raises(InvalidParameterError, match="polygon:") as exc:
        Field.from_spec("hexagon", 1.0)
    assert exc.value.param == "field"
    with pytest.raises(InvalidParameterError, match="polygon:x0"):
        Field.from_spec("polygon:0 0,1", 1.0)


def test_difference_is_the_minimum_image_on_the_torus_only():
    a, b = np.array([9.5, 0.5]), np.array([0.5, 0.5])
    np.testing.assert_allclose(Field.torus(10.0).difference(a, b), [-1.0, 0.0])
    np.testing.assert_allclose(Field.square(10.0).difference(a, b), [9.0, 0.0])


def test_describe():
    assert Field.rectangle(200.0, 50.0).describe() == "200 x 50 m rectangle"
    assert "6-gon" in Field.polygon(L_SHAPE).describe()
