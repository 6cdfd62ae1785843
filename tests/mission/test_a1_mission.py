"""The legged A1 in scenario worlds: the body, its camera, gait switching, pushes, footholds."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vrpc.control.locomotion_types import LocomotionConfig
from vrpc.errors import ControlError
from vrpc.navigate import Navigator
from vrpc.perceive.elevation import ElevationMap
from vrpc.robot import Robot, Twist
from vrpc.sim.a1 import A1Robot
from vrpc.sim.kinematic import KinematicBase
from vrpc.world import load_scenario, scenario_from_dict


@pytest.fixture(scope="module")
def hospital():
    return load_scenario("hospital").with_robot("a1")


def test_a1_follows_a_goal_in_the_hospital_with_camera_frames(hospital):
    robot = A1Robot(hospital, 0)
    try:
        assert isinstance(robot, Robot)
        nav = Navigator(hospital.map, hospital.robot.radius_m)
        goal = (6.0, 8.0)
        frames = heights = 0
        seg_classes = set()
        t = robot.time_s
        while t < 10.0:
            f = robot.sense()
            t = f.t
            if f.depth is not None:
                frames += 1
                assert f.depth.shape == (240, 320) and f.segmentation is not None
                assert f.camera_pose is not None
                # the head camera rides on the trunk, about 0.3 m over the floor, looking ahead
                assert 0.2 < f.camera_pose[2, 3] < 0.45
                assert f.camera_pose[:3, 2] @ (math.cos(f.pose.yaw), math.sin(f.pose.yaw), 0) > 0.9
                seg_classes |= {f.segmentation_classes[i] for i in np.unique(f.segmentation)
                                if i >= 0} if f.segmentation_classes else set()
                heights += 1
            assert not f.fallen
            st = nav.command(f.pose, goal, t, 1.0)
            robot.act(st.twist, "trot")
            robot.step(0.1)
        # 10 Hz camera on the simulation clock
        assert 95 <= frames <= 101
        assert robot.elevation.depth_updates == frames
        grid, _ = robot.elevation.grid()  # the flat hospital floor measured flat, walls left out
        assert np.isfinite(grid).sum() > 2000 and np.nanmax(np.abs(grid)) < 0.02
        truth = robot.pose
        assert math.dist(truth.xy, goal) < 0.4
        now = robot.sense().pose  # the frame carries the body's estimate, not the truth
        assert 0.0 < math.dist(now.xy, truth.xy) < 0.1 and abs(now.yaw - truth.yaw) < 0.05
        assert robot.falls == 0 and robot.collisions == 0
        assert robot.timing_s["render"] > 0 and robot.timing_s["mpc"] > 0
    finally:
        robot.close()


def test_gait_switches_on_the_move_and_commands_are_clamped(hospital):
    robot = A1Robot(hospital, 0, render=False)
    speeds = []
    for k in range(60):
        gait = "trot" if k < 25 else "walk"
        robot.act(Twist(0.6, 0.0, 0.0), gait)  # beyond the walk's 0.3 m/s: clamped, no warning
        robot.step(0.1)
        f = robot.sense()
        speeds.append((f.t, f.velocity.vx, f.gait))
    switches = [e for e in robot.sim.events if e.kind == "gait_switch"]
    assert switches, "the scheduler never switched"
    t_sw = switches[0].t - robot.t0_s
    assert 2.4 < t_sw < 3.5
    # on the move: the body never stops during the switch
    near = [v for t, v, _ in speeds if t_sw - 0.5 < t < t_sw + 1.0]
    assert min(near) > 0.1
    assert speeds[-1][2] == "walk"
    late = np.mean([v for t, v, _ in speeds if t > 5.0])
    assert 0.2 < late < 0.38
    assert robot.falls == 0
    # a side-step beyond the walk's lateral limit keeps its direction (scaled, not cut per axis)
    robot.act(Twist(0.3, 0.45, 2.0), "walk")
    vx, vy, wz = robot.sim.controller.command
    assert vy == pytest.approx(0.15) and vx == pytest.approx(0.1) and wz == pytest.approx(0.5)
    with pytest.raises(ControlError):
        robot.act(Twist(math.nan, 0.0, 0.0), "trot")
    with pytest.raises(ControlError):
        robot.act(Twist(), "gallop")  # type: ignore[arg-type]


def test_push_on_the_trunk_while_trotting_is_recovered(hospital):
    robot = A1Robot(hospital, 0, render=False)
    robot.act(Twist(0.5, 0.0, 0.0), "trot")
    robot.step(2.0)
    y0 = robot.pose.y
    robot.push((0.0, 90.0, 0.0), 0.1)  # 9 N·s sideways (120 N for 0.1 s topples it)
    f = robot.sense()
    assert f.velocity.vy > 0.4 and robot.pose.y - y0 > 0.01  # it was really shoved
    robot.step(3.0)
    assert robot.falls == 0 and not robot.sense().fallen
    st = robot.sim.state()
    assert np.abs(st.rpy()[:2]).max() < 0.2
    assert robot.sense().velocity.vx > 0.3  # trotting on


def test_depth_grid_measures_stairs_the_map_does_not_know():
    scn = load_scenario("hospital_large")
    stairs = scn.map.terrain[0]
    blind = ElevationMap(dataclasses.replace(scn.map, terrain=()))
    base = KinematicBase(scn, 0)
    try:
        for x in (17.9, 18.4):
            base.set_pose(x, 12.0, 0.0)
            base.step(0.1)
            f = base.sense()
            assert f.depth is not None and f.camera_pose is not None
            assert blind.update(f.depth, f.intrinsics, f.camera_pose, f.pose.xy) > 100
    finally:
        base.close()
    heights = stairs.tread_heights()
    for i in range(3):
        x = 19.0 + (i + 0.5) * stairs.run
        for y in (11.7, 12.0, 12.3):
            assert blind(x, y) == pytest.approx(heights[i], abs=0.02)
    # the flat floor before the stairs stays exactly flat; unseen ground is floor
    assert blind(18.6, 12.0) == 0.0 and blind(5.0, 5.0) == 0.0
    # higher treads than a step above the robot's ground are not taken from this far
    assert blind(19.0 + 3.5 * stairs.run, 12.0) == 0.0
    # where the map has terrain, the map answers
    known = ElevationMap(scn.map)
    assert known(19.0 + 3.5 * stairs.run, 12.0) == pytest.approx(heights[3])
    assert known.prior_silent(5.0, 5.0) and not known.prior_silent(20.0, 12.0)


def _corridor(person: bool) -> object:
    objects = [{"id": "can_1", "class": "can", "shape": {"cylinder": [0.2, 0.6]},
                "position": [9.0, 2.0], "prior": {"position": [9.0, 2.0]}}]
    if person:
        # steps into the robot's way from the side and stands in the corridor for 6 s
        objects.append({"id": "visitor_1", "class": "visitor", "shape": "person",
                        "motion": {"type": "script",
                                   "keyframes": [[0.0, 5.0, 3.6], [2.0, 5.0, 3.6], [3.5, 5.0, 2.0],
                                                 [9.5, 5.0, 2.0], [11.0, 5.0, 3.6]]}})
    doc = {
        "name": "corridor",
        "map": {"size": [11.0, 4.0],
                "walls": [[[0, 0], [11, 0], [11, 4], [0, 4], [0, 0]]],
                "regions": {"Hall": [[0, 0], [11, 0], [11, 4], [0, 4]]}},
        "objects": objects,
        "robot": {"model": "a1", "start": [1.0, 2.0, 0.0], "radius_m": 0.3,
                  "camera": {"width": 160, "height": 120, "fov_deg": 70, "hz": 10,
                             "range_m": 8.0}},
        "task": {"formula": "F can", "reach_m": 1.0},
        "limits": {"max_time_s": 40},
    }
    return scenario_from_dict(doc)


@pytest.mark.slow
def test_person_stepping_into_the_path_is_kept_clear_of():
    from vrpc.mission import run_scenario

    res = run_scenario(_corridor(True), seed=0, robot="a1")
    s = res.summary
    assert s["success"], s["reason"]
    assert s["falls"] == 0 and s["collisions"] == 0
    assert s["min_person_distance_m"] >= 0.5


def _stairs_head_on() -> object:
    """A 12 m × 4 m corridor with stairs across it (x 6–8 m) and a can beyond. A visitor stands
    in the corridor past the stairs; the A1 (walk gait: stairs ahead) climbs over and waits in
    front of it, and at 30 s the visitor walks off straight at the robot (0.7 m/s)."""
    doc = {
        "name": "stairs_head_on",
        "map": {"size": [12.0, 4.0],
                "walls": [[[0, 0], [12, 0], [12, 4], [0, 4], [0, 0]]],
                "regions": {"Hall": [[0, 0], [12, 0], [12, 4], [0, 4]]},
                "terrain": [{"type": "stairs", "polygon": [[6, 0.1], [8, 0.1], [8, 3.9], [6, 3.9]],
                             "steps": 4, "rise": 0.08, "direction": [1, 0],
                             "profile": "up_down"}]},
        "objects": [
            {"id": "can_1", "class": "can", "shape": {"cylinder": [0.2, 0.6]},
             "position": [10.5, 2.0], "prior": {"position": [10.5, 2.0]}},
            {"id": "visitor_1", "class": "visitor", "shape": "person",
             "motion": {"type": "script",
                        "keyframes": [[0.0, 9.5, 2.1], [30.0, 9.5, 2.1], [42.1, 1.0, 2.0]]}}],
        "robot": {"model": "a1", "start": [4.6, 2.0, 0.0], "radius_m": 0.3,
                  "camera": {"width": 160, "height": 120, "fov_deg": 70, "hz": 10,
                             "range_m": 8.0}},
        "task": {"formula": "F can", "reach_m": 1.0},
        "limits": {"max_time_s": 45},
    }
    return scenario_from_dict(doc)


def test_walker_setting_off_head_on_at_the_a1_is_kept_clear_of():
    # before (a new walker's velocity after 0.7 s; a side-step re-chosen every tick, without
    # backing away) this came to 0.37 m and a bump
    from vrpc.mission import run_scenario

    res = run_scenario(_stairs_head_on(), seed=0, robot="a1")
    s = res.summary
    assert s["success"], s["reason"]
    assert s["falls"] == 0 and s["collisions"] == 0
    assert s["min_person_distance_m"] >= 0.5
    switches = [e for e in s["events"] if e["kind"] == "gait_switch"]
    assert switches and switches[0]["detail"]["gait"] == "walk"


def test_locomotion_config_reaches_the_controller(hospital):
    from vrpc.sim.a1 import A1RobotConfig

    cfg = A1RobotConfig(locomotion=LocomotionConfig(accel_limit=0.5), depth_footholds=False)
    robot = A1Robot(hospital, 0, render=False, config=cfg)
    assert robot.sim.controller.config.accel_limit == 0.5
    assert robot.sense().depth is None  # no renderer, no images
    assert not robot.elevation.use_depth


def test_a1_walks_over_the_hospital_stairs_slowed_on_the_steps():
    # the gait policy (not the body) slows the robot where the ground under its feet is uneven
    from vrpc.control.policy import GaitPolicy

    scn = load_scenario("hospital_large")
    scn = dataclasses.replace(
        scn, objects=(),
        robot=dataclasses.replace(scn.robot, model="a1", start=(17.8, 12.0, 0.0)))
    robot = A1Robot(scn, 0, render=False)
    nav = Navigator(scn.map, scn.robot.radius_m)
    policy = GaitPolicy(scn.map)
    top = 0.0
    on_steps_cmd = []
    while robot.time_s < 24.0 and robot.pose.x < 22.4:
        f = robot.sense()
        limits, _ = policy.limits("walk", f.pose)
        tw = nav.command(f.pose, (23.5, 12.0), f.t, limits.vx_max).twist
        robot.act(limits.fit(tw), "walk")
        if 19.2 < robot.pose.x < 21.8:
            on_steps_cmd.append(robot.sim.controller.command[0])
        robot.step(0.1)
        top = max(top, f.base_height_m)
    assert robot.falls == 0
    assert robot.pose.x > 22.2  # up six steps, over the landing and down again
    assert top > 0.48 + 0.2  # the trunk rode over the top tread (0.48 m)
    assert on_steps_cmd and max(on_steps_cmd) <= policy.config.steps_speed_mps + 1e-9
    assert on_steps_cmd and max(on_steps_cmd) <= 0.22 + 1e-9
