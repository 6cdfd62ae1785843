"""Obstacles in depth: points the camera sees above the floor where the map has nothing.

People the detector knows and the map's walls and furniture are handled elsewhere; what is left
(a box in a doorway, an unknown cart) reaches the navigator as occupied points that it keeps for
a short while (:meth:`vrpc.navigate.Navigator.set_seen_points`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.perceive.camera import camera_to_map, depth_to_points
from vrpc.robot import SensorFrame
from vrpc.world.worldmap import WorldMap


@dataclass(frozen=True)
class ObstacleConfig:
    """Which depth points are obstacles.

    Attributes:
        columns: About this many pixel columns are back-projected per row (the stride is the
            image width over it).
        range_m: Only points this close to the robot (horizontally) are kept [m].
        height_band_m: Heights above the floor (the map's terrain) that are obstacles: lower is
            floor noise, higher is overhead [m].
        map_margin_m: Points this close to the map's walls and furniture belong to them [m].
    """

    columns: int = 80
    range_m: float = 4.0
    height_band_m: tuple[float, float] = (0.12, 1.6)
    map_margin_m: float = 0.15


class DepthObstacles:
    """Depth frames → map-frame obstacle points ``(N, 2)`` [m].

    Args:
        world_map: The map the robot knows (floor heights, walls and furniture).
        config: Parameters.
    """

    def __init__(self, world_map: WorldMap, config: ObstacleConfig | None = None) -> None:
        self.map = world_map
        self.config = config or ObstacleConfig()
        self._map_clear = world_map.checker(self.config.map_margin_m)

    def points(self, frame: SensorFrame) -> NDArray[np.float64]:
        """The obstacle points of one frame (none without depth or camera pose)."""
        cfg = self.config
        if frame.depth is None or frame.camera_pose is None:
            return np.zeros((0, 2))
        stride = max(1, frame.intrinsics.width // cfg.columns)
        pts, _, _ = depth_to_points(frame.depth, frame.intrinsics, stride=stride)
        if len(pts) == 0:
            return np.zeros((0, 2))
        pm = camera_to_map(pts, frame.camera_pose)
        near = np.hypot(pm[:, 0] - frame.pose.x, pm[:, 1] - frame.pose.y) < cfg.range_m
        pm = pm[near]
        floor = np.zeros(len(pm))
        for st in self.map.terrain:
            x0, y0, x1, y1 = st.shape.bounds
            inside = (pm[:, 0] >= x0) & (pm[:, 0] <= x1) & (pm[:, 1] >= y0) & (pm[:, 1] <= y1)
            if inside.any():
                floor[inside] = st.heights_at(pm[inside, :2])
        h = pm[:, 2] - floor
        lo, hi = cfg.height_band_m
        xy = pm[(h > lo) & (h < hi), :2]
        if len(xy) == 0:
            return np.asarray(xy, dtype=float)
        return np.asarray(xy[self._map_clear.points_free(xy)], dtype=float)


__all__ = ["DepthObstacles", "ObstacleConfig"]
