"""Pinhole camera: back-projection, projection, masking of invalid depth, ray-cast frames."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vrpc.perceive.camera import (
    backproject,
    camera_to_map,
    depth_to_points,
    intrinsics_from_fov,
    look_at_pose,
    map_to_camera,
    pixel_rays,
    project_points,
    valid_depth_mask,
)
from vrpc.perceive.synthetic import Box, SyntheticScene, render_frame


def test_intrinsics_from_vertical_fov():
    k = intrinsics_from_fov(640, 480, 90)
    assert k.fy == pytest.approx(240.0) and k.fx == k.fy
    assert (k.cx, k.cy) == (320.0, 240.0)


def test_pixel_centres_and_optical_axis():
    k = intrinsics_from_fov(4, 2, 90)  # f = 1 px
    pts = backproject(np.array([1, 2]), np.array([0, 1]), np.array([2.0, 2.0]), k)
    # pixel (1, 0) centre (1.5, 0.5): x = (1.5 − 2)·2/1 = −1, y = (0.5 − 1)·2 = −1
    np.testing.assert_allclose(pts, [[-1.0, -1.0, 2.0], [1.0, 1.0, 2.0]])
    rays = pixel_rays(k)
    assert rays.shape == (2, 4, 3)
    np.testing.assert_allclose(rays[0, 1], [-0.5, -0.5, 1.0])


@settings(max_examples=50, deadline=None)
@given(
    st.floats(-3, 3),
    st.floats(-3, 3),
    st.floats(0.2, 1.5),
    st.floats(-math.pi, math.pi),
    st.floats(0.5, 6.0),
    st.floats(-0.5, 0.5),
)
def test_project_backproject_round_trip(x, y, z, yaw, dist, dz):
    k = intrinsics_from_fov(320, 240, 70)
    eye = (x, y, z)
    target = (x + dist * math.cos(yaw), y + dist * math.sin(yaw), z + dz)
    pose = look_at_pose(eye, target)
    r = pose[:3, :3]
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    assert abs(r[2, 0]) < 1e-12  # camera x stays horizontal
    rng = np.random.default_rng(0)
    pc = np.column_stack([rng.uniform(-1, 1, 20), rng.uniform(-1, 1, 20), rng.uniform(0.5, 5, 20)])
    pm = camera_to_map(pc, pose)
    np.testing.assert_allclose(map_to_camera(pm, pose), pc, atol=1e-9)
    uv, depth = project_points(pm, pose, k)
    np.testing.assert_allclose(depth, pc[:, 2], atol=1e-9)
    back = backproject(uv[:, 0] - 0.5, uv[:, 1] - 0.5, depth, k)
    np.testing.assert_allclose(back, pc, atol=1e-9)


def test_points_behind_camera_get_no_pixel():
    k = intrinsics_from_fov(320, 240, 70)
    pose = look_at_pose((0, 0, 1), (1, 0, 1))
    uv, z = project_points(np.array([[-1.0, 0, 1], [2.0, 0, 1]]), pose, k)
    assert np.all(np.isnan(uv[0])) and z[0] < 0
    np.testing.assert_allclose(uv[1], [160, 120])


def test_depth_to_points_masks_invalid_values():
    k = intrinsics_from_fov(8, 6, 60, range_m=5.0, near_m=0.1)
    d = np.full((6, 8), 2.0, np.float32)
    d[0, 0] = np.nan
    d[0, 1] = np.inf
    d[0, 2] = -np.inf
    d[0, 3] = 0.05  # nearer than near_m
    d[0, 4] = 9.0  # beyond range
    d[0, 5] = -1.0
    assert valid_depth_mask(d, k).sum() == 48 - 6
    pts, u, v = depth_to_points(d, k)
    assert len(pts) == 42 and np.all(np.isfinite(pts))
    assert not np.any((v == 0) & (u < 6))
    # box region and stride
    _, u_b, v_b = depth_to_points(d, k, (2, 1, 6, 5), stride=2)
    assert set(zip(u_b.tolist(), v_b.tolist(), strict=True)) == {(2, 1), (4, 1), (2, 3), (4, 3)}
    mask = np.zeros((6, 8), bool)
    mask[0, :] = True
    _, u_m, _ = depth_to_points(d, k, mask)
    assert sorted(u_m.tolist()) == [6, 7]


def test_ray_cast_frame_is_geometrically_consistent():
    k = intrinsics_from_fov(160, 120, 70)
    sc = SyntheticScene().add(Box((3.0, 0.0, 0.5), (1.0, 1.0, 1.0), cls="box"), "b")
    pose = look_at_pose((0, 0, 0.6), (3, 0, 0.3))
    fr = render_frame(sc, k, pose)
    assert fr.depth is not None and fr.depth.dtype == np.float32 and fr.depth.shape == (120, 160)
    assert fr.segmentation is not None and fr.segmentation.dtype == np.int32
    pts, u, v = depth_to_points(fr.depth, k)
    pm = camera_to_map(pts, pose)
    seg = fr.segmentation[v, u]
    floor = pm[seg < 0]
    box = pm[seg == 0]
    np.testing.assert_allclose(floor[:, 2], 0.0, atol=1e-6)
    # box points lie on the box surface: front face x = 2.5 or top z = 1
    on_face = np.isclose(box[:, 0], 2.5, atol=1e-6) | np.isclose(box[:, 2], 1.0, atol=1e-6)
    assert on_face.all()
    assert np.all(np.abs(box[:, 1]) <= 0.5 + 1e-6)
