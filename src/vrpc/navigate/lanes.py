"""Predicting a pacer along its lane: the walk turns round at the lane's ends.

A person seen walking to and fro has a *lane* (:attr:`~vrpc.world.knowledge.ObjectBelief.lane`,
the ends of its last walk between turnarounds). A constant-velocity prediction runs straight
through a turnaround; :func:`on_lane` reflects it at the lane's ends instead, and
:func:`lane_points` covers the whole lane (where a pacer out of view may be).
"""

from __future__ import annotations

import math

from vrpc.world.geometry import XY


def on_lane(lane: tuple[XY, XY], position: XY, velocity: XY, dt: float) -> tuple[XY, XY]:
    """Where a pacer at ``position`` walking at ``velocity`` is after ``dt``, and its velocity.

    The walk is projected on the lane's line and reflected at its ends (the pacer turns
    round there) [m, m/s, s]. A lane of zero length gives its end, standing.
    """
    (ax, ay), (bx, by) = lane
    length = math.hypot(bx - ax, by - ay)
    if length <= 1e-9:
        return (ax, ay), (0.0, 0.0)
    ux, uy = (bx - ax) / length, (by - ay) / length
    s0 = min(max((position[0] - ax) * ux + (position[1] - ay) * uy, 0.0), length)
    vs = velocity[0] * ux + velocity[1] * uy
    s = (s0 + vs * dt) % (2.0 * length)
    sign = 1.0
    if s > length:  # on the way back
        s, sign = 2.0 * length - s, -1.0
    return (ax + ux * s, ay + uy * s), (sign * vs * ux, sign * vs * uy)


def on_lane_now(lane: tuple[XY, XY], position: XY, tolerance_m: float = 0.3) -> bool:
    """Whether ``position`` is on the lane, within ``tolerance_m`` of the segment [m].

    A pacer seen beyond its lane's end (or off its line) has left the lane it paced: the
    lane no longer says where it goes, and projecting it back onto the lane would put the
    prediction where it was, not where it is.
    """
    (ax, ay), (bx, by) = lane
    length = math.hypot(bx - ax, by - ay)
    if length <= 1e-9:
        return math.dist(position, (ax, ay)) <= tolerance_m
    ux, uy = (bx - ax) / length, (by - ay) / length
    s = (position[0] - ax) * ux + (position[1] - ay) * uy
    off = abs(-(position[0] - ax) * uy + (position[1] - ay) * ux)
    return -tolerance_m <= s <= length + tolerance_m and off <= tolerance_m


def lane_points(lane: tuple[XY, XY], step_m: float) -> list[XY]:
    """Points along the lane from end to end, at most ``step_m`` [m] apart (both ends)."""
    (ax, ay), (bx, by) = lane
    n = max(1, math.ceil(math.hypot(bx - ax, by - ay) / max(step_m, 1e-3)))
    return [(ax + (bx - ax) * k / n, ay + (by - ay) * k / n) for k in range(n + 1)]


__all__ = ["lane_points", "on_lane", "on_lane_now"]
