"""Waiting for a gap: walkers that shut the way make the robot wait before them, not give up."""

from __future__ import annotations

import math

from vrpc.navigate import DynamicObstacle, Navigator
from vrpc.navigate.gap import BODY_GAP_M, follow_way, hold_point
from vrpc.navigate.types import STANDING_BODY_M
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


CORRIDOR = WorldMap((14.0, 8.0), (Wall(((0.0, 3.0), (14.0, 3.0))), Wall(((0.0, 5.0), (9.0, 5.0))),
                                  Wall(((10.2, 5.0), (14.0, 5.0)))))
"""A 2 m corridor (y 3 to 5) with a 1.2 m door north at x 9 to 10.2."""


def _pacer(x: float, vx: float) -> list[DynamicObstacle]:
    """A walker in the corridor's middle at ``x``, its discs along the walk (as the avoider
    makes them: the body where it is now, then 0.5 to 2 s ahead)."""
    return [DynamicObstacle((x + vx * tau, 4.0), 0.4 + 0.15 * tau, 100.0, "person", moving=True,
                            velocity=(vx, 0.0), now=tau == 0.0)
            for tau in (0.0, 0.5, 1.0, 1.5, 2.0)]


def test_a_robot_follows_a_walker_walking_away_down_a_corridor_it_cannot_pass():
    # the robot at x 3 must take the door at x 9.6; a person walks the corridor's middle
    # away from it, 1.5 m ahead: no gap beside the person ever opens, the discs of where the
    # walk leads shut the door, and waiting behind a pacer lasts until it comes back
    # (generated worlds 111, 174); the robot follows instead, at the walker's speed
    goal = (9.6, 6.5)
    nav = Navigator(CORRIDOR, 0.3)
    nav.set_obstacles(_pacer(4.5, 0.45), 0.0)
    here = (3.0, 4.0)
    assert nav.plan(here, goal) is None  # shut now
    way = follow_way(nav, here, goal)
    assert way is not None
    path, cap = way
    assert abs(cap - 0.45) < 1e-9
    assert all(math.dist(p, (4.5, 4.0)) >= STANDING_BODY_M + 0.3 + BODY_GAP_M
               for p in path)  # behind the body, not through it
    assert math.dist(path[-1], (4.5, 4.0)) < STANDING_BODY_M + 0.3 + BODY_GAP_M + 0.1
    # once the walker has passed the door, the way turns into it
    nav.set_obstacles(_pacer(11.5, 0.45), 0.0)
    path, _ = follow_way(nav, (8.0, 4.0), goal) or ([], 0.0)
    assert path and math.dist(path[-1], goal) < 0.1
    nav.set_obstacles(_pacer(4.5, 0.45), 0.0)
    status = nav.command(Pose2D(*here, 0.0), goal, 0.0, 0.8)
    assert status.waiting and 0.0 < status.twist.vx <= 0.45 + 1e-9
    # the same walker coming toward the robot: no following, the robot holds back
    nav.set_obstacles(_pacer(4.5, -0.45), 0.0)
    assert follow_way(nav, here, goal) is None
    assert nav.command(Pose2D(*here, 0.0), goal, 0.0, 0.8).twist.vx <= 0.0
    # nor does it follow a standing person
    nav.set_obstacles([DynamicObstacle((4.5, 4.0), 0.6, 100.0, "person")], 0.0)
    assert follow_way(nav, here, goal) is None


def _two_doors(second_y: float) -> WorldMap:
    """Two rooms 14 m tall joined by the doorway at y 2.4 to 3.6 and a second one, 1.2 m
    wide, centred at ``second_y``."""
    lo, hi = second_y - 0.6, second_y + 0.6
    return WorldMap((12.0, 14.0), (Wall(((6.0, 0.0), (6.0, 2.4))), Wall(((6.0, 3.6), (6.0, lo))),
                                   Wall(((6.0, hi), (6.0, 14.0)))))


def test_walkers_in_the_short_door_are_waited_for_while_the_long_way_costs_more():
    nav = Navigator(_two_doors(13.0), 0.3)  # the way round is about 13 m longer
    nav.set_obstacles(_walker(True), 0.0)
    assert nav.plan((2.0, 3.0), GOAL) is not None  # open, the long way
    pose = Pose2D(2.0, 3.0, 0.0)
    waited = [nav.command(pose, GOAL, 0.1 * k, 0.8).waiting for k in range(100)]
    assert all(waited)  # 10 s: less than the long way's extra 13 m at 0.8 m/s
    t = 10.0
    while nav.command(pose, GOAL, t, 0.8).waiting:
        t += 0.1
        assert t < 40.0
    # bounded: once it waited as long as the way round takes, it goes round
    assert 14.0 < t < 25.0
    assert max(p[1] for p in nav.path) > 12.0


def test_a_way_round_walkers_little_longer_than_the_wait_is_taken():
    nav = Navigator(_two_doors(5.2), 0.3)  # the way round is about 1 m longer
    nav.set_obstacles(_walker(True), 0.0)
    status = nav.command(Pose2D(2.0, 3.0, 0.0), GOAL, 0.0, 0.8)
    assert not status.waiting and status.twist.vx > 0
    assert max(p[1] for p in nav.path) > 4.0  # through the second door


def test_a_new_goal_gets_its_own_wait():
    nav = Navigator(_two_doors(13.0), 0.3)
    nav.set_obstacles(_walker(True), 0.0)
    pose = Pose2D(2.0, 3.0, 0.0)
    t = 0.0
    while nav.command(pose, GOAL, t, 0.8).waiting:
        t += 0.5
    assert nav.command(pose, (10.0, 2.6), t + 0.5, 0.8).waiting
