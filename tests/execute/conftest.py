"""A small world for the executive: two rooms off a corridor (no simulator)."""

import pytest

from vrpc.navigate import Navigator
from vrpc.plan import scenario_labeling, task_automaton
from vrpc.world import scenario_from_dict


def two_rooms(formula: str, objects=()):
    """Room A (x 0-5) and room B (x 7-12) off a corridor C (x 5-7), doorways 1.2 m wide."""
    doc = {
        "name": "two_rooms",
        "map": {
            "size": [12.0, 6.0],
            "walls": [[[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]],
                      [[5, 0], [5, 2.4]], [[5, 3.6], [5, 6]],
                      [[7, 0], [7, 2.4]], [[7, 3.6], [7, 6]]],
            "regions": {"RoomA": [[0, 0], [5, 0], [5, 6], [0, 6]],
                        "RoomB": [[7, 0], [12, 0], [12, 6], [7, 6]],
                        "Corridor": [[5, 0], [7, 0], [7, 6], [5, 6]]},
        },
        "objects": list(objects) or [{"id": "d", "class": "doctor", "shape": "person",
                                      "position": [2.0, 3.0]},
                                     {"id": "c", "class": "can", "shape": {"cylinder": [0.2, 0.5]},
                                      "position": [10.0, 1.0]}],
        "robot": {"model": "kinematic", "start": [6.0, 3.0, 0.0], "radius_m": 0.3},
        "task": {"formula": formula, "reach_m": 1.0},
    }
    scn = scenario_from_dict(doc)
    lab = scenario_labeling(scn)
    return scn, lab, task_automaton(scn.task.formula, lab), Navigator(scn.map, 0.3)


@pytest.fixture
def rooms():
    return two_rooms
