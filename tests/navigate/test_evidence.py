"""Depth cells and touches: a person's body justifies waiting, anything else is in the way."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from vrpc.navigate import DynamicObstacle, Navigator
from vrpc.navigate.evidence import distances_past_sleepers
from vrpc.navigate.gap import escape_point, hold_point, walkways
from vrpc.navigate.occupancy import OccupancyGrid
from vrpc.world.geometry import Wall
from vrpc.world.worldmap import WorldMap

WORLD = WorldMap((12.0, 6.0), (Wall(((6.0, 0.0), (6.0, 2.5))), Wall(((6.0, 3.5), (6.0, 6.0)))))
"""Two rooms joined by a 1.0 m doorway at x = 6, y 2.5 to 3.5."""
WEST, EAST = (2.0, 3.0), (10.0, 3.0)


def _hits(points, z=0.5):
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    return SimpleNamespace(hit_xy=pts, hit_z=np.full(len(pts), z), free_xy=np.zeros((0, 2)),
                           free_z=np.zeros(0), noise_rel=0.0)


def _seen_in_door(nav: Navigator, seconds: float, t0: float = 0.0) -> float:
    """A thing in the doorway seen every 0.2 s for ``seconds``; returns the last time."""
    t = t0
    for k in range(int(seconds / 0.2) + 1):
        t = t0 + 0.2 * k
        nav.set_depth_evidence(_hits([(6.0, 3.0), (6.0, 2.9), (6.0, 3.1)]), t)
    return t


def _reachable(nav: Navigator, people: bool) -> bool:
    field = nav.distances_from(*WEST, people=people)
    return math.isfinite(nav.distance_at(field, *EAST, people=people))


def test_a_thing_seen_steadily_in_a_doorway_is_static_and_stays_when_the_robot_looks_away():
    # before: depth cells were left out of the static map ("mostly people"), so a crate in the
    # doorway made the verdict "people in the way" and the robot waited until it was stuck
    nav = Navigator(WORLD, 0.3)
    t = _seen_in_door(nav, 0.4)
    assert nav.plan(WEST, EAST) is None  # the path followed keeps clear of it
    # a moment's sight (maybe a passer-by): neither the costs nor the static map are shut
    assert _reachable(nav, people=True) and _reachable(nav, people=False)
    t = _seen_in_door(nav, 3.0, t + 0.2)
    assert not _reachable(nav, people=False)  # seen for seconds: a thing in the way
    nav.refresh_depth(t + 10.0)  # the robot looked away: a thing that stays is still there
    assert not _reachable(nav, people=True) and not _reachable(nav, people=False)
    nav.refresh_depth(t + nav.occupancy.config.steady_memory_s + 1.0)
    assert _reachable(nav, people=True)


def test_a_steady_cell_seen_through_is_free_again():
    grid = OccupancyGrid((10, 10), 0.1)
    for k in range(30):
        grid.update(_hits([(0.55, 0.55)] * 3), 0.1 * k)
    assert grid.steady(2.9)[5, 5]
    free = SimpleNamespace(hit_xy=np.zeros((0, 2)), hit_z=np.zeros(0),
                           free_xy=np.array([[0.55, 0.55]] * 5), free_z=np.full(5, 0.5),
                           noise_rel=0.0)
    for k in range(6):
        grid.update(free, 3.0 + 0.1 * k)
    assert not grid.occupied(3.6)[5, 5] and not grid.steady(3.6)[5, 5]


def test_depth_cells_on_a_tracked_person_in_the_doorway_justify_waiting():
    nav = Navigator(WORLD, 0.3)
    nav.set_obstacles([DynamicObstacle((6.0, 3.0), 0.3, 100.0, "person")], 0.0)
    t = _seen_in_door(nav, 3.0)  # depth points the person tracker did not take out
    nav.refresh_depth(t)
    assert not _reachable(nav, people=True)
    assert _reachable(nav, people=False)  # the person explains them: they go when it goes


def test_a_sleeping_patient_across_a_doorway_does_not_step_aside_for_a_search():
    # before: every person was left out of what a search waits to reach, so the floor behind
    # a lying patient was "reachable once the people step aside" and the robot waited for a
    # sleeper to move until its strikes ran out (generated world 156: 90 s waiting, "stuck")
    nav = Navigator(WORLD, 0.3)
    nav.set_obstacles([DynamicObstacle((6.0, 3.0), 0.5, 100.0, "lying_person")], 0.0)
    past = distances_past_sleepers(nav, *WEST, {})
    assert not math.isfinite(nav.distance_at(past, *EAST, people=False))
    # the verdicts' static map still leaves the person out (a walker read as lying, seen in
    # part, is waited for: tests/execute/test_recheck.py)
    assert _reachable(nav, people=False)
    # a standing person there, or a lying one who walks, may go: the search waits for them
    for o in (DynamicObstacle((6.0, 3.0), 0.5, 100.0, "person"),
              DynamicObstacle((6.0, 3.0), 0.5, 100.0, "lying_person", moving=True)):
        nav.set_obstacles([o], 1.0)
        past = distances_past_sleepers(nav, *WEST, {})
        assert math.isfinite(nav.distance_at(past, *EAST, people=False))


def test_a_touch_of_the_door_frame_is_not_kept():
    nav = Navigator(WORLD, 0.3)
    # the door frame's end at (6, 2.5): the footprint clipped it; the map holds it already
    assert not nav.add_contact((6.0, 2.45), 1.0)
    assert _reachable(nav, people=True)


def test_touching_the_same_place_of_the_map_again_is_kept():
    # the map (or the pose) is wrong there: before, the robot bumped there every 1.4 s
    nav = Navigator(WORLD, 0.3)
    assert not nav.add_contact((6.0, 2.45), 1.0)
    assert not nav.add_contact((6.0, 2.45), 1.1)  # the same contact, the next tick
    assert nav.add_contact((6.02, 2.45), 2.5)  # a new contact at the same place
    assert not nav.is_free(6.0, 2.8)


def test_touches_of_people_are_not_kept_unknown_ones_are():
    nav = Navigator(WORLD, 0.3)
    # a walker out of view, seen 2 s ago 1 m away walking at 0.5 m/s, walked into the robot
    assert not nav.add_contact((4.0, 3.0), 2.0, people=[((5.0, 3.2), 1.0)], origin=(3.7, 3.0))
    # a person tracked now beside the robot, whatever side the bumper guesses
    nav.set_obstacles([DynamicObstacle((4.0, 3.6), 0.28, 100.0, "person")], 3.0)
    assert not nav.add_contact((3.3, 3.0), 3.0, origin=(3.6, 3.0))
    nav.set_obstacles([], 3.1)
    assert _reachable(nav, people=True)
    # something unknown in the doorway's middle: kept for the way, but no verdict on its own
    assert nav.add_contact((6.0, 3.0), 4.0)
    assert nav.plan(WEST, EAST) is None and not _reachable(nav, people=True)
    assert _reachable(nav, people=False)


def test_touching_a_standing_person_again_is_kept_a_walker_never():
    # a person stands beside the doorway; the way between them and the door frame is too
    # tight for the footprint's tracking error: before, the robot bumped them every 1.4 s
    nav = Navigator(WORLD, 0.3)
    nav.set_obstacles([DynamicObstacle((6.5, 3.4), 0.2, 100.0, "person")], 0.0)
    assert not nav.add_contact((6.3, 3.1), 1.0, origin=(6.1, 2.9))  # the first touch: theirs
    assert nav.add_contact((6.3, 3.1), 2.5, origin=(6.1, 2.9))  # the same place again: kept
    # a walker bumping the robot twice at one place is not kept: it walks on
    nav = Navigator(WORLD, 0.3)
    walker = DynamicObstacle((6.5, 3.4), 0.2, 100.0, "person", moving=True, velocity=(0.5, 0))
    nav.set_obstacles([walker], 0.0)
    assert not nav.add_contact((6.3, 3.1), 1.0, origin=(6.1, 2.9))
    assert not nav.add_contact((6.3, 3.1), 2.5, origin=(6.1, 2.9))


def _pacer(x: float, vx: float) -> list[DynamicObstacle]:
    """A walker on the line y = 3 through the doorway, discs now and 1 s ahead."""
    return [DynamicObstacle((x + vx * tau, 3.0), 0.3 + 0.15 * tau, 100.0, "person",
                            moving=True, velocity=(vx, 0.0)) for tau in (0.0, 1.0)]


def test_the_hold_point_is_off_the_walkers_line():
    # before: the robot waited 0.8 m before the first shut place, on the pacer's line, and
    # the pacer walked into it on the way back
    world = WorldMap((12.0, 6.0), (Wall(((6.0, 0.0), (6.0, 2.5))),
                                   Wall(((6.0, 3.5), (6.0, 6.0)))))
    nav = Navigator(world, 0.3)
    nav.set_obstacles(_pacer(6.5, 0.5), 0.0)
    found = hold_point(nav, (2.0, 3.0), EAST)
    assert found is not None
    hold, _ = found
    lanes = walkways(nav)
    assert not lanes[nav.grid.cell(*hold)] and nav.is_free(*hold)
    assert lanes[nav.grid.cell(4.5, 3.0)]  # the line behind the walker is taken too


def test_a_robot_standing_on_a_walkers_line_steps_off_it_on_the_way():
    nav = Navigator(WORLD, 0.3)
    nav.set_obstacles(_pacer(8.6, -0.5), 0.0)  # coming back to the doorway
    here = (6.6, 3.0)  # just through the doorway, on the walker's line
    off = escape_point(nav, here, (9.0, 0.8))
    assert off is not None
    assert not walkways(nav)[nav.grid.cell(*off)] and nav.is_free(*off)
    assert off[0] > 6.0 and off[1] < 2.5  # on into the east room, south of the line
    assert math.dist(here, off) < 1.5


def test_an_object_beside_a_wall_never_closes_the_way_on_the_wall_s_other_side():
    # a corridor (y 1.6-3) under a partition (y = 3) with a room north of it; a "water" seen
    # just north of the partition with the size of the wall it was seen on (1.67 m: a false
    # sighting). Before:
    # its disc reached through the partition and closed the corridor (office/double seed 3
    # on the faults branch: the human "unreachable"); now it takes its own side only
    doc = {"name": "corridor",
           "map": {"size": [12.0, 6.0],
                   "walls": [[[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]],
                             {"points": [[0, 1.6], [12, 1.6]], "thickness": 0.1},
                             {"points": [[0, 3], [12, 3]], "thickness": 0.1}]},
           "objects": [{"id": "w", "class": "water", "shape": {"cylinder": [0.04, 0.25]},
                        "position": [1, 2.3]}],
           "robot": {"model": "kinematic", "start": [1.0, 2.3, 0.0], "radius_m": 0.3},
           "task": {"formula": "F water", "reach_m": 1.0}}
    from vrpc.world import scenario_from_dict

    nav = Navigator(scenario_from_dict(doc).map, 0.3)
    assert nav.plan((1.0, 2.3), (11.0, 2.3)) is not None
    nav.set_obstacles([DynamicObstacle((6.0, 3.2), 1.0, 1e6, "object")], 0.0)
    assert nav.plan((1.0, 2.3), (11.0, 2.3)) is not None  # the corridor stays open
    assert math.isfinite(nav.distance_at(nav.distances_from(1.0, 2.3, people=False), 11.0, 2.3))
    assert not nav.is_free(6.0, 3.9) and not nav.is_free(6.9, 3.5)  # its own side is taken
    assert nav.is_free(3.5, 4.5)
    # one whose centre lies on the partition is on the side nearest its centre
    nav.set_obstacles([DynamicObstacle((6.0, 3.08), 1.0, 1e6, "object")], 0.0)
    assert nav.plan((1.0, 2.3), (11.0, 2.3)) is not None and not nav.is_free(6.0, 3.9)
    nav.set_obstacles([DynamicObstacle((6.0, 2.95), 1.0, 1e6, "object")], 0.0)
    assert nav.plan((1.0, 2.3), (11.0, 2.3)) is None and nav.is_free(6.0, 3.9)
    # an object in the open keeps its whole disc
    nav.set_obstacles([DynamicObstacle((6.0, 4.6), 0.5, 1e6, "object")], 0.0)
    assert not nav.is_free(6.0, 4.0) and not nav.is_free(6.0, 5.2)
