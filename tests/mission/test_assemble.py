"""run_mission: a robot, a detector, a prior map and a task are all a mission needs."""

import dataclasses
import math

from tests.execute.conftest import two_rooms
from vrpc.mission import mission_scenario, run_mission
from vrpc.perceive import SimDetector
from vrpc.sim import KinematicBase, KinematicConfig
from vrpc.world import PriorObject


def test_a_mission_from_a_map_a_formula_and_priors_on_any_body(tmp_path):
    # the world (truth) has the doctor in room B; the robot's prior map believes room A; the
    # robot starts facing room A (facing B it would see the doctor at once and go straight there)
    truth, _, _, _ = two_rooms("F doctor@(RoomA | RoomB)", objects=[
        {"id": "doc", "class": "doctor", "shape": "person", "position": [10.0, 3.0]}])
    truth = dataclasses.replace(truth, robot=dataclasses.replace(truth.robot,
                                                                 start=(6.0, 3.0, math.pi)))
    body = KinematicBase(truth, 0, config=KinematicConfig(channels=("depth", "segmentation")))
    mind = mission_scenario(truth.map, "F doctor@(RoomA | RoomB)",
                            [PriorObject("doc", "doctor", (2.0, 3.0))],
                            start=truth.robot.start, radius_m=0.3, camera=truth.robot.camera,
                            max_time_s=120.0, name="user_map")
    try:
        res = run_mission(mind, body, SimDetector(classes=["doctor"]), out_dir=tmp_path)
    finally:
        body.close()
    s = res.summary
    assert s["success"], s["reason"]
    assert s["scenario"] == "user_map" and s["min_person_distance_m"] is None  # no referee
    kinds = [e["kind"] for e in s["events"]]
    assert "gate" in kinds  # room A was found empty on the way
    assert res.plan is not None and res.plan.subtasks[0].locate == (2.0, 3.0)
    assert {"summary", "events", "trajectory", "nba_timeline", "log"} <= set(res.files)
