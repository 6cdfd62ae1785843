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
    dd = float(way @ way)
    for b in beliefs:
        if b.cls not in PERSON_CLASSES or b.id == threat or b.last_seen_s is None:
            continue
        age = t - b.last_seen_s
        if age > memory_s:
            continue
        p = np.array(b.position, dtype=float)
        for q in (p, p + np.array(b.velocity, dtype=float) * min(max(age, 0.0), predict_s)):
            s = 0.0 if dd <= 0.0 else float(np.clip((q - here) @ way / dd, 0.0, 1.0))
            if float(np.linalg.norm(q - (here + s * way))) < clear_m:
                return True
    return False


__all__ = ["someone_behind"]
