"""Where a person's own body keeps the robot's centre: cells no stepping aside frees.

A person in the robot's way may step aside, so the verdicts ask whether a place could be reached
"if the people stepped aside" (the navigator's ``people=False`` map). A person who is the goal
cannot step aside from their own body: the cells it takes (and the robot's footprint around it)
stay closed whatever the robot waits for. :func:`body_cells` is that mask for one believed
person: a standing person's disc, or a lying person's footprint along its longer side.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vrpc.navigate.avoid import BODY_LENGTH_M, BODY_THICKNESS_M
from vrpc.navigate.grid import FreeGrid
from vrpc.navigate.types import STANDING_BODY_M
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief


def body_segment(b: ObjectBelief) -> tuple[XY, XY, float]:
    """A person's footprint as a capsule: the ends of its axis [m] and its radius [m].

    Standing (or of unknown size): a disc of ``STANDING_BODY_M``. Lying with a size: the longer
    side of the footprint (at most ``BODY_LENGTH_M``), ``BODY_THICKNESS_M`` thick at most.
    """
    if b.posture != "lying" or b.size is None:
        return b.position, b.position, STANDING_BODY_M
    long = min(max(b.size[0], b.size[1]), BODY_LENGTH_M)
    short = min(b.size[0], b.size[1], BODY_THICKNESS_M)
    half = max(0.0, 0.5 * (long - short))
    ax = (1.0, 0.0) if b.size[0] >= b.size[1] else (0.0, 1.0)
    x, y = b.position
    return (x - half * ax[0], y - half * ax[1]), (x + half * ax[0], y + half * ax[1]), 0.5 * short


def on_body(b: ObjectBelief, point: XY) -> bool:
    """Whether ``point`` [m] lies on a person's footprint (:func:`body_segment`)."""
    a, c, r = body_segment(b)
    ax, ay = c[0] - a[0], c[1] - a[1]
    n2 = ax * ax + ay * ay
    u = min(1.0, max(0.0, ((point[0] - a[0]) * ax + (point[1] - a[1]) * ay) / n2)) if n2 else 0.0
    return bool(np.hypot(point[0] - a[0] - u * ax, point[1] - a[1] - u * ay) <= r)


def body_cells(grid: FreeGrid, b: ObjectBelief, clearance_m: float) -> NDArray[np.bool_]:
    """Cells whose centre lies within ``clearance_m`` [m] of a person's footprint.

    Args:
        grid: The navigator's grid.
        b: The believed person.
        clearance_m: The robot's radius and the navigator's hard margin [m].
    """
    a, c, r = body_segment(b)
    ax, ay = c[0] - a[0], c[1] - a[1]
    n2 = ax * ax + ay * ay
    gx = grid.xs[None, :] - a[0]
    gy = grid.ys[:, None] - a[1]
    u = np.clip((gx * ax + gy * ay) / n2, 0.0, 1.0) if n2 > 0 else np.zeros((1, 1))
    d = np.hypot(gx - u * ax, gy - u * ay)
    return np.asarray(d <= r + clearance_m, dtype=bool)


__all__ = ["STANDING_BODY_M", "body_cells", "body_segment", "on_body"]
