"""Approach points inside the reach disc, where its usual slack leaves no free point.

A target whose footprint on the map is 1 m wide (a box of furniture here): its side is 0.5 m
from its centre, so the robot's centre (radius 0.3 m, hard margin 0.02 m) can be no closer than
0.82 m, while the preferred approach points lie 0.2 m inside the reach disc (0.8 m for reach
1 m).
"""

import math

from vrpc.navigate import Navigator
from vrpc.navigate.types import APPROACH_MIN_SLACK_M, APPROACH_SLACK_M, approach_tolerance
from vrpc.world import scenario_from_dict


def room_with_box(bed_w: float):
    doc = {"name": "box", "map": {"size": [8.0, 6.0],
                                  "walls": [[[0, 0], [8, 0], [8, 6], [0, 6], [0, 0]]],
                                  "furniture": [{"box": [5.0, 3.0, bed_w, 2.0], "height": 0.6}]},
           "robot": {"model": "kinematic", "start": [1.0, 1.0, 0.0], "radius_m": 0.3},
           "task": {"formula": "F true"}}
    return scenario_from_dict(doc)


def test_a_box_1_m_wide_leaves_a_point_near_the_rim_and_a_tighter_stop():
    nav = Navigator(room_with_box(1.0).map, 0.3)
    pt = nav.approach_point((5.0, 3.0), 1.0, (1.0, 1.0))
    assert pt is not None and nav.is_free(*pt)
    d = math.dist(pt, (5.0, 3.0))
    assert 1.0 - APPROACH_SLACK_M < d <= 1.0 - APPROACH_MIN_SLACK_M + 1e-9
    assert abs(pt[0] - 5.0) >= 0.5 + 0.3  # beside the box, not on it
    tol = approach_tolerance((5.0, 3.0), pt, 1.0)
    assert tol is not None and d + tol <= 1.0 - 0.03 + 1e-9
    assert tol < nav.config.goal_tolerance_m


def test_a_narrow_box_keeps_the_usual_slack_and_tolerance():
    nav = Navigator(room_with_box(0.6).map, 0.3)
    pt = nav.approach_point((5.0, 3.0), 1.0, (1.0, 1.0))
    assert pt is not None and math.dist(pt, (5.0, 3.0)) <= 1.0 - APPROACH_SLACK_M + 1e-9
    assert approach_tolerance((5.0, 3.0), pt, 1.0) is None


def test_a_box_wider_than_reach_allows_has_no_approach_point():
    nav = Navigator(room_with_box(1.6).map, 0.3)  # side 0.8 + 0.32 m > reach
    assert nav.approach_point((5.0, 3.0), 1.0, (1.0, 1.0)) is None
