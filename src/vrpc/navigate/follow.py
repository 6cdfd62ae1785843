"""Geometry of following a polyline path: projections, the pursuit point, what is left of it.

Pure functions over a path (a list of points [m]) and the index of the segment the robot is on;
:class:`~vrpc.navigate.navigator.Navigator` keeps the path and the index.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vrpc.world.geometry import XY


def disk(r: int) -> NDArray[np.bool_]:
    """A ``(2r+1)²`` mask of the cells within ``r`` cells of the centre (a dilation kernel)."""
    y, x = np.mgrid[-r:r + 1, -r:r + 1]
    return np.asarray(x * x + y * y <= r * r + r)


def project(p: XY, a: XY, b: XY) -> XY:
    """The point of segment ``ab`` nearest to ``p``."""
    ax, ay = a
    bx, by = b
    vx, vy = bx - ax, by - ay
    L2 = vx * vx + vy * vy
    if L2 <= 1e-12:
        return a
    u = max(0.0, min(1.0, ((p[0] - ax) * vx + (p[1] - ay) * vy) / L2))
    return (ax + u * vx, ay + u * vy)


def point_segment_distance(p: XY, a: XY, b: XY) -> float:
    """Distance from ``p`` to segment ``ab`` [m]."""
    return math.dist(p, project(p, a, b))


def closest_segment(path: Sequence[XY], start: int, here: XY) -> tuple[int, float]:
    """The segment from ``start`` on nearest to ``here``: its index and distance [m]."""
    best_k, best_d = start, math.inf
    for k in range(start, len(path) - 1):
        d = point_segment_distance(here, path[k], path[k + 1])
        if d < best_d - 1e-9:
            best_k, best_d = k, d
    return best_k, best_d


def remaining_along(path: Sequence[XY], k: int, here: XY) -> float:
    """Path length from the projection of ``here`` on segment ``k`` to the end [m]."""
    b = path[k + 1] if k + 1 < len(path) else path[k]
    proj = project(here, path[k], b)
    return math.dist(proj, b) + sum(math.dist(path[i], path[i + 1])
                                    for i in range(k + 1, len(path) - 1))


def pursuit_point(path: Sequence[XY], k: int, here: XY, lookahead_m: float) -> XY:
    """The point ``lookahead_m`` along the path from ``here``'s projection on segment ``k``.

    The path's end when that is closer.
    """
    b = path[k + 1] if k + 1 < len(path) else path[k]
    cur = project(here, path[k], b)
    need = lookahead_m
    for i in range(k, len(path) - 1):
        end = path[i + 1]
        d = math.dist(cur, end)
        if d >= need:
            u = need / d if d > 0 else 0.0
            return (cur[0] + u * (end[0] - cur[0]), cur[1] + u * (end[1] - cur[1]))
        need -= d
        cur = end
    return path[-1]


def samples_ahead(path: Sequence[XY], k: int, here: XY, length_m: float,
                  step_m: float) -> list[XY]:
    """Points every ``step_m`` along the next ``length_m`` of the path [m].

    From ``here`` and its projection on segment ``k`` on.
    """
    if len(path) < 2:
        return [here]
    k = min(k, len(path) - 2)
    cur = project(here, path[k], path[k + 1])
    out = [here, cur]
    left = length_m
    for i in range(k, len(path) - 1):
        end = path[i + 1]
        d = math.dist(cur, end)
        use = min(d, left)
        n = max(1, int(use / step_m))
        for u in np.linspace(0.0, use / d if d > 0 else 0.0, n + 1)[1:]:
            out.append((cur[0] + float(u) * (end[0] - cur[0]),
                        cur[1] + float(u) * (end[1] - cur[1])))
        left -= d
        if left <= 0:
            break
        cur = end
    return out


def shortcut(grid: Any, free: NDArray[np.bool_], penalty: NDArray[np.float64],
             pts: list[XY], max_penalty: float) -> list[XY]:
    """A grid path shortened by line of sight over ``free`` cells costing at most ``max_penalty``.

    Each point is joined to the farthest later one whose straight line (sampled every half
    cell) stays on such cells.
    """
    def line_free(a: XY, b: XY) -> bool:
        n = max(2, int(math.dist(a, b) / (grid.res * 0.5)) + 1)
        for u in np.linspace(0.0, 1.0, n):
            i, j = grid.cell(a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]))
            if not free[i, j] or penalty[i, j] > max_penalty:
                return False
        return True

    if len(pts) <= 2:
        return pts
    out = [pts[0]]
    i = 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not line_free(pts[i], pts[j]):
            j = max(i + 1, (i + j) // 2) if j - i > 8 else j - 1
        out.append(pts[j])
        i = j
    return out


__all__ = [
    "closest_segment",
    "disk",
    "point_segment_distance",
    "project",
    "pursuit_point",
    "remaining_along",
    "samples_ahead",
    "shortcut",
]
