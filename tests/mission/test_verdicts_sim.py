"""Runs end with a verdict, not a timeout: closed-loop missions on a small world built here.

A hall (x < 6 m) and a room (x > 6 m) joined by one doorway 1.2 m wide; the task is a can in
the room. A crate in the doorway, a person who never leaves it, a can that does not exist:
each run ends with ``failure`` well before the time limit, and the events say what the robot
waited for. The task ``true`` succeeds at once.
"""

import pytest

from vrpc.mission import run_scenario
from vrpc.world import scenario_from_dict

LIMIT_S = 400.0


def hall_and_room(objects, formula="F can@Room"):
    doc = {
        "name": "hall_and_room",
        "map": {"size": [10.0, 6.0],
                "walls": [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]],
                          [[6, 0], [6, 2.4]], [[6, 3.6], [6, 6]]],
                "regions": {"Hall": [[0, 0], [6, 0], [6, 6], [0, 6]],
                            "Room": [[6, 0], [10, 0], [10, 6], [6, 6]]}},
        "objects": objects,
        "robot": {"model": "kinematic", "start": [1.5, 3.0, 0.0], "radius_m": 0.3,
                  "camera": {"width": 120, "height": 90, "fov_deg": 70, "hz": 5,
                             "range_m": 8.0}},
        "task": {"formula": formula, "reach_m": 1.0, "cycles": 0},
        "limits": {"max_time_s": LIMIT_S},
    }
    return scenario_from_dict(doc)


CAN = {"id": "can_1", "class": "can", "shape": {"cylinder": [0.25, 0.8]},
       "position": [8.5, 3.0], "prior": {"position": [8.5, 3.0]}}


def kinds(s, kind):
    return [e for e in s["events"] if e["kind"] == kind]


def test_a_door_that_stays_blocked_ends_unreachable():
    crate = {"id": "crate_1", "class": "crate", "shape": {"box": [0.5, 1.1, 0.9]},
             "position": [6.0, 3.0]}
    s = run_scenario(hall_and_room([CAN, crate]), seed=0).summary
    assert not s["success"] and s["failure"]["kind"] == "unreachable", s["failure"]
    assert s["failure"]["subtask"] == "can@Room"
    assert s["sim_time_s"] < LIMIT_S / 2
    assert s["collisions"] == 0


def test_a_person_who_never_leaves_the_doorway_ends_stuck_and_says_so():
    person = {"id": "visitor_1", "class": "visitor", "shape": "person",
              "position": [6.0, 3.0]}
    s = run_scenario(hall_and_room([CAN, person]), seed=0).summary
    assert not s["success"] and s["failure"]["kind"] == "stuck", s["failure"]
    assert s["failure"]["subtask"] == "can@Room"
    waits = kinds(s, "wait")
    assert waits and waits[0]["detail"]["for"] == ["can@Room"]
    assert waits[0]["detail"]["blocked_by_people_at"]  # whom it waited for
    assert len(kinds(s, "stuck")) == 3 and s["sim_time_s"] < LIMIT_S / 2
    assert s["min_person_distance_m"] >= 0.5


def test_a_target_that_does_not_exist_ends_not_found():
    ghost = dict(CAN, present=0.0)
    s = run_scenario(hall_and_room([ghost]), seed=0).summary
    assert not s["success"] and s["failure"]["kind"] == "not_found", s["failure"]
    assert s["failure"]["subtask"] == "can@Room"
    assert kinds(s, "gate")  # the believed place was seen empty first
    assert s["sim_time_s"] < LIMIT_S / 2


def test_the_task_true_succeeds_at_once():
    s = run_scenario(hall_and_room([CAN], formula="true"), seed=0).summary
    assert s["success"] and s["sim_time_s"] == pytest.approx(0.0, abs=0.11)
    assert s["failure"] is None and s["accepted"]["prefix"][0]["state"] is not None
