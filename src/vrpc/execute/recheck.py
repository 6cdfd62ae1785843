"""Waiting for people in the way: only for people the camera sees there.

A person's belief stays where the camera last saw them; once out of view, the place
is a guess (people walk off, and the tracker forgets a place only when it sees it empty). While
the robot waits for people who block every way to a target, :func:`look_point` names a place
from which to look at the longest-unseen of them: the robot goes there, the camera sees the
place, and either the belief is refreshed (the person is there: waiting is right) or forgotten
(the way opens).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from vrpc.navigate import Navigator
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief

MATCH_M = 0.3
"""A keep-out disc whose centre lies this close to a person's belief is that person's [m]."""


def stale_people(beliefs: Iterable[ObjectBelief], t: float,
                 after_s: float) -> list[ObjectBelief]:
    """People not walking (standing or lying) last seen more than ``after_s`` [s] ago.

    A lying person's place is as much a guess once out of view: the posture is the tracker's
    vote over partial views (a walker seen in part, low, may be called lying), and a false
    sighting lies as readily as it stands.
    """
    return [b for b in beliefs if b.cls in PERSON_CLASSES and b.source == "seen"
            and b.last_seen_s is not None and t - b.last_seen_s > after_s
            and not b.moving]


def look_point(nav: Navigator, here: XY, goals: Sequence[XY], stale: Sequence[ObjectBelief],
               look_m: float) -> tuple[XY, XY] | None:
    """Where to look from at a stale person who blocks the way to one of ``goals`` [m].

    Returns ``(point, person)``: a free point within ``look_m`` [m] of the person's believed
    place, the nearest to the robot by path, and that place; ``None`` when no stale person
    is in the way (or none can be looked at from a reachable point).
    """
    if not stale:
        return None
    best: tuple[float, XY, XY] | None = None
    for goal in goals:
        for o in nav.blockers(here, goal):
            for b in stale:
                if math.dist(o.position, b.position) > MATCH_M:
                    continue
                if math.dist(here, b.position) <= look_m:
                    return here, b.position  # close enough: turn to it
                p = nav.approach_point(b.position, look_m, here)
                if p is None:
                    continue
                d = math.dist(here, p)
                if best is None or d < best[0]:
                    best = (d, p, b.position)
    return (best[1], best[2]) if best is not None else None


__all__ = ["look_point", "stale_people"]
