"""Waiting for a person in the way only while the camera sees them there (a small world)."""

import math
from dataclasses import replace

from vrpc.execute import VrpcExecutive
from vrpc.navigate import Avoidance
from vrpc.robot import Pose2D
from vrpc.world import Knowledge

from .test_units import seen


def _wait(rooms, person_seen_s: float, t: float, lying: bool = False):
    # a can in room B; a visitor was seen standing (or lying) in room B's doorway (x = 7,
    # y 2.4-3.6), the only way there; the robot is in room A
    scn, lab, nba, nav = rooms("F can")
    visitor = seen("v", "visitor", (7.0, 3.0), t=person_seen_s)
    if lying:
        visitor = replace(visitor, posture="lying", size=(0.6, 0.5, 0.4))
    kn = Knowledge(scn.map, [seen("c", "can", (10.0, 1.0)), visitor])
    avoid = Avoidance(scn.map, 0.3, nav.config.margin_m, frozenset({"can"}))
    nav.set_obstacles(avoid.people(kn.beliefs(), t), t)
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    return ex.update(t, Pose2D(2.0, 3.0, 0.0), kn)


def test_a_person_seen_in_the_doorway_just_now_is_waited_for_in_place(rooms):
    d = _wait(rooms, person_seen_s=9.0, t=10.0)
    assert d.mode == "wait" and d.goal is None


def test_a_person_not_seen_for_a_while_is_looked_at_not_waited_for(rooms):
    # seen 10 s ago: maybe gone. The robot goes to look from within 2 m of the place
    d = _wait(rooms, person_seen_s=0.0, t=10.0)
    assert d.mode == "wait" and d.goal is not None
    assert math.dist(d.goal, (7.0, 3.0)) <= 2.0 + 1e-9
    assert d.goal[0] < 7.0  # on the robot's side of the door


def test_a_lying_person_not_seen_for_a_while_is_looked_at_too(rooms):
    # before: a lying person was never looked at again, so a "doctor" the tracker had called
    # lying in a doorway (0.4 m tall: the real doctor walking through, seen in part) kept the
    # robot waiting there until the stuck verdict (hospital/double seed 14)
    d = _wait(rooms, person_seen_s=9.0, t=10.0, lying=True)
    assert d.mode == "wait" and d.goal is None  # seen just now: waited for
    d = _wait(rooms, person_seen_s=0.0, t=10.0, lying=True)
    assert d.mode == "wait" and d.goal is not None
    assert math.dist(d.goal, (7.0, 3.0)) <= 2.0 + 1e-9 and d.goal[0] < 7.0


def test_a_stale_person_is_looked_at_from_where_the_camera_can_see_them(rooms):
    # a can at the corridor's south end; a visitor seen standing across the corridor (x 5-7)
    # at y 1.4, in the way; the robot in room A at (2, 1.5). The nearest point within 2 m of
    # the visitor is in room A, behind the wall x = 5: looking from there, the camera saw the
    # wall for as long as the robot waited (generated world 135: 90 s, then `stuck`)
    from vrpc.execute.recheck import hidden_from, look_point

    scn, _, _, nav = rooms("F can")
    visitor = seen("v", "visitor", (6.0, 1.4), t=0.0)
    kn = Knowledge(scn.map, [seen("c", "can", (6.0, 0.4)), visitor])
    avoid = Avoidance(scn.map, 0.3, nav.config.margin_m, frozenset({"can"}))
    nav.set_obstacles(avoid.people(kn.beliefs(), 10.0), 10.0)
    found = look_point(nav, (2.0, 1.5), [(6.0, 0.4)], [visitor], 2.0)
    assert found is not None
    point, person = found
    assert person == (6.0, 1.4) and math.dist(point, person) <= 2.0 + 1e-9
    # not behind room A's wall (x = 5, y 0-2.4): in its doorway or beyond it
    assert point[0] > 5.0 or point[1] > 2.4
    hidden = hidden_from(nav, person, 2.0)
    assert hidden[nav.grid.cell(4.3, 1.5)] and not hidden[nav.grid.cell(5.5, 1.5)]
    assert not hidden[nav.grid.cell(*point)]


def test_a_stale_person_in_the_way_to_an_unseen_target_is_looked_at(rooms):
    # no can believed anywhere: it may be in room B, unseen; a visitor was seen 10 s ago in
    # room B's doorway, the only way there. Before, only believed instances were goals to look
    # for blockers on, so the robot waited 90 s for a person who had walked off (world 57)
    scn, lab, nba, nav = rooms("F can@RoomB")
    visitor = seen("v", "visitor", (7.0, 3.0), t=0.0)
    kn = Knowledge(scn.map, [visitor])
    avoid = Avoidance(scn.map, 0.3, nav.config.margin_m, frozenset({"can"}))
    nav.set_obstacles(avoid.people(kn.beliefs(), 10.0), 10.0)
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    d = ex.update(10.0, Pose2D(2.0, 3.0, 0.0), kn)
    assert d.mode == "wait" and d.goal is not None
    assert math.dist(d.goal, (7.0, 3.0)) <= 2.0 + 1e-9 and d.goal[0] < 7.0
    # seen there just now: waited for in place
    kn2 = Knowledge(scn.map, [seen("v", "visitor", (7.0, 3.0), t=9.5)])
    nav.set_obstacles(avoid.people(kn2.beliefs(), 10.0), 10.0)
    ex2 = VrpcExecutive(nba, lab, nav, [], cycles=0)
    d2 = ex2.update(10.0, Pose2D(2.0, 3.0, 0.0), kn2)
    assert d2.mode == "wait" and d2.goal is None
