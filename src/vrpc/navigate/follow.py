"""Geometry of following a polyline path: projections, the pursuit point, what is left of it.

Pure functions over a path (a list of points [m]) and the index of the segment the robot is on;
:class:`~vrpc.navigate.navigator.Navigator` keeps the path and the index.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from vrpc.robot import Pose2D, Twist
from vrpc.world.geometry import XY

if TYPE_CHECKING:
    from vrpc.navigate.types import NavConfig


def disk(r: int) -> NDArray[np.bool_]:
    """A ``(2r+1)²`` mask of the cells within ``r`` cells of the centre (a dilation kernel)."""
    y, x = np.mgrid[-r:r + 1, -r:r + 1]
    return np.asarray(x * x + y * y <= r * r + r)


def clearance_of(free: NDArray[np.bool_], res: float) -> NDArray[np.float64]:
    """Distance from each free cell's centre to the nearest shut cell's edge [m] (0 if shut)."""
    if free.all():
        return np.full(free.shape, np.inf)
    d = (ndimage.distance_transform_edt(free) - 0.5) * res
    return np.asarray(np.maximum(d, 0.0), dtype=np.float64)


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


def densify(points: NDArray[np.float64], step_m: float) -> NDArray[np.float64]:
    """A polyline ``(N, 2)`` [m] resampled about every ``step_m`` [m] along each segment.

    A segment of length ``d`` is cut into ``max(1, floor(d / step_m))`` equal pieces (each
    shorter than ``2·step_m``), its end included: the points ``a + u·(b − a)`` for ``u`` in
    ``np.linspace(0, 1, n)[1:]``, computed for all segments at once.
    """
    if len(points) < 2:
        return points
    a, b = points[:-1], points[1:]
    n = np.array([max(2, int(math.dist(p, q) / step_m) + 1) for p, q in zip(a, b, strict=True)])
    per = n - 1  # new points per segment
    seg = np.repeat(np.arange(len(per)), per)
    first = np.repeat(np.cumsum(per) - per, per)
    k = (np.arange(len(seg)) - first + 1).astype(float)
    u = k * np.repeat(1.0 / per, per)  # as linspace: i · (1 / (n − 1)), the end exactly 1
    u[np.cumsum(per) - 1] = 1.0
    return np.concatenate([points[:1], a[seg] + u[:, None] * (b - a)[seg]])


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


def pursuit_twist(pose: Pose2D, target: XY, remaining: float, tight: bool, speed_limit: float,
                  people: Sequence[Any], cfg: NavConfig) -> Twist:
    """The pure-pursuit twist toward the look-ahead point ``target`` [m, m/s].

    Args:
        pose: The robot's pose.
        target: The look-ahead point on the path [m].
        remaining: Path left to its end [m] (the robot slows down for it).
        tight: In a tight place: slower, and turning in place past ``tight_turn_rad``.
        speed_limit: Largest forward speed allowed (gait limit) [m/s].
        people: The people's discs (``position``, ``radius``, ``keep_m``, ``kind``,
            ``moving``): within ``slow_radius_m`` of a keep-out the speed is scaled down, to a
            quarter. A lying, still person (a sleeping patient) does not step toward the robot,
            and the gait near one is already the quiet walk: only inside its keep-out (where a
            target's gives way to reach) is the speed scaled, from the walk's down to a quarter
            ``slow_radius_m`` inside it.
        cfg: Navigation parameters.
    """
    dx, dy = pose.to_body(*target)
    heading_err = math.atan2(dy, dx)
    wz = float(np.clip(2.0 * heading_err, -cfg.max_yaw_rate, cfg.max_yaw_rate))
    speed = min(speed_limit, cfg.tight_speed_mps) if tight else speed_limit
    for p in people:
        gap = math.dist(pose.xy, p.position) - (p.keep_m if p.keep_m is not None else p.radius)
        if p.sleeper:
            share = 1.0 + gap / cfg.slow_radius_m if gap < 0.0 else 1.0
        else:
            share = gap / cfg.slow_radius_m
        if share < 1.0:
            speed = min(speed, speed_limit * max(0.25, share))
    speed = min(speed, 0.8 * remaining + 0.1)
    if abs(heading_err) > (cfg.tight_turn_rad if tight else cfg.turn_in_place_rad):
        vx = 0.0
    else:
        vx = speed * max(0.0, math.cos(heading_err))
    return Twist(vx, 0.0, wz)


__all__ = [
    "clearance_of",
    "closest_segment",
    "disk",
    "point_segment_distance",
    "project",
    "pursuit_point",
    "pursuit_twist",
    "remaining_along",
    "samples_ahead",
    "shortcut",
]
