"""Stairs patches: the floor height, point by point and over arrays."""

import math

import numpy as np
import pytest

from vrpc.world.terrain import Stairs


@pytest.mark.parametrize("profile", ["up_down", "up"])
def test_heights_over_an_array_are_the_point_by_point_heights(profile):
    a = math.radians(30.0)
    d = (math.cos(a), math.sin(a))
    n = (-d[1], d[0])
    corners = [(2.0 + s * d[0] + t * n[0], 1.0 + s * d[1] + t * n[1])
               for s, t in ((0, 0), (2.8, 0), (2.8, 1.2), (0, 1.2))]
    st = Stairs(tuple(corners), steps=3, rise=0.1, direction=d, profile=profile)
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = st.shape.bounds
    pts = np.column_stack([rng.uniform(x0 - 0.5, x1 + 0.5, 4000),
                           rng.uniform(y0 - 0.5, y1 + 0.5, 4000)])
    pts = np.vstack([pts, np.asarray(corners)])  # on the boundary: covered
    one_by_one = np.array([st.height_at(float(x), float(y)) for x, y in pts])
    assert np.array_equal(st.heights_at(pts), one_by_one)
    assert set(np.round(one_by_one, 6)) == {0.0, *np.round(st.tread_heights(), 6)}
    assert st.heights_at(np.zeros((0, 2))).shape == (0,)
