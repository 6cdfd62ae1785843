"""Messages ↔ vrpc values: images of every encoding, intrinsics, odometry, twists, stamps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrpc.robot import CameraIntrinsics, Pose2D, Twist
from vrpc.ros2 import CameraExtrinsics
from vrpc.ros2.convert import (
    MessageError,
    camera_info_msg,
    colour_array,
    depth_array,
    image_array,
    image_msg,
    intrinsics,
    matrix_quaternion,
    odometry_msg,
    odometry_pose,
    quaternion_matrix,
    stamp_s,
    to_stamp,
    twist_msg,
    twist_of,
    yaw_of,
)
from vrpc.sim import CameraMount, camera_pose


def test_images_round_trip_in_every_encoding() -> None:
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 256, (24, 32, 3), dtype=np.uint8)
    depth = rng.uniform(0.1, 9.0, (24, 32)).astype(np.float32)
    depth[3, 4] = np.nan
    seg = rng.integers(-1, 5, (24, 32)).astype(np.int32)
    m = image_msg(rgb, "rgb8", 1.25, "cam")
    assert (m.width, m.height, m.step, m.header.frame_id) == (32, 24, 96, "cam")
    assert np.array_equal(colour_array(m), rgb)
    bgr = image_msg(rgb[:, :, ::-1], "bgr8", 0.0, "cam")
    assert np.array_equal(colour_array(bgr), rgb)  # bgr8 is turned into RGB
    d = depth_array(image_msg(depth, "32FC1", 0.0, "cam"), range_m=8.0)
    ok = np.isfinite(depth) & (depth <= 8.0)
    assert np.array_equal(d[ok], depth[ok]) and np.isnan(d[~ok]).all()
    mm = np.where(np.isfinite(depth), depth * 1000, 0).astype(np.uint16)
    d16 = depth_array(image_msg(mm, "16UC1", 0.0, "cam"))
    assert np.allclose(d16[mm > 0], mm[mm > 0] / 1000.0) and np.isnan(d16[mm == 0]).all()
    assert np.array_equal(image_array(image_msg(seg, "32SC1", 0.0, "cam")), seg)


def test_padded_rows_and_bad_images_are_read_or_named() -> None:
    a = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
    m = image_msg(a, "rgb8", 0.0, "cam")
    padded = np.zeros((4, 20), np.uint8)
    padded[:, :15] = a.reshape(4, 15)
    m.step, m.data = 20, padded.tobytes()
    assert np.array_equal(colour_array(m), a)  # a driver's row padding is skipped
    m.encoding = "yuv422"
    with pytest.raises(MessageError, match="yuv422"):
        image_array(m)
    short = image_msg(a, "rgb8", 0.0, "cam")
    short.data = bytes(10)
    with pytest.raises(MessageError, match="10 bytes"):
        image_array(short)


def test_intrinsics_shift_the_pixel_centre_convention() -> None:
    k = CameraIntrinsics.from_fov(320, 240, 70.0, 8.0)
    msg = camera_info_msg(k, 2.0, "cam")
    assert msg.k[2] == pytest.approx(159.5) and msg.k[5] == pytest.approx(119.5)
    back = intrinsics(msg, range_m=8.0)
    assert back == k


def test_stamps_and_twists() -> None:
    for t in (0.0, 0.1, 46.900000000000006, 1.7e9 + 0.123456789):
        assert stamp_s(to_stamp(t)) == pytest.approx(t, abs=1e-9)
    assert twist_of(twist_msg(Twist(0.4, -0.1, 0.7))) == Twist(0.4, -0.1, 0.7)
    bad = twist_msg(Twist(0.4, 0.0, 0.0))
    bad.angular.z = math.nan
    assert twist_of(bad) == Twist(0.4, 0.0, 0.0)


def test_quaternions_and_odometry_poses() -> None:
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        r = quaternion_matrix(*q)
        assert np.allclose(r @ r.T, np.eye(3)) and np.linalg.det(r) == pytest.approx(1.0)
        assert np.allclose(quaternion_matrix(*matrix_quaternion(r)), r)
    pose = Pose2D(3.0, -2.0, 2.9)
    msg = odometry_msg(pose, 0.31, Twist(0.5, 0.1, -0.2), 7.5, "odom", "base_link")
    t, v = odometry_pose(msg)
    assert (t[0, 3], t[1, 3], t[2, 3]) == pytest.approx((3.0, -2.0, 0.31))
    assert yaw_of(t[:3, :3]) == pytest.approx(2.9)
    assert v == Twist(0.5, 0.1, -0.2) and stamp_s(msg.header.stamp) == pytest.approx(7.5)


def test_extrinsics_rebuild_the_simulated_camera_pose() -> None:
    # odom (base at floor + 0.30) ∘ base → camera = the kinematic base's camera pose
    pose = Pose2D(4.0, 1.5, -0.8)
    t, _ = odometry_pose(odometry_msg(pose, 0.2 + 0.30, Twist(), 0.0, "odom", "base_link"))
    cam = t @ CameraExtrinsics().matrix()
    assert np.allclose(cam, camera_pose(4.0, 1.5, 0.2, -0.8, CameraMount()), atol=1e-12)
