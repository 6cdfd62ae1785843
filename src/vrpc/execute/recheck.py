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
import weakref
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from vrpc.navigate import Navigator
from vrpc.navigate.grid import FreeGrid
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief

MATCH_M = 0.3
"""A keep-out disc whose centre lies this close to a person's belief is that person's [m]."""
BODY_M = 0.4
"""The last stretch of a sight line, within the person's own body and what it stands by [m]."""

_CLEAR: weakref.WeakKeyDictionary[object, FreeGrid] = weakref.WeakKeyDictionary()


def _clear_cells(nav: Navigator) -> FreeGrid:
    """The map's cells free of walls and furniture themselves (no footprint), cached per map."""
    grid = _CLEAR.get(nav.map)
    if grid is None or grid.res != nav.grid.res:
        grid = FreeGrid.for_robot(nav.map, 0.0, nav.grid.res)
        _CLEAR[nav.map] = grid
    return grid


def hidden_from(nav: Navigator, place: XY, within_m: float) -> NDArray[np.bool_]:
    """Cells of the navigator's grid within ``within_m`` [m] of ``place`` with no sight of it.

    A sight line is the straight segment from the cell's centre to ``place``, less its last
    ``BODY_M``; it is blocked where it crosses a wall or piece of furniture of the map. Cells
    farther than ``within_m`` are not marked (they are not candidates).
    """
    g = nav.grid
    clear = _clear_cells(nav)
    h, w = g.free.shape
    out = np.zeros((h, w), dtype=bool)
    r = math.ceil(within_m / g.res) + 1
    ci, cj = g.cell(*place)
    i0, i1, j0, j1 = max(0, ci - r), min(h, ci + r + 1), max(0, cj - r), min(w, cj + r + 1)
    ii, jj = np.mgrid[i0:i1, j0:j1]
    x, y = g.xs[jj].ravel(), g.ys[ii].ravel()
    dx, dy = place[0] - x, place[1] - y
    d = np.hypot(dx, dy)
    near = d <= within_m
    x, y, dx, dy, d = x[near], y[near], dx[near], dy[near], d[near]
    ii, jj = ii.ravel()[near], jj.ravel()[near]
    span = np.clip(1.0 - BODY_M / np.maximum(d, 1e-9), 0.0, 1.0)
    steps = max(2, math.ceil(within_m / (0.5 * g.res)) + 1)
    u = np.linspace(0.0, 1.0, steps)[None, :] * span[:, None]
    px, py = x[:, None] + u * dx[:, None], y[:, None] + u * dy[:, None]
    cells = clear.indices(np.column_stack([px.ravel(), py.ravel()]))
    blocked = ~clear.free.ravel()[cells].reshape(px.shape).all(axis=1)
    out[ii[blocked], jj[blocked]] = True
    return out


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
    place with a sight line to it (:func:`hidden_from`), the nearest to the robot by path,
    and that place; ``None`` when no stale person is in the way (or none can be looked at
    from a reachable point). Before the sight line was asked for, a robot on the far side of
    a wall turned to the wall for as long as it waited.
    """
    if not stale:
        return None
    best: tuple[float, XY, XY] | None = None
    hidden_of: dict[str, NDArray[np.bool_]] = {}  # one sight mask per person, not per goal
    for goal in goals:
        for o in nav.blockers(here, goal):
            for b in stale:
                if math.dist(o.position, b.position) > MATCH_M:
                    continue
                hidden = hidden_of.get(b.id)
                if hidden is None:
                    hidden = hidden_of[b.id] = hidden_from(nav, b.position, look_m)
                if math.dist(here, b.position) <= look_m and not hidden[nav.grid.cell(*here)]:
                    return here, b.position  # close enough, in sight: turn to it
                p = nav.approach_point(b.position, look_m, here, exclude=hidden)
                if p is None:
                    continue
                d = math.dist(here, p)
                if best is None or d < best[0]:
                    best = (d, p, b.position)
    return (best[1], best[2]) if best is not None else None


__all__ = ["look_point", "stale_people"]
