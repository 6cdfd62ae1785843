"""The kinematic base: twist tracking, limits, stairs, contacts, camera rate, faults, seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.sim_scenes import room
from vrpc.control.gait import TROT, WALK
from vrpc.errors import ControlError
from vrpc.robot import Robot, Twist
from vrpc.sim import TROT_ACCEL, WALK_ACCEL, FaultConfig, KinematicBase, KinematicConfig


def test_is_a_robot_and_tracks_a_twist() -> None:
    scn = room(start=(2.0, 3.0, 0.0))
    with KinematicBase(scn, render=False) as rb:
        assert isinstance(rb, Robot)
        rb.act(Twist(0.5, 0.0, 0.4), "trot")
        rb.step(1.0)  # accelerate (0.5 m/s at 1.5 m/s², 0.4 rad/s at 3 rad/s²)
        v = rb.sense().velocity
        assert (v.vx, v.vy, v.wz) == pytest.approx((0.5, 0.0, 0.4), abs=1e-9)
        p0 = rb.pose
        rb.step(2.0)
        p1 = rb.pose
        # Exact arc of radius vx / wz over 2 s.
        yaw = p0.yaw + 0.4 * 2.0
        rad = 0.5 / 0.4
        ex = p0.x + rad * (math.sin(yaw) - math.sin(p0.yaw))
        ey = p0.y - rad * (math.cos(yaw) - math.cos(p0.yaw))
        assert (p1.x, p1.y) == pytest.approx((ex, ey), abs=1e-3)
        assert p1.yaw == pytest.approx(yaw, abs=1e-9)
        assert rb.time_s == pytest.approx(3.0)


@pytest.mark.parametrize(("gait", "lim", "acc"), [("trot", TROT.limits, TROT_ACCEL),
                                                  ("walk", WALK.limits, WALK_ACCEL)])
def test_speed_and_acceleration_limits(gait: str, lim, acc) -> None:
    # the gait's own velocity limits (the table the A1 and the policy use too)
    scn = room(start=(1.0, 3.0, 0.0))
    with KinematicBase(scn, render=False) as rb:
        rb.act(Twist(5.0, -5.0, 9.0), gait)  # type: ignore[arg-type]
        speeds = []
        for _ in range(30):
            rb.step(0.05)
            speeds.append(rb.velocity.as_tuple())
        s = np.array(speeds)
        assert s[:, 0].max() == pytest.approx(lim.vx_max)
        assert s[:, 1].min() == pytest.approx(-lim.vy_max)
        assert s[:, 2].max() == pytest.approx(lim.wz_max)
        dv = np.diff(np.vstack([[0.0, 0.0, 0.0], s]), axis=0)
        assert np.all(np.abs(dv[:, 0]) <= acc.ax_max * 0.05 + 1e-9)
        assert np.all(np.abs(dv[:, 2]) <= acc.alpha_max * 0.05 + 1e-9)
    assert WALK.limits.vx_max < TROT.limits.vx_max


def test_unknown_gait_and_bad_twist_are_control_errors() -> None:
    with KinematicBase(room(), render=False) as rb:
        with pytest.raises(ControlError, match="gait"):
            rb.act(Twist(), "gallop")  # type: ignore[arg-type]
        with pytest.raises(ControlError):
            rb.act(Twist(math.nan, 0, 0), "walk")


def test_climbs_and_descends_the_stairs_profile() -> None:
    scn = room(start=(3.0, 2.0, 0.0), stairs=True)
    stairs = scn.map.terrain[0]
    with KinematicBase(scn, render=False) as rb:
        rb.act(Twist(0.4, 0.0, 0.0), "walk")
        heights, xs = [], []
        while rb.pose.x < 9.0 and rb.time_s < 30.0:
            rb.step(0.1)
            f = rb.sense()
            xs.append(rb.pose.x)  # the height follows the terrain under the true centre
            heights.append(f.base_height_m - rb.config.standing_height_m)
            assert heights[-1] == pytest.approx(stairs.height_at(rb.pose.x, rb.pose.y), abs=1e-12)
        h = np.array(heights)
        assert h.max() == pytest.approx(3 * 0.1)
        assert h[0] == 0.0 and h[-1] == 0.0
        up = h[: int(np.argmax(h))]
        assert np.all(np.diff(up) >= 0)  # monotone up, then the landing, then down
        assert len(set(np.round(h, 6))) == 4  # floor and three step heights
        assert rb.collisions == 0
        # The rendered body stands on the tread.
        rb.world.forward()
        body = rb.world.data.xpos[rb.world.model.body("vrpc_robot").id]
        assert body[2] == pytest.approx(scn.map.height_at(rb.pose.x, rb.pose.y))


def test_stops_at_a_wall_with_the_contact_counted() -> None:
    scn = room(start=(7.0, 3.0, 0.0))
    with KinematicBase(scn, render=False) as rb:
        rb.act(Twist(1.0, 0.0, 0.0), "trot")
        bumps = []
        for _ in range(40):
            rb.step(0.1)
            bumps.append(rb.sense().bumped)
        face = 10.0 - 0.1  # inner face of the east wall
        assert rb.pose.x <= face - 0.3 + 1e-9
        assert rb.pose.x == pytest.approx(face - 0.3, abs=0.01)
        assert rb.velocity.vx == pytest.approx(0.0, abs=0.02)
        assert rb.collisions == 1 and rb.contacts[0].what == "obstacle"
        assert bumps[-1] and not bumps[0]
        rb.act(Twist(-0.3, 0.0, 0.0), "trot")  # back off: contact ends, no new one
        rb.step(1.0)
        rb.sense()
        assert not rb.sense().bumped and rb.collisions == 1
        rb.act(Twist(1.0, 0.0, 0.0), "trot")
        rb.step(2.0)
        assert rb.collisions == 2  # a second onset


def test_never_moves_through_a_person_or_furniture() -> None:
    scn = room([{"id": "doctor_1", "class": "doctor", "shape": "person", "position": [6.0, 3.0]}],
               start=(2.0, 3.0, 0.0), furniture=[{"box": [4.0, 1.0, 1.0, 0.6], "height": 0.7}])
    with KinematicBase(scn, render=False) as rb:
        rb.act(Twist(1.0, 0.0, 0.0), "trot")
        rb.step(8.0)
        gap = 6.0 - rb.pose.x - 0.22 - 0.3
        assert -1e-9 <= gap < 0.01
        assert rb.collisions == 1 and rb.contacts[0].what == "doctor_1"
        rb.set_pose(4.0, 2.2, -math.pi / 2)  # facing the desk (y in [0.7, 1.3])
        rb.step(3.0)
        assert rb.pose.y == pytest.approx(1.3 + 0.3, abs=0.01) and rb.pose.y >= 1.6 - 1e-9
        assert rb.collisions == 2 and rb.contacts[1].what == "obstacle"


def test_a_walking_person_into_the_robot_is_a_contact() -> None:
    # a walker that does not give way (see tests/sim/test_people.py for one that does)
    scn = room([{"id": "walker", "class": "nurse", "shape": "person",
                 "motion": {"type": "patrol", "waypoints": [[8, 3], [1, 3]], "speed": 1.0,
                            "yields": False}}],
               start=(4.0, 3.0, 0.0))
    with KinematicBase(scn, render=False) as rb:
        rb.step(6.0)
        assert rb.collisions == 1 and rb.contacts[0].what == "walker"
        # The robot stands still, so it did not move into the person.
        assert rb.pose.xy == (4.0, 3.0)
        pos = rb.truth_positions()["walker"]
        assert pos == rb.world.objects[0].position_at(6.0)


def test_camera_rate_images_only_at_ticks() -> None:
    cam = {"width": 32, "height": 24, "fov_deg": 60, "hz": 10, "range_m": 8.0}
    with KinematicBase(room(camera=cam)) as rb:
        rb.act(Twist(0.2, 0.0, 0.0), "walk")
        got = []
        for _ in range(10):
            f = rb.sense()
            got.append(f.depth is not None)
            if f.depth is not None:
                assert f.rgb is not None and f.segmentation is not None
                assert f.camera_pose is not None and f.segmentation_classes is not None
                assert f.rgb.shape == (24, 32, 3) and f.depth.dtype == np.float32
                assert f.segmentation.dtype == np.int32
            else:
                assert f.camera_pose is None and f.rgb is None and not f.dropped
            rb.step(0.05)
        assert got == [True, False] * 5


def test_configured_channels_and_dropped_frames() -> None:
    cam = {"width": 32, "height": 24, "fov_deg": 60, "hz": 20, "range_m": 8.0}
    cfg = KinematicConfig(channels=("depth", "segmentation"),
                          faults=FaultConfig(drop_probability=0.5, seed=7))

    def run() -> list[bool]:
        with KinematicBase(room(camera=cam), config=cfg) as rb:
            out = []
            for _ in range(40):
                f = rb.sense()
                out.append(f.dropped)
                if not f.dropped:
                    assert f.rgb is None and f.depth is not None and f.segmentation is not None
                else:
                    assert f.depth is None and f.camera_pose is None
                rb.step(0.05)
            return out

    a, b = run(), run()
    assert a == b and 5 < sum(a) < 35


def test_same_seed_same_frames() -> None:
    scn = room([{"id": "doc", "class": "doctor", "shape": "person",
                 "position": {"one_of": [[6.0, 2.0], [6.0, 4.0], [8.0, 3.0]]}},
                {"id": "walker", "class": "nurse", "shape": "person",
                 "motion": {"type": "patrol", "waypoints": [[8, 1], [8, 5]], "speed": 0.8}}],
               camera={"width": 48, "height": 36, "fov_deg": 60, "hz": 10, "range_m": 8.0})

    def frames(seed: int) -> list[np.ndarray]:
        out = []
        with KinematicBase(scn, seed) as rb:
            rb.act(Twist(0.3, 0.0, 0.2), "trot")
            for _ in range(4):
                f = rb.sense()
                out += [f.rgb, f.depth, f.segmentation]
                rb.step(0.1)
        return out

    a, b = frames(5), frames(5)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    positions = {scn.episode(s).objects[0].start for s in range(12)}
    assert len(positions) > 1  # the seed really decides something


def test_pose_noise_is_seeded_and_truth_stays_exact() -> None:
    cfg = KinematicConfig(faults=FaultConfig(pose_noise_m=0.05, yaw_noise_rad=0.01, seed=3))

    def poses() -> list[tuple[float, float, float]]:
        with KinematicBase(room(), config=cfg, render=False) as rb:
            out = []
            for _ in range(50):
                f = rb.sense()
                out.append((f.pose.x - rb.pose.x, f.pose.y - rb.pose.y, f.pose.yaw - rb.pose.yaw))
                rb.step(0.1)
            return out

    a = np.array(poses())
    np.testing.assert_array_equal(a, np.array(poses()))
    assert 0.02 < a[:, 0].std() < 0.1 and 0.004 < a[:, 2].std() < 0.02


def test_min_person_distance_is_tracked() -> None:
    scn = room([{"id": "walker", "class": "nurse", "shape": "person",
                 "motion": {"type": "patrol", "waypoints": [[8, 1.0], [8, 5.0]], "speed": 1.0}}],
               start=(6.5, 3.0, 0.0))
    with KinematicBase(scn, render=False) as rb:
        assert rb.min_person_distance_m == math.inf
        rb.step(8.0)
        assert rb.min_person_distance_m == pytest.approx(1.5, abs=0.011)


@pytest.mark.parametrize(("y", "touches"), [(3.6, False), (3.5, True)])
def test_a_box_is_touched_at_its_rectangle_not_its_circumscribed_disc(y: float,
                                                                     touches: bool) -> None:
    # a cart 0.8 m x 0.5 m at (5, 3): the robot (radius 0.3) drives along its long side,
    # 0.35 m (clear) or 0.25 m (touching) from it; both inside the disc of its half-diagonal
    box = {"id": "cart", "class": "cart", "shape": {"box": [0.8, 0.5, 1.0]},
           "position": [5.0, 3.0]}
    scn = room([box], start=(3.5, y, 0.0))
    with KinematicBase(scn, render=False) as rb:
        rb.act(Twist(0.5, 0.0, 0.0), "trot")
        rb.step(6.0)
        assert (rb.collisions > 0) is touches
        assert (rb.pose.x > 6.0) is not touches
