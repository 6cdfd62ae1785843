"""Terrain patches on an otherwise flat floor at z = 0: flights of stairs.

A :class:`Stairs` patch is a rectangle whose treads run across ``direction``. With the default
``profile="up_down"`` the rectangle's length along ``direction`` is cut into ``2·steps + 1`` treads
of equal run: ``steps`` treads rising by ``rise`` each, a landing, and ``steps`` treads falling back
to the floor, so the floor on both sides stays at z = 0. With ``profile="up"`` the rectangle holds
``steps`` rising treads and ends at a raised edge (for stairs that end at a wall or platform).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon

from vrpc.world.geometry import XY

StairsProfile = Literal["up_down", "up"]


@dataclass(frozen=True)
class Stairs:
    """A flight of stairs.

    Attributes:
        polygon: The rectangle's corners [m].
        steps: Number of rising steps.
        rise: Height of each step [m].
        direction: Unit vector of ascent in the map plane.
        profile: ``"up_down"`` (rise, landing, fall) or ``"up"`` (rise only).
    """

    polygon: tuple[XY, ...]
    steps: int
    rise: float
    direction: XY
    profile: StairsProfile = "up_down"

    @cached_property
    def shape(self) -> Polygon:
        """The footprint as a shapely polygon (built once)."""
        return Polygon(self.polygon)

    @property
    def treads(self) -> int:
        """Number of treads (constant-height strips) in the patch."""
        return 2 * self.steps + 1 if self.profile == "up_down" else self.steps

    def _extent(self) -> tuple[float, float]:
        """The patch's range ``(s_min, s_max)`` of the coordinate along ``direction`` [m]."""
        d = np.asarray(self.direction)
        s = [float(np.dot(p, d)) for p in self.polygon]
        return min(s), max(s)

    def _axes(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Unit vectors along ``direction`` and across it (to its left)."""
        d = np.asarray(self.direction, dtype=float)
        return d, np.array([-d[1], d[0]])

    def _across(self) -> tuple[float, float]:
        """The patch's range of the coordinate across ``direction`` [m] (its two sides)."""
        _, n = self._axes()
        t = [float(np.dot(p, n)) for p in self.polygon]
        return min(t), max(t)

    @property
    def run(self) -> float:
        """Depth of one tread along ``direction`` [m]."""
        s0, s1 = self._extent()
        return (s1 - s0) / self.treads

    def tread_heights(self) -> list[float]:
        """Height of each tread in ascent order [m]."""
        up = [self.rise * (i + 1) for i in range(self.steps)]
        if self.profile == "up":
            return up
        return [*up, self.rise * self.steps, *reversed(up)]

    def tread_boxes(self) -> list[tuple[XY, XY, float, float]]:
        """Each tread as ``(center, size, yaw, height)`` for building solid steps.

        ``size`` is (run along direction, width across it) [m]; ``yaw`` is the direction's angle.
        """
        d, n = self._axes()
        s0, s1 = self._extent()
        t0, t1 = self._across()
        run = (s1 - s0) / self.treads
        yaw = math.atan2(d[1], d[0])
        out = []
        for i, h in enumerate(self.tread_heights()):
            sc = s0 + (i + 0.5) * run
            tc = 0.5 * (t0 + t1)
            c = sc * d + tc * n
            out.append(((float(c[0]), float(c[1])), (run, t1 - t0), yaw, h))
        return out

    def ledges(self) -> list[tuple[XY, XY]]:
        """The flight's open sides where they are more than one step high: segments [m].

        Along each side (the edges parallel to ``direction``), the stretch of the treads above
        the first rise: stepping off there is a drop of two steps or more. The ends are how
        a flight is walked on and off, and are not ledges.
        """
        d, n = self._axes()
        s0, _ = self._extent()
        high = [i for i, h in enumerate(self.tread_heights()) if h > self.rise + 1e-9]
        if not high:
            return []
        a, b = s0 + min(high) * self.run, s0 + (max(high) + 1) * self.run
        out = []
        for side in self._across():
            p, q = a * d + side * n, b * d + side * n
            out.append(((float(p[0]), float(p[1])), (float(q[0]), float(q[1]))))
        return out

    def height_at(self, x: float, y: float) -> float:
        """Floor height at ``(x, y)`` [m]; 0 outside the patch."""
        if not self.shape.covers(Point(x, y)):
            return 0.0
        s0, _ = self._extent()
        s = x * self.direction[0] + y * self.direction[1]
        i = int((s - s0) / self.run)
        heights = self.tread_heights()
        return heights[min(max(i, 0), len(heights) - 1)]

    def heights_at(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """Vectorised :meth:`height_at` over an N×2 array [m] (the same numbers)."""
        pts = np.atleast_2d(np.asarray(xy, dtype=np.float64))
        out = np.zeros(len(pts))
        if len(pts) == 0:
            return out
        inside = np.asarray(shapely.intersects_xy(self.shape, pts[:, 0], pts[:, 1]), dtype=bool)
        if inside.any():
            s0, _ = self._extent()
            s = pts[inside, 0] * self.direction[0] + pts[inside, 1] * self.direction[1]
            i = np.clip(((s - s0) / self.run).astype(int), 0, self.treads - 1)
            out[inside] = np.asarray(self.tread_heights(), dtype=np.float64)[i]
        return out
