"""Waiting for a gap: walkers that shut the way make the robot wait before them, not give up."""

from __future__ import annotations

from vrpc.navigate import DynamicObstacle, Navigator
from vrpc.navigate.gap import hold_point
from vrpc.robot import Pose2D
from vrpc.world.geometry import Wall
from vrpc.world.worldmap import WorldMap

WORLD = WorldMap((12.0, 6.0), (Wall(((6.0, 0.0), (6.0, 2.4))), Wall(((6.0, 3.6), (6.0, 6.0)))))
"""Two rooms joined by a 1.2 m doorway at x = 6, y 2.4 to 3.6."""
GOAL = (10.0, 3.0)


def _walker(moving: bool) -> list[DynamicObstacle]:
    return [DynamicObstacle((6.0, 3.0), 0.6, 100.0, "person", moving=moving)]


def test_a_walker_in_the_doorway_makes_the_robot_wait_before_it():
    nav = Navigator(WORLD, 0.3)
    nav.set_obstacles(_walker(True), 0.0)
    assert nav.plan((2.0, 3.0), GOAL) is None  # shut now
    found = hold_point(nav, (2.0, 3.0), GOAL)
    assert found is not None
    hold, ahead = found
    assert hold[0] < 5.0 and nav.is_free(*hold) and not nav.is_free(*ahead)
    status = nav.command(Pose2D(2.0, 3.0, 0.0), GOAL, 0.0, 0.8)
    assert status.waiting and not status.unreachable and status.twist.vx > 0
    # the executive's costs see the goal as reachable later (a penalty), not unreachable
    field = nav.distances_from(2.0, 3.0)
    assert nav.distance_at(field, *GOAL) < float("inf")


def test_a_standing_person_in_the_doorway_keeps_the_goal_unreachable():
    nav = Navigator(WORLD, 0.3)
    nav.set_obstacles(_walker(False), 0.0)
    status = nav.command(Pose2D(2.0, 3.0, 0.0), GOAL, 0.0, 0.8)
    assert status.unreachable and not status.waiting
    assert nav.distance_at(nav.distances_from(2.0, 3.0), *GOAL) == float("inf")


def test_waiting_after_following_a_long_path_does_not_trip_on_the_old_path():
    nav = Navigator(WORLD, 0.3)
    pose = Pose2D(3.0, 3.0, 0.0)
    nav.command(pose, GOAL, 0.0, 0.8)
    # well along a long path (a winding one), the next tick finds the way shut by a walker
    nav.path = [(0.5, 0.5), (1.0, 1.0), (1.5, 2.0), (2.0, 2.5), (2.5, 3.0), (3.0, 3.0), GOAL]
    nav._path_index = 5
    nav.set_obstacles(_walker(True), 0.1)
    status = nav.command(pose, GOAL, 0.1, 0.8)
    assert status.waiting


def test_a_robot_inside_a_paused_walkers_keep_out_backs_off_it_not_through_it():
    # a walker paused in the doorway (its discs where it stands and where walking on leads),
    # the robot already within its keep-out, the goal beyond it
    nav = Navigator(WORLD, 0.3)
    discs = [DynamicObstacle((6.0, 3.0), 0.6, 100.0, "person", moving=True, now=True)]
    discs += [DynamicObstacle((6.0, 3.0 + s), 0.6, 100.0, "person", moving=True,
                              velocity=(0.0, s)) for s in (-1.0, 1.0)]
    nav.set_obstacles(discs, 0.0)
    for y in (3.0, 2.8):
        pose = Pose2D(5.35, y, 0.0)  # facing the walker, 0.65 m from its centre
        for _ in range(3):
            status = nav.command(pose, GOAL, 0.0, 0.8)
            assert not status.unreachable
            # never toward the walker (the world's +x here): stand, turn, or back away
            assert status.twist.vx <= 1e-9
