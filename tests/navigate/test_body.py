"""A person's own body: the cells no stepping aside frees (a small world)."""

import math

from vrpc.navigate import Navigator
from vrpc.navigate.body import STANDING_BODY_M, body_cells, on_body
from vrpc.world import ObjectBelief, scenario_from_dict


def _grid():
    doc = {"name": "body", "map": {"size": [6.0, 4.0],
                                   "walls": [[[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]]]},
           "objects": [{"id": "d", "class": "doctor", "shape": "person", "position": [1, 1]}],
           "robot": {"model": "kinematic", "start": [0.5, 0.5, 0.0], "radius_m": 0.3},
           "task": {"formula": "F doctor", "reach_m": 1.0}}
    return Navigator(scenario_from_dict(doc).map, 0.3).grid


def test_a_standing_body_is_a_disc_a_lying_one_a_capsule_along_its_longer_side():
    grid = _grid()
    standing = ObjectBelief("s", "doctor", (2.0, 2.0), "seen", True, last_seen_s=0.0)
    lying = ObjectBelief("l", "doctor", (3.0, 2.0), "seen", True, last_seen_s=0.0,
                         size=(1.7, 0.42, 0.4), posture="lying")
    cells = body_cells(grid, standing, 0.3)
    centres = [grid.center(int(i), int(j)) for i, j in zip(*cells.nonzero(), strict=True)]
    assert centres and all(math.dist(c, (2.0, 2.0)) <= STANDING_BODY_M + 0.3 for c in centres)
    assert cells[grid.cell(2.0, 2.0)] and not cells[grid.cell(2.0, 2.6)]
    cells = body_cells(grid, lying, 0.3)
    # 1.7 m long along x, 0.42 m thick: ends 0.64 m from the centre, 0.21 m radius
    assert cells[grid.cell(3.8, 2.0)] and not cells[grid.cell(4.3, 2.0)]
    assert cells[grid.cell(3.0, 2.45)] and not cells[grid.cell(3.0, 2.6)]
    assert on_body(lying, (2.4, 2.0)) and not on_body(lying, (3.0, 2.4))
    assert on_body(standing, (2.1, 2.1)) and not on_body(standing, (2.3, 2.0))

