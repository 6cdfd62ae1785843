"""What the forward-looking camera cannot see: people who may be behind the robot.

The robot's camera looks ahead; when it backs up (the evasion's back-off from a walker coming
head-on) it cannot see whom it backs into. A person seen a few seconds ago near the way back may
still be there, or may have walked on along its believed velocity, or may have turned (a pacer):
the way back counts as taken where either place is close to it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from vrpc.navigate.follow import point_segment_distance
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.knowledge import ObjectBelief


def someone_behind(beliefs: Sequence[ObjectBelief], t: float, here: NDArray[np.float64],
                   way: NDArray[np.float64], threat: str, memory_s: float, clear_m: float,
                   predict_s: float) -> bool:
    """Whether a person other than ``threat`` was seen lately near the way back.

    Args:
        beliefs: What the robot believes in now.
        t: Time [s].
        here: The robot's position [m].
        way: The way back from ``here``, as a vector [m].
        threat: The id of the person being evaded (not counted).
        memory_s: Sightings older than this do not count [s].
        clear_m: A person closer than this to the way back counts [m].
        predict_s: A walker counts also where its believed velocity takes it, for at most
            this long since it was seen [s].
    """
    a = (float(here[0]), float(here[1]))
    b = (a[0] + float(way[0]), a[1] + float(way[1]))
    for o in beliefs:
        if o.cls not in PERSON_CLASSES or o.id == threat or o.last_seen_s is None:
            continue
        age = t - o.last_seen_s
        if age > memory_s:
            continue
        walked = min(max(age, 0.0), predict_s)
        (x, y), (vx, vy) = o.position, o.velocity
        for q in ((x, y), (x + vx * walked, y + vy * walked)):
            if point_segment_distance(q, a, b) < clear_m:
                return True
    return False


__all__ = ["someone_behind"]
