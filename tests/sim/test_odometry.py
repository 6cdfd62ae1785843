"""Odometry with drift: the error model's math, and the kinematic base reporting it (not truth)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tests.sim_scenes import room
from vrpc.robot import Pose2D, Twist
from vrpc.sim import KinematicBase, KinematicConfig, Odometry, OdometryConfig, camera_pose


def _walk(odo: Odometry, poses: list[Pose2D]) -> None:
    for a, b in itertools.pairwise(poses):
        odo.integrate(a, b)


def test_straight_line_drifts_by_the_fraction_of_the_distance() -> None:
    cfg = OdometryConfig(drift=0.01, yaw_scale=0.05, seed=4)
    start = Pose2D(1.0, 2.0, 0.7)
    odo = Odometry(start, cfg)
    c, s = math.cos(0.7), math.sin(0.7)
    line = [Pose2D(1.0 + c * d, 2.0 + s * d, 0.7) for d in np.linspace(0.0, 5.0, 501)]
    _walk(odo, line)
    err = math.dist(odo.pose.xy, line[-1].xy)
    assert err == pytest.approx(0.01 * 5.0, rel=1e-9)  # no turn: the yaw scale plays no part
    assert odo.pose.yaw == pytest.approx(0.7, abs=1e-12)
    assert odo.distance_m == pytest.approx(5.0)
    # the error direction is fixed in the body frame: twice the walk, twice the error
    odo2 = Odometry(start, cfg)
    _walk(odo2, line + [Pose2D(1.0 + c * d, 2.0 + s * d, 0.7) for d in np.linspace(5.0, 10.0, 501)])
    e1 = np.subtract(odo.pose.xy, line[-1].xy)
    e2 = np.subtract(odo2.pose.xy, (1.0 + 10 * c, 2.0 + 10 * s))
    assert e2 == pytest.approx(2 * e1, abs=1e-9)


def test_turning_in_place_scales_the_heading() -> None:
    cfg = OdometryConfig(drift=0.02, yaw_scale=0.01, seed=1)
    odo = Odometry(Pose2D(0.0, 0.0, 0.0), cfg)
    yaws = np.linspace(0.0, 3.0, 301)
    _walk(odo, [Pose2D(0.0, 0.0, float(y)) for y in yaws])
    assert abs(odo.pose.yaw - 3.0) == pytest.approx(0.01 * 3.0, rel=1e-9)
    assert odo.pose.xy == (0.0, 0.0)  # no translation, no position drift


def test_position_error_is_bounded_by_the_drift_times_the_distance() -> None:
    rng = np.random.default_rng(0)
    cfg = OdometryConfig(drift=0.01, yaw_scale=0.0, seed=9)
    p = Pose2D(0.0, 0.0, 0.0)
    odo = Odometry(p, cfg)
    for _ in range(3000):
        vx, wz = rng.uniform(0.0, 1.0), rng.uniform(-1.0, 1.0)
        yaw = p.yaw + wz * 0.01
        q = Pose2D(p.x + math.cos(p.yaw) * vx * 0.01, p.y + math.sin(p.yaw) * vx * 0.01, yaw)
        odo.integrate(p, q)
        p = q
        assert math.dist(odo.pose.xy, p.xy) <= 0.01 * odo.distance_m + 1e-9


def test_exact_odometry_is_the_truth_and_seeds_differ() -> None:
    odo = Odometry(Pose2D(0, 0, 0), OdometryConfig.exact())
    path = [Pose2D(0.01 * k, 0.002 * k * k / 100, 0.003 * k) for k in range(300)]
    _walk(odo, path)
    assert odo.pose.xy == pytest.approx(path[-1].xy, abs=1e-9)
    a, b = (Odometry(Pose2D(0, 0, 0), OdometryConfig(0.01, 0.01, seed=s)) for s in (0, 1))
    _walk(a, path)
    _walk(b, path)
    assert a.pose.xy != pytest.approx(b.pose.xy, abs=1e-4)


def test_the_kinematic_base_reports_odometry_and_its_camera_pose() -> None:
    scn = room(start=(2.0, 3.0, 0.0))
    cfg = KinematicConfig(channels=("depth",), odometry=OdometryConfig(0.02, 0.0, seed=3))
    with KinematicBase(scn, config=cfg) as rb:
        rb.act(Twist(0.6, 0.0, 0.0), "trot")
        rb.step(5.0)
        f = rb.sense()
        truth = rb.pose
        moved = rb.odometry.distance_m
        assert moved > 2.0
        assert math.dist(f.pose.xy, truth.xy) == pytest.approx(0.02 * moved, rel=1e-6)
        assert f.camera_pose is not None
        floor = scn.map.height_at(truth.x, truth.y)
        expect = camera_pose(f.pose.x, f.pose.y, floor, f.pose.yaw, cfg.mount)
        assert np.allclose(f.camera_pose, expect)  # the mind's camera pose is its own estimate
        rb.set_pose(4.0, 3.0, 0.5)
        assert rb.sense().pose == Pose2D(4.0, 3.0, 0.5)  # told where it is: drift starts afresh
