"""After a bump the robot backs away from the touch, not into what is behind it."""

import math

import pytest

from vrpc.mission.runner import bump_response
from vrpc.robot import Twist


@pytest.mark.parametrize(("last", "touch"), [
    (Twist(0.5, 0.0, 0.0), (1.0, 0.0)),  # driving ahead: the touch is ahead
    (Twist(0.0, 0.0, 0.4), (1.0, 0.0)),  # turning on the spot: taken as ahead
    (Twist(-0.07, 0.29, 0.0), (-0.07 / math.hypot(0.07, 0.29), 0.29 / math.hypot(0.07, 0.29))),
])
def test_the_back_off_is_opposite_to_the_way_the_robot_was_moving(last, touch):
    (ux, uy), back = bump_response(last, backing=False, speed_mps=0.2)
    assert (ux, uy) == pytest.approx(touch)
    assert back is not None
    assert math.hypot(back.vx, back.vy) == pytest.approx(0.2) and back.wz == 0.0
    assert back.vx * ux + back.vy * uy == pytest.approx(-0.2)  # straight away from the touch


def test_a_side_step_into_someone_backs_off_sideways_not_backwards():
    # the case that froze a generated warehouse (world 41) for 87 s: a side-step touched a
    # person; backing away *backwards* pressed into them again, every tick, to the stuck limit
    _, back = bump_response(Twist(0.0, 0.3, 0.0), backing=False, speed_mps=0.2)
    assert back == Twist(-0.0, -0.2, 0.0)


def test_a_touch_while_backing_away_ends_the_backing():
    # touched behind while backing off a touch ahead: no new backing (it would go back into the
    # first touch); the runner replans round both instead
    (ux, uy), back = bump_response(Twist(-0.2, 0.0, 0.0), backing=True, speed_mps=0.2)
    assert back is None and (ux, uy) == (-1.0, 0.0)


def test_a_side_step_or_back_off_never_carries_the_robot_into_a_forbidden_room():
    # x > 5 is forbidden (G !Storage); a side-step toward it is refused (stand instead), one
    # away from it is kept, and a robot already inside may move (generated world 174: a
    # side-step from a pacer carried the robot into the forbidden storeroom)
    import numpy as np

    from vrpc.mission.runner import stay_allowed
    from vrpc.navigate import Navigator
    from vrpc.robot import Pose2D, Twist
    from vrpc.world import Wall, WorldMap

    hall = WorldMap((10.0, 4.0), (Wall(((0, 0), (10, 0), (10, 4), (0, 4), (0, 0))),))
    nav = Navigator(hall, 0.3)
    xs = nav.grid.xs[None, :] * np.ones((nav.grid.shape[0], 1))
    nav.set_forbidden(xs > 5.0)
    facing_north = Pose2D(4.6, 2.0, math.pi / 2)
    toward = Twist(0.0, -0.4, 0.3)  # to its right: east, into the room
    assert stay_allowed(nav, facing_north, toward) == Twist(0.0, 0.0, 0.3)
    away = Twist(0.0, 0.4, 0.0)
    assert stay_allowed(nav, facing_north, away) == away
    inside = Pose2D(6.0, 2.0, 0.0)
    assert stay_allowed(nav, inside, Twist(0.3, 0.0, 0.0)) == Twist(0.3, 0.0, 0.0)
