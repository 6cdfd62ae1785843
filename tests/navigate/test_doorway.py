"""Doorways: the path keeps the footprint off the door frames, its clearance measured.

A corridor 1.6 m wide with a door in its north wall; the kinematic robot (radius 0.3 m) comes
along the corridor and turns through the door to a goal in the room. Before the fix, a 0.9 m
door was impassable (the map was inflated by radius + 0.12 m), and path following near the
frames assumed that margin instead of measuring the clearance left.
"""

import math

import pytest
import shapely
from shapely.geometry import Point

from vrpc.navigate import Navigator
from vrpc.sim.kinematic import KinematicBase, KinematicConfig
from vrpc.world import scenario_from_dict


def corridor_and_room(door_w: float, cw: float = 1.6):
    x0, x1 = 6.0 - door_w / 2, 6.0 + door_w / 2
    doc = {"name": "door", "map": {"size": [12.0, 8.0], "walls": [
        [[0, 0], [12, 0], [12, 8], [0, 8], [0, 0]], [[0, cw], [x0, cw]], [[x1, cw], [12, cw]]],
        "regions": {"Corridor": [[0, 0], [12, 0], [12, cw], [0, cw]],
                    "Room": [[0, cw], [12, cw], [12, 8], [0, 8]]}},
        "robot": {"model": "kinematic", "start": [1.5, cw / 2, 0.0], "radius_m": 0.3,
                  "camera": {"width": 16, "height": 12, "fov_deg": 60, "hz": 1, "range_m": 5}},
        "task": {"formula": "F Room"}}
    return scenario_from_dict(doc)


@pytest.mark.parametrize("door_w", [0.9, 1.2])
@pytest.mark.parametrize("goal", [(9.0, 3.2), (3.0, 3.5)])
def test_turning_through_a_doorway_keeps_the_footprint_off_the_frame(door_w, goal):
    scn = corridor_and_room(door_w)
    base = KinematicBase(scn, 0, config=KinematicConfig(channels=()), render=False)
    nav = Navigator(scn.map, 0.3)
    walls = shapely.union_all(list(scn.map.obstacles))
    least = math.inf
    reached = False
    for _ in range(500):
        f = base.sense()
        st = nav.command(f.pose, goal, f.t, 0.8)
        assert not st.unreachable, "the door is wide enough for a 0.6 m robot"
        if st.reached:
            reached = True
            break
        base.act(st.twist, "trot")
        base.step(0.1)
        least = min(least, walls.distance(Point(base.pose.xy)) - 0.3)
    assert reached and base.collisions == 0
    assert least > 0.03  # measured: the footprint never came within 3 cm of a frame


def test_beside_a_cart_just_reached_the_robot_turns_before_it_trots_off():
    # an open hall; a cart (an object seen, no part of the map) 0.65 m ahead of the robot's
    # centre, and the next goal beyond it, off to the right. Before, the tight test looked at
    # the map alone: the robot trotted off at 0.7 m/s while turning at 1 rad/s and arced into
    # the cart (generated worlds 1, 45, 79, 84, 181: printers, carts, a bag)
    from vrpc.navigate import DynamicObstacle
    from vrpc.robot import Pose2D
    from vrpc.world import Wall, WorldMap

    hall = WorldMap((10.0, 10.0), (Wall(((0, 0), (10, 0), (10, 10), (0, 10), (0, 0))),))
    nav = Navigator(hall, 0.3)
    here = Pose2D(5.0, 5.0, 0.0)  # facing the cart
    nav.set_obstacles([DynamicObstacle((5.65, 5.0), 0.15, 1e9, "object")], 0.0)
    goal = (7.0, 4.0)
    status = nav.command(here, goal, 0.0, 0.8)
    assert nav.clearance_ahead(here.xy) < nav.config.tight_m
    assert status.twist.vx <= nav.config.tight_speed_mps
    # the same turn with no cart: trotting off while turning is fine
    open_nav = Navigator(hall, 0.3)
    free = open_nav.command(here, goal, 0.0, 0.8)
    assert open_nav.clearance_ahead(here.xy) >= open_nav.config.tight_m
    assert free.twist.vx > status.twist.vx
