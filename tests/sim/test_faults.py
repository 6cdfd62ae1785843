"""The bodies' sensor faults: seeded streams, the rates asked for, a consistent camera pose."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrpc.mission.simulate import fault_config, sim_noise
from vrpc.perceive.denoise import depth_noise_estimate
from vrpc.robot import Pose2D
from vrpc.sim import KinematicBase, KinematicConfig
from vrpc.sim.camera import CameraMount, camera_pose
from vrpc.sim.faults import FaultConfig, SensorFaults, moved_camera
from vrpc.world import load_scenario
from vrpc.world.faults import Faults


@pytest.mark.parametrize(("true", "reported"), [
    (Pose2D(2.0, 3.0, 0.3), Pose2D(2.05, 2.9, 0.35)),
    (Pose2D(-1.0, 0.5, 3.1), Pose2D(-1.2, 0.4, -3.1)),
])
def test_the_reported_camera_is_where_the_reported_pose_puts_it(true, reported):
    mount = CameraMount(x=0.22, y=0.03, z=0.33, pitch_deg=10.0)
    cam = camera_pose(true.x, true.y, 0.1, true.yaw, mount)
    want = camera_pose(reported.x, reported.y, 0.1, reported.yaw, mount)
    assert np.allclose(moved_camera(cam, true, reported), want, atol=1e-12)
    assert moved_camera(cam, true, true) is cam and moved_camera(None, true, reported) is None


def test_fault_streams_are_seeded_and_have_the_asked_rates():
    cfg = FaultConfig(drop_probability=0.3, pose_noise_m=0.02, yaw_noise_rad=0.01,
                      depth_noise_rel=0.04, seed=5)
    a, b = SensorFaults(cfg), SensorFaults(cfg)
    drops = [a.drop() for _ in range(4000)]
    assert drops == [b.drop() for _ in range(4000)]
    assert np.mean(drops) == pytest.approx(0.3, abs=0.03)
    poses = [a.pose(Pose2D(1.0, 2.0, 0.0)) for _ in range(2000)]
    assert np.std([p.x for p in poses]) == pytest.approx(0.02, rel=0.1)
    assert np.std([p.yaw for p in poses]) == pytest.approx(0.01, rel=0.1)
    depth = np.full((120, 160), 3.0, np.float32)
    noisy = a.depth(depth)
    assert noisy is not None and (noisy / depth - 1).std() == pytest.approx(0.04, rel=0.05)
    quiet = SensorFaults(FaultConfig())
    assert not quiet.drop() and quiet.depth(depth) is depth
    assert quiet.pose(Pose2D(1, 2, 3)) == Pose2D(1, 2, 3)


def test_faults_reach_the_detector_noise_and_the_body_config():
    f = Faults(miss=0.3, fp=1.0, confuse=0.05, jitter=2.0, depth=0.05, drop=0.2, pose=0.01,
               yaw=0.02)
    noise = sim_noise(f)
    assert (noise.miss_rate, noise.false_positives_per_frame, noise.class_confusion,
            noise.box_jitter_px) == (0.3, 1.0, 0.05, 2.0)
    body = fault_config(f, seed=4)
    assert (body.drop_probability, body.depth_noise_rel, body.pose_noise_m,
            body.yaw_noise_rad) == (0.2, 0.05, 0.01, 0.02)
    assert body.seed != 4  # the body's stream is not the detector's


def test_the_kinematic_base_reports_noisy_depth_and_pose_with_a_matching_camera():
    scn = load_scenario("office")
    cfg = KinematicConfig(channels=("depth",), faults=fault_config(
        Faults(depth=0.03, pose=0.05, yaw=0.02), seed=0))
    with KinematicBase(scn, 0, config=cfg) as body:
        fr = body.sense()
        truth = body.pose
        assert fr.depth is not None and fr.camera_pose is not None
        est = depth_noise_estimate(fr.depth)
        assert est == pytest.approx(0.03, rel=0.15)
        assert fr.pose != truth and math.dist(fr.pose.xy, truth.xy) < 0.3
        floor = scn.map.height_at(truth.x, truth.y)
        want = camera_pose(fr.pose.x, fr.pose.y, floor, fr.pose.yaw, cfg.mount)
        assert np.allclose(fr.camera_pose, want, atol=1e-9)
