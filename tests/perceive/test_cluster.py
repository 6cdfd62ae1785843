"""Point-cloud segmentation: DBSCAN per detection, centroid, hull size, footprint fits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.cluster import ClusterConfig, ClusterDrop, clip_box, cluster_detection
from vrpc.perceive.dbscan import available_backends, dbscan, voxel_downsample
from vrpc.perceive.detect import SimDetector
from vrpc.perceive.shapes import fit_circle, fit_rect, footprint_estimate, min_area_rect
from vrpc.perceive.synthetic import Box, Cylinder, SyntheticScene, render_frame


def _cluster_of(frame, cls, masks, config=None):
    det = next(d for d in SimDetector(masks=masks).detect(frame) if d.cls == cls)
    k = frame.intrinsics
    box = clip_box(det.box_xyxy, k.width, k.height)
    assert box is not None
    return cluster_detection(frame.depth, k, frame.camera_pose, box, det.mask, config)


@pytest.mark.parametrize("masks", [True, False])
@pytest.mark.parametrize("rel", [0.5, 0.8, 1.0, -0.6])
def test_box_at_3m_centre_and_hull_size(masks, rel):
    # rel: the box's yaw relative to the viewing ray; two faces are well visible
    yaw = 0.2 + rel
    size = (0.6, 0.4, 0.7)
    centre = (3.0 * math.cos(0.2), 3.0 * math.sin(0.2))
    sc = SyntheticScene().add(Box((*centre, size[2] / 2), size, yaw, cls="box"), "b")
    sc.add_wall((4.5, -3.0), (4.5, 3.0))
    k = intrinsics_from_fov(320, 240, 70)
    pose = look_at_pose((0, 0, 0.45), (3, 0, 0.35))
    fr = render_frame(sc, k, pose, depth_noise_m=0.004, depth_noise_quadratic=0.001, seed=3)
    cl = _cluster_of(fr, "box", masks)
    fp = footprint_estimate(cl.points[:, :2], (0.0, 0.0), rect=cl.rect)
    assert fp.kind == "rect"
    assert math.dist(fp.center, centre) < 0.05
    assert fp.size[0] == pytest.approx(0.6, rel=0.1)
    assert fp.size[1] == pytest.approx(0.4, rel=0.1)
    assert cl.hull_size[2] == pytest.approx(0.7, rel=0.1)
    # the rectangle's long side follows the box's x axis (mod π)
    d = (fp.yaw - yaw) % math.pi
    assert min(d, math.pi - d) < math.radians(6)
    # the raw centroid is biased toward the camera, by less than half the box's diagonal
    assert math.dist(cl.centroid[:2], centre) < 0.5 * math.hypot(0.6, 0.4)


@pytest.mark.parametrize("masks", [True, False])
def test_face_on_square_box_is_completed_behind_its_face(masks):
    centre = (3.0, 0.3)
    yaw = math.atan2(0.3, 3.0)
    sc = SyntheticScene().add(Box((*centre, 0.3), (0.5, 0.5, 0.6), yaw, cls="b"), "b1")
    k = intrinsics_from_fov(320, 240, 70)
    fr = render_frame(sc, k, look_at_pose((0, 0, 0.45), (3, 0, 0.3)), depth_noise_m=0.003)
    cl = _cluster_of(fr, "b", masks)
    fp = footprint_estimate(cl.points[:, :2], (0.0, 0.0), rect=cl.rect)
    assert fp.size[0] == pytest.approx(0.5, rel=0.1)
    assert math.dist(fp.center, centre) < 0.05  # the raw face is 0.25 m in front of the centre


@pytest.mark.parametrize("masks", [True, False])
def test_cylinder_at_3m_centre_and_size(masks):
    centre = (3.0 * math.cos(-0.25), 3.0 * math.sin(-0.25))
    sc = SyntheticScene().add(Cylinder((*centre, 0.0), 0.25, 0.8, cls="can"), "c")
    sc.add_wall((5.0, -3.0), (5.0, 3.0))
    k = intrinsics_from_fov(320, 240, 70)
    fr = render_frame(sc, k, look_at_pose((0, 0, 0.45), (3, 0, 0.3)), depth_noise_m=0.005, seed=1)
    cl = _cluster_of(fr, "can", masks)
    fp = footprint_estimate(cl.points[:, :2], (0.0, 0.0), rect=cl.rect)
    assert fp.kind == "circle"
    assert math.dist(fp.center, centre) < 0.05
    assert fp.size[0] == pytest.approx(0.5, rel=0.1)
    assert cl.hull_size[2] == pytest.approx(0.8, rel=0.1)
    assert cl.hull_size[0] == pytest.approx(0.5, rel=0.1)  # the visible half is 2r wide


def test_box_only_detection_picks_the_object_not_the_background():
    # a can in front of a wall, a second can half inside the first one's box, farther back
    sc = SyntheticScene().add(Cylinder((3.0, 0.0, 0.0), 0.25, 0.8, cls="can"), "c1")
    sc.add(Cylinder((4.2, 0.35, 0.0), 0.3, 1.2, cls="bin"), "c2")
    sc.add_wall((5.0, -3.0), (5.0, 3.0))
    k = intrinsics_from_fov(320, 240, 70)
    fr = render_frame(sc, k, look_at_pose((0, 0, 0.45), (3, 0, 0.3)), depth_noise_m=0.003)
    for pick in ("center", "nearest"):
        cl = _cluster_of(fr, "can", masks=False, config=ClusterConfig(pick=pick))
        assert cl.n_clusters >= 2
        fp = footprint_estimate(cl.points[:, :2], (0.0, 0.0), rect=cl.rect)
        assert math.dist(fp.center, (3.0, 0.0)) < 0.05
        assert np.all(cl.points[:, 0] < 3.3)


def test_eps_grows_with_range_so_far_objects_stay_whole():
    k = intrinsics_from_fov(320, 240, 70)
    for dist in (2.0, 7.0):
        sc = SyntheticScene().add(Box((dist, 0.0, 0.5), (0.5, 0.5, 1.0), 0.6, cls="box"), "b")
        fr = render_frame(sc, k, look_at_pose((0, 0, 0.5), (dist, 0, 0.5)), depth_noise_m=0.01)
        cl = _cluster_of(fr, "box", masks=True)
        assert cl.n_clusters == 1
        f = k.fy
        assert cl.eps_m >= 3.0 * cl.stride * cl.range_m / f - 1e-9
        total = np.count_nonzero(fr.segmentation == 0)
        assert cl.point_count >= 0.9 * min(total, 500) / cl.stride**2 or cl.point_count > 100


def test_voxel_downsampling_keeps_the_estimate():
    sc = SyntheticScene().add(Cylinder((2.5, 0.0, 0.0), 0.25, 0.8, cls="can"), "c")
    k = intrinsics_from_fov(320, 240, 70)
    fr = render_frame(sc, k, look_at_pose((0, 0, 0.45), (3, 0, 0.3)), depth_noise_m=0.003)
    cl = _cluster_of(fr, "can", True, ClusterConfig(voxel_m=0.03, max_points=5000))
    assert cl.eps_m >= 0.045
    fp = footprint_estimate(cl.points[:, :2], (0.0, 0.0))
    assert math.dist(fp.center, (2.5, 0.0)) < 0.05
    pts = np.random.default_rng(0).uniform(0, 1, (5000, 3))
    v = voxel_downsample(pts, 0.25)
    assert len(v) == 64  # 4×4×4 voxels all occupied
    assert np.all((v >= 0) & (v <= 1))


def test_no_valid_points_and_too_few_points_are_reported():
    k = intrinsics_from_fov(64, 48, 70)
    depth = np.full((48, 64), np.nan, np.float32)
    pose = look_at_pose((0, 0, 0.5), (3, 0, 0.5))
    with pytest.raises(ClusterDrop) as e:
        cluster_detection(depth, k, pose, (10, 10, 20, 20))
    assert e.value.reason == "no_valid_points"
    depth[12, 12] = 2.0
    depth[13, 13] = 2.0
    with pytest.raises(ClusterDrop) as e:
        cluster_detection(depth, k, pose, (10, 10, 20, 20))
    assert e.value.reason == "too_few_points"
    assert clip_box((-50, -50, -10, -10), 64, 48) is None
    assert clip_box((60.5, 40.2, 90, 90), 64, 48) == (60, 40, 64, 48)
    assert clip_box((math.nan, 0, 1, 1), 64, 48) is None
    assert clip_box((5, 5, 5, 9), 64, 48) is None


def test_dbscan_separates_blobs_and_marks_noise():
    rng = np.random.default_rng(2)
    a = rng.normal((0, 0, 0), 0.02, (100, 3))
    b = rng.normal((1, 0, 0), 0.02, (80, 3))
    lone = np.array([[5.0, 5.0, 5.0]])
    labels = dbscan(np.vstack([a, b, lone]), 0.1, 4)
    assert len(set(labels[:100])) == 1 and len(set(labels[100:180])) == 1
    assert labels[0] != labels[100] and labels[-1] == -1


def test_dbscan_backends_agree():
    if "open3d" not in available_backends():
        pytest.skip("open3d not installed")
    rng = np.random.default_rng(4)
    pts = np.vstack([rng.normal(c, 0.03, (200, 3)) for c in ((0, 0, 0), (1, 0, 0), (0, 1, 0))])
    a = dbscan(pts, 0.1, 5, "sklearn")
    b = dbscan(pts, 0.1, 5, "open3d")
    # same partition up to label names
    pairs = set(zip(a.tolist(), b.tolist(), strict=True))
    assert len(pairs) == len(set(a.tolist())) == len(set(b.tolist()))


def test_fits_on_exact_shapes():
    t = np.linspace(-1.4, 1.4, 60)
    xy = np.column_stack([2 + 0.3 * np.cos(t + math.pi), 1 + 0.3 * np.sin(t + math.pi)])
    cx, cy, r, rms = fit_circle(xy)
    assert (cx, cy, r) == pytest.approx((2, 1, 0.3), abs=1e-9) and rms < 1e-9
    # two faces of a 0.8 × 0.3 rectangle rotated by 0.4 rad: the edge fit recovers it, the
    # minimum-area rectangle (a triangle's) need not
    c, s = math.cos(0.4), math.sin(0.4)
    rot = np.array([[c, -s], [s, c]])
    u = np.linspace(-0.4, 0.4, 50)
    v = np.linspace(-0.15, 0.15, 30)
    local = np.vstack(
        [np.column_stack([u, np.full_like(u, -0.15)]), np.column_stack([np.full_like(v, -0.4), v])]
    )
    pts = local @ rot.T + (1.0, 2.0)
    rect = fit_rect(pts)
    assert rect.extents == pytest.approx((0.8, 0.3), abs=2e-3)
    assert rect.center == pytest.approx((1.0, 2.0), abs=2e-3)
    ma = min_area_rect(pts)
    assert ma.extents[0] * ma.extents[1] == pytest.approx(0.24, rel=1e-3)


def test_scipy_backend_gives_dbscan_clusters():
    rng = np.random.default_rng(9)
    pts = np.vstack(
        [rng.normal(c, 0.04, (150, 3)) for c in ((0, 0, 0), (0.6, 0, 0), (0, 0.7, 0.2))]
        + [rng.uniform(-1, 2, (30, 3))]
    )
    for eps, ms in ((0.05, 4), (0.08, 6), (0.2, 3)):
        a = dbscan(pts, eps, ms, "sklearn")
        b = dbscan(pts, eps, ms, "scipy")
        # identical noise, identical clusters of core points (border points may differ)
        from sklearn.cluster import DBSCAN

        core = np.zeros(len(pts), bool)
        core[DBSCAN(eps=eps, min_samples=ms).fit(pts).core_sample_indices_] = True
        assert np.array_equal(a == -1, b == -1)
        pairs = set(zip(a[core].tolist(), b[core].tolist(), strict=True))
        assert len(pairs) == len(set(a[core].tolist())) == len(set(b[core].tolist()))
    assert dbscan(np.zeros((0, 3)), 0.1, 3, "scipy").shape == (0,)


def test_open3d_backend_missing_is_a_dependency_error():
    if "open3d" in available_backends():
        pytest.skip("open3d is installed")
    from vrpc.errors import DependencyNotInstalled

    with pytest.raises(DependencyNotInstalled, match=r"vrpc\[open3d\]"):
        dbscan(np.zeros((5, 3)), 0.1, 2, "open3d")
    assert dbscan(np.zeros((5, 3)), 0.1, 2, "auto").tolist() == [0] * 5
