"""The bumper: the place of a touch stays an obstacle for a while, so the robot goes round it."""

import math

from vrpc.navigate import Navigator
from vrpc.world import scenario_from_dict


def test_a_bump_makes_its_place_an_obstacle_for_a_while():
    doc = {"name": "hall", "map": {"size": [10.0, 6.0],
                                   "walls": [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]]},
           "robot": {"model": "kinematic", "start": [1.0, 3.0, 0.0]}, "task": {"formula": "true"}}
    scn = scenario_from_dict(doc)
    nav = Navigator(scn.map, 0.3)
    straight = nav.plan((1.0, 3.0), (9.0, 3.0))
    assert straight is not None and len(straight) == 2  # nothing in the way
    nav.add_contact((5.0, 3.0), 10.0)  # the footprint touched something unseen there
    nav.refresh_depth(10.1)
    assert not nav.is_free(5.0, 3.0) and not nav.is_free(5.0, 3.3)
    detour = nav.plan((1.0, 3.0), (9.0, 3.0))
    assert detour is not None and len(detour) > 2
    assert all(math.dist(p, (5.0, 3.0)) > 0.3 for p in detour)
    nav.refresh_depth(10.1 + nav.config.contact_memory_s + 0.5)
    assert nav.is_free(5.0, 3.0)  # forgotten after the contact memory
