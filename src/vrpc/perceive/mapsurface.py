"""Which 3-D points lie on the known map's walls and furniture.

A detection whose points are mostly the map's own surfaces (a box drawn on a wall, a table or the
far side of a doorway) is no object: the pipeline drops it (reason ``on_map``) before it can become
a track. Walls count at any height; a piece of furniture only up to its height (a can standing on
a counter is above it).
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray

from vrpc.world.worldmap import WorldMap

FloatArray = NDArray[np.float64]


class MapSurfaces:
    """Point tests against the map's walls and furniture, grown by a margin.

    Args:
        world_map: The map the robot knows.
        margin_m: Points this close to a wall or a piece of furniture belong to it [m].
    """

    def __init__(self, world_map: WorldMap, margin_m: float = 0.1) -> None:
        self.margin_m = float(margin_m)
        walls = [w.polygon() for w in world_map.walls]
        self._walls = (shapely.union_all(walls).buffer(self.margin_m) if walls else None)
        if self._walls is not None:
            shapely.prepare(self._walls)
        self._furniture = []
        for f in world_map.furniture:
            poly = f.polygon().buffer(self.margin_m)
            shapely.prepare(poly)
            self._furniture.append((poly, float(f.height) + self.margin_m))

    def on_map(self, points: FloatArray) -> NDArray[np.bool_]:
        """For N×3 map-frame points [m], whether each lies on a wall or a piece of furniture."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.zeros(len(pts), dtype=bool)
        if len(pts) == 0:
            return out
        if self._walls is not None:
            out |= shapely.contains_xy(self._walls, pts[:, 0], pts[:, 1])
        for poly, top in self._furniture:
            low = ~out & (pts[:, 2] <= top)
            if low.any():
                out[low] = shapely.contains_xy(poly, pts[low, 0], pts[low, 1])
        return out

    def fraction(self, points: FloatArray) -> float:
        """The fraction of the points that lie on the map (0 for no points)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        return float(self.on_map(pts).mean()) if len(pts) else 0.0


__all__ = ["MapSurfaces"]
