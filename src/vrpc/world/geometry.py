"""Planar geometry of a map on shapely: walls, furniture, inflation, collision queries.

All coordinates are in the map frame [m]. Walls are polylines with a thickness; a gap between two
polylines is a doorway. Obstacles are inflated by the robot's radius for planning, so a path whose
segments stay in the inflated free space keeps the robot's footprint clear of every obstacle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.prepared import PreparedGeometry, prep

XY = tuple[float, float]


@dataclass(frozen=True)
class Wall:
    """A wall: a polyline extruded to a thickness and height.

    Attributes:
        points: The polyline's vertices [m], at least two.
        thickness: Full thickness [m].
        height: Height above the floor [m].
    """

    points: tuple[XY, ...]
    thickness: float = 0.15
    height: float = 2.5

    def polygon(self) -> Polygon:
        """The wall's footprint (mitred joints, flat ends so doorway widths stay as drawn)."""
        line = LineString(self.points)
        return line.buffer(self.thickness / 2.0, cap_style="flat", join_style="mitre")

    def segments(self) -> list[tuple[XY, XY]]:
        """The polyline's segments as point pairs."""
        return list(zip(self.points[:-1], self.points[1:], strict=True))


@dataclass(frozen=True)
class Furniture:
    """A box of furniture standing on the floor.

    Attributes:
        center: Centre of the footprint [m].
        size: Footprint size along the box's own x and y axes [m].
        height: Height [m].
        yaw: Rotation of the box about z [rad].
    """

    center: XY
    size: XY
    height: float = 0.8
    yaw: float = 0.0

    def polygon(self) -> Polygon:
        """The footprint as a polygon."""
        return box_polygon(self.center, self.size, self.yaw)


def box_polygon(center: XY, size: XY, yaw: float = 0.0) -> Polygon:
    """A rotated rectangle with the given centre, full size and yaw."""
    hx, hy = size[0] / 2.0, size[1] / 2.0
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
    return Polygon([(center[0] + c * x - s * y, center[1] + s * x + c * y) for x, y in corners])


class CollisionChecker:
    """Fast point and segment queries against obstacles inflated by a radius.

    Args:
        obstacles: The obstacle footprints.
        bounds: The map rectangle ``(xmin, ymin, xmax, ymax)``; leaving it counts as a collision.
        radius: Inflation radius [m] (the robot's footprint radius).
    """

    def __init__(
        self,
        obstacles: Sequence[BaseGeometry],
        bounds: tuple[float, float, float, float],
        radius: float,
    ) -> None:
        self.radius = float(radius)
        self.bounds = bounds
        xmin, ymin, xmax, ymax = bounds
        union = shapely.union_all(list(obstacles)) if obstacles else Polygon()
        # the buffer's polygonal arcs circumscribe the true round inflation, so a point outside
        # ``inflated`` is at least ``radius`` from every obstacle (conservative by < 0.05 %)
        self.inflated: BaseGeometry = (union.buffer(radius / math.cos(math.pi / 64), quad_segs=16)
                                       if radius > 0 else union)
        inner = shapely.box(xmin + radius, ymin + radius, xmax - radius, ymax - radius)
        self.free: BaseGeometry = inner.difference(self.inflated)
        self._prep_inflated: PreparedGeometry = prep(self.inflated)
        self._prep_free: PreparedGeometry = prep(self.free)
        shapely.prepare(self.inflated)
        self._inner = (xmin + radius, ymin + radius, xmax - radius, ymax - radius)

    def point_free(self, x: float, y: float) -> bool:
        """Whether the robot's centre may be at ``(x, y)``."""
        x0, y0, x1, y1 = self._inner
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return False
        return not bool(shapely.contains_xy(self.inflated, x, y))

    def points_free(self, xy: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Vectorised :meth:`point_free` over an N×2 array."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        x0, y0, x1, y1 = self._inner
        inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
        hit = shapely.contains_xy(self.inflated, xy[:, 0], xy[:, 1])
        return np.asarray(inside & ~hit)

    def segment_free(self, a: XY, b: XY) -> bool:
        """Whether the straight move from ``a`` to ``b`` keeps the robot clear of obstacles."""
        if a == b:
            return self.point_free(*a)
        if not (self.point_free(*a) and self.point_free(*b)):
            return False
        return not bool(shapely.intersects(self.inflated, shapely.linestrings([a, b])))

    def clearance(self, x: float, y: float) -> float:
        """Distance from ``(x, y)`` to the nearest inflated obstacle or map edge [m] (0 inside)."""
        if not self.point_free(x, y):
            return 0.0
        p = Point(x, y)
        x0, y0, x1, y1 = self._inner
        edge = min(x - x0, x1 - x, y - y0, y1 - y)
        if self.inflated.is_empty:
            return edge
        return min(edge, float(self.inflated.distance(p)))


def polygon_from_points(points: Sequence[Sequence[float]]) -> Polygon:
    """A valid polygon from a vertex list (closing point optional)."""
    return Polygon([(float(p[0]), float(p[1])) for p in points])
