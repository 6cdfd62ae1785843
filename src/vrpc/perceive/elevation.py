"""The elevation map: ground height from the prior map's terrain, then the depth camera.

:class:`ElevationMap` is the ``terrain`` height map that the A1's
:class:`~vrpc.control.locomotion.LocomotionController` asks for the ground height under its hips and
at each foothold. It answers, in order:

1. inside a terrain patch of the prior map (:attr:`WorldMap.terrain`, e.g. a flight of stairs):
   the map's height (:meth:`Stairs.height_at`);
2. elsewhere, where the map says nothing about the ground, the height the depth camera measured
   there, when a cell of the elevation grid was seen (a rolling grid around the robot, kept from
   frame to frame so that the ground under the feet, out of the camera's view, is remembered);
3. otherwise the floor, ``0``.

The elevation grid keeps per cell the highest depth point of the last frame that saw the cell,
among points up to ``max_step_m`` above the ground under the robot; higher points are walls,
furniture or people, not ground to step on (the navigator keeps the robot away from them). A cell
whose points spread over more than ``max_spread_m`` in height is a vertical face (the foot of a
wall, a person's leg), not a tread, and is left as it was; so are cells at the map's walls and
furniture. Cells whose height is within
``floor_band_m`` of 0 are stored as floor (depth noise on a flat floor does not bend footholds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray

from vrpc.robot import CameraIntrinsics
from vrpc.world.terrain import Stairs
from vrpc.world.worldmap import WorldMap

FArray = NDArray[np.float64]


@dataclass(frozen=True)
class ElevationConfig:
    """The depth camera's elevation grid.

    Attributes:
        cell_m: Cell size [m].
        size_m: Side of the square grid centred on the robot [m].
        max_step_m: Highest point kept as ground, above the ground under the robot [m].
        max_spread_m: Largest height spread of a cell's points for it to be a tread [m].
        wall_margin_m: Cells this close to the map's walls and furniture are not updated (their
            faces' feet are no ground to step on) [m].
        floor_band_m: Heights within this band of 0 count as floor [m].
        max_range_m: Depth farther than this is not used [m] (far points are sparse and noisy).
        stride: Pixel stride of the back-projection.
        min_points: Points a cell needs in one frame to be updated.
    """

    cell_m: float = 0.05
    size_m: float = 8.0
    max_step_m: float = 0.30
    max_spread_m: float = 0.10
    wall_margin_m: float = 0.06
    floor_band_m: float = 0.025
    max_range_m: float = 4.0
    stride: int = 2
    min_points: int = 2


class ElevationMap:
    """A height map ``h(x, y)`` [m] from the prior map's terrain and the depth camera.

    Args:
        world_map: The prior map (its terrain patches).
        config: The elevation grid's settings.
        use_depth: ``False`` answers from the prior map alone.

    Attributes:
        depth_updates: Depth frames folded into the grid so far.
    """

    def __init__(self, world_map: WorldMap, config: ElevationConfig | None = None,
                 use_depth: bool = True) -> None:
        self.map = world_map
        self.config = config or ElevationConfig()
        self.use_depth = use_depth
        self._patches = [_Patch(t) for t in world_map.terrain]
        self._free = world_map.checker(self.config.wall_margin_m)
        n = max(2, math.ceil(self.config.size_m / self.config.cell_m))
        self._n = n
        self._grid = np.full((n, n), np.nan)
        self._origin = np.array([-0.5 * n * self.config.cell_m] * 2)
        self.depth_updates = 0

    def __call__(self, x: float, y: float) -> float:
        """The ground height at ``(x, y)`` [m]."""
        for patch in self._patches:
            h = patch.height(x, y)
            if h is not None:
                return h
        if self.use_depth and self.depth_updates:
            c = self.config.cell_m
            i = math.floor((x - self._origin[0]) / c)
            j = math.floor((y - self._origin[1]) / c)
            if 0 <= i < self._n and 0 <= j < self._n:
                v = self._grid[i, j]
                if v == v:  # not nan
                    return float(v)
        return 0.0

    def prior_silent(self, x: float, y: float) -> bool:
        """Whether the prior map has no terrain patch at ``(x, y)``."""
        return all(p.height(x, y) is None for p in self._patches)

    def recentre(self, x: float, y: float) -> None:
        """Move the grid to be centred near ``(x, y)`` [m], keeping the cells both grids share."""
        c, n = self.config.cell_m, self._n
        want = np.floor((np.array([x, y]) - 0.5 * n * c) / c) * c
        shift = np.round((want - self._origin) / c).astype(int)
        if abs(shift[0]) < n // 8 and abs(shift[1]) < n // 8:
            return
        new = np.full((n, n), np.nan)
        si, sj = int(shift[0]), int(shift[1])
        src_i = slice(max(0, si), min(n, n + si))
        dst_i = slice(max(0, -si), min(n, n - si))
        src_j = slice(max(0, sj), min(n, n + sj))
        dst_j = slice(max(0, -sj), min(n, n - sj))
        if abs(si) < n and abs(sj) < n:
            new[dst_i, dst_j] = self._grid[src_i, src_j]
        self._grid = new
        self._origin = self._origin + shift * c

    def update(self, depth: NDArray[np.floating], intrinsics: CameraIntrinsics,
               camera_pose: FArray, robot_xy: tuple[float, float]) -> int:
        """Fold one depth frame into the grid; the number of cells updated.

        Args:
            depth: H×W depth along the optical axis [m], ``nan`` where invalid.
            intrinsics: The camera's intrinsics.
            camera_pose: Map ← camera (OpenCV axes).
            robot_xy: The robot's position, to recentre the grid [m].
        """
        cfg = self.config
        self.recentre(*robot_xy)
        s = max(1, cfg.stride)
        d = np.asarray(depth[::s, ::s], dtype=np.float64)
        h, w = d.shape
        v, u = np.mgrid[0:h, 0:w]
        u = (u * s + 0.5 * s - intrinsics.cx) / intrinsics.fx
        v = (v * s + 0.5 * s - intrinsics.cy) / intrinsics.fy
        ok = np.isfinite(d) & (d < cfg.max_range_m)
        if not ok.any():
            return 0
        z = d[ok]
        pc = np.stack([u[ok] * z, v[ok] * z, z], axis=1)
        pm = pc @ camera_pose[:3, :3].T + camera_pose[:3, 3]
        keep = pm[:, 2] <= self(*robot_xy) + cfg.max_step_m
        pm = pm[keep]
        if len(pm) == 0:
            return 0
        c, n = cfg.cell_m, self._n
        ij = np.floor((pm[:, :2] - self._origin) / c).astype(np.int64)
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < n) & (ij[:, 1] >= 0) & (ij[:, 1] < n)
        ij, zz = ij[inside], pm[inside, 2]
        if len(zz) == 0:
            return 0
        flat = ij[:, 0] * n + ij[:, 1]
        counts = np.bincount(flat, minlength=n * n)
        top = np.full(n * n, -np.inf)
        low = np.full(n * n, np.inf)
        np.maximum.at(top, flat, zz)
        np.minimum.at(low, flat, zz)
        cells = np.flatnonzero((counts >= cfg.min_points) & (top - low <= cfg.max_spread_m))
        if len(cells):
            centres = (np.stack([cells // n, cells % n], axis=1) + 0.5) * c + self._origin
            cells = cells[self._free.points_free(centres)]
        vals = top[cells]
        vals = np.where(np.abs(vals) < cfg.floor_band_m, 0.0, np.maximum(vals, 0.0))
        g = self._grid.reshape(-1)
        g[cells] = vals
        self.depth_updates += 1
        return len(cells)

    def grid(self) -> tuple[FArray, FArray]:
        """The elevation grid (``nan`` where unseen) and its lower-left corner [m]."""
        return self._grid.copy(), self._origin.copy()


class _Patch:
    """A terrain patch with its polygon, bounds and treads precomputed (fast point queries)."""

    def __init__(self, stairs: Stairs) -> None:
        self.shape = stairs.shape
        shapely.prepare(self.shape)
        self.bounds = self.shape.bounds
        self.direction = (float(stairs.direction[0]), float(stairs.direction[1]))
        self.s0 = stairs._extent()[0]
        self.run = stairs.run
        self.heights = [float(h) for h in stairs.tread_heights()]

    def height(self, x: float, y: float) -> float | None:
        """The tread height at ``(x, y)`` [m], or ``None`` outside the patch."""
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= x <= x1 and y0 <= y <= y1) or not shapely.intersects_xy(self.shape, x, y):
            return None
        s = x * self.direction[0] + y * self.direction[1]
        i = int((s - self.s0) / self.run)
        return self.heights[min(max(i, 0), len(self.heights) - 1)]


__all__ = ["ElevationConfig", "ElevationMap"]
