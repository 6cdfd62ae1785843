"""Obstacles in depth: what the camera sees above the floor off the map, and where it sees through.

People the detector knows and the map's walls and furniture are handled elsewhere; what is left
(a box in a doorway, an unknown cart) reaches the navigator as evidence that it fuses over frames
(:class:`vrpc.navigate.occupancy.OccupancyGrid`): per frame, the *hits* (points in the obstacle
height band, farther from the map's walls and furniture than the noise can explain) and the
*free* samples along every ray up to shortly before its end (the camera saw through those places at
those heights). One frame's outliers are few hits among many rays that pass the same place, so
they never close a corridor; a real obstacle stops the rays that reach it, frame after frame.

Noise awareness: given the depth's relative noise ``σ`` (what :class:`~vrpc.perceive.denoise.
DepthFilter` estimates from the images and leaves after filtering), a point within
``map_margin_m + k σ d`` of the map's walls and furniture (``d`` its range) is the map's, and a
ray's free samples stop ``max(free_margin_m, k σ d)`` before its end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy import ndimage

from vrpc.perceive.camera import camera_to_map, depth_to_points
from vrpc.robot import SensorFrame
from vrpc.world.worldmap import WorldMap

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ObstacleConfig:
    """Which depth points are obstacles, and where the rays saw through.

    Attributes:
        columns: About this many pixel columns are back-projected per row (the stride, the image
            width over it, applies to rows too).
        range_m: Only points this close to the robot (horizontally) are obstacles, and rays are
            followed this far [m].
        height_band_m: Heights above the floor (the map's terrain) that are obstacles: lower is
            floor noise, higher is overhead [m].
        map_margin_m: Points this close to the map's walls and furniture belong to them [m] ...
        noise_sigmas: ... plus this many standard deviations of the depth noise at the point's
            range; a ray's free samples stop as many before its end.
        free_margin_m: The least gap between a ray's end and its last free sample [m].
        free_step_m: Spacing of the free samples along a ray (horizontally) [m].
        map_raster_m: Resolution of the distance-to-map raster [m].
    """

    columns: int = 80
    range_m: float = 4.0
    height_band_m: tuple[float, float] = (0.12, 1.6)
    map_margin_m: float = 0.15
    noise_sigmas: float = 3.0
    free_margin_m: float = 0.2
    free_step_m: float = 0.1
    map_raster_m: float = 0.05


@dataclass(frozen=True, eq=False)
class DepthEvidence:
    """One depth frame's obstacle evidence in the map frame.

    Attributes:
        hit_xy: N×2 obstacle points [m].
        hit_z: Their heights above the floor [m].
        free_xy: K×2 places the rays passed through [m] ...
        free_z: ... at these heights above the floor [m] (within the obstacle band).
        noise_rel: The relative depth noise allowed for (standard deviation over depth).
    """

    hit_xy: FloatArray
    hit_z: FloatArray
    free_xy: FloatArray
    free_z: FloatArray
    noise_rel: float


class DepthObstacles:
    """Depth frames → obstacle points and see-through evidence in the map frame.

    Args:
        world_map: The map the robot knows (floor heights, walls and furniture).
        config: Parameters.
    """

    def __init__(self, world_map: WorldMap, config: ObstacleConfig | None = None) -> None:
        self.map = world_map
        self.config = config or ObstacleConfig()
        self._map_distance, self._raster = self._distance_raster(world_map)

    def _distance_raster(self, world_map: WorldMap) -> tuple[NDArray[np.float32], float]:
        """Distance from each raster cell to the nearest wall or furniture [m], and the cell."""
        w, h = world_map.size
        res = max(self.config.map_raster_m, max(w, h) / 2000.0)
        nx, ny = max(1, math.ceil(w / res)), max(1, math.ceil(h / res))
        obstacles = world_map.obstacles
        if not obstacles:
            return np.full((ny, nx), np.inf, dtype=np.float32), res
        union = shapely.union_all(list(obstacles))
        xs = (np.arange(nx) + 0.5) * res
        ys = (np.arange(ny) + 0.5) * res
        gx, gy = np.meshgrid(xs, ys)
        inside = shapely.contains_xy(union, gx.ravel(), gy.ravel()).reshape(ny, nx)
        if not inside.any():
            return np.full((ny, nx), np.inf, dtype=np.float32), res
        dist = ndimage.distance_transform_edt(~inside) * res
        return np.asarray(np.maximum(dist - 0.5 * res, 0.0), dtype=np.float32), res

    def map_distance(self, xy: FloatArray) -> FloatArray:
        """Distance from each of N×2 points to the map's walls and furniture [m] (raster)."""
        ny, nx = self._map_distance.shape
        j = np.clip((xy[:, 0] / self._raster).astype(int), 0, nx - 1)
        i = np.clip((xy[:, 1] / self._raster).astype(int), 0, ny - 1)
        return np.asarray(self._map_distance[i, j], dtype=np.float64)

    def evidence(self, frame: SensorFrame, noise_rel: float = 0.0) -> DepthEvidence | None:
        """The obstacle hits and see-through samples of one frame (``None`` without depth).

        Args:
            frame: The frame.
            noise_rel: The relative depth noise of its depth image (standard deviation over
                depth), widening the margins.
        """
        cfg = self.config
        if frame.depth is None or frame.camera_pose is None or frame.dropped:
            return None
        sigma = max(0.0, float(noise_rel))
        stride = max(1, frame.intrinsics.width // cfg.columns)
        pts, _, _ = depth_to_points(frame.depth, frame.intrinsics, stride=stride)
        empty = np.zeros((0, 2))
        if len(pts) == 0:
            return DepthEvidence(empty, np.zeros(0), empty, np.zeros(0), sigma)
        pm = camera_to_map(pts, frame.camera_pose)
        cam = np.asarray(frame.camera_pose[:3, 3], dtype=float)
        rel = pm - cam
        horiz = np.hypot(rel[:, 0], rel[:, 1])
        rng3 = np.linalg.norm(rel, axis=1)
        noise_m = cfg.noise_sigmas * sigma * rng3
        lo, hi = cfg.height_band_m
        # hits: near, in the band, and farther from the map than the noise explains
        h = pm[:, 2] - self.map.heights_at(pm[:, :2])
        w, hgt = self.map.size
        m = cfg.map_margin_m
        cand = ((horiz < cfg.range_m) & (h > lo) & (h < hi) & (pm[:, 0] > m) & (pm[:, 1] > m)
                & (pm[:, 0] < w - m) & (pm[:, 1] < hgt - m))
        if cand.any():
            far = self.map_distance(pm[cand, :2]) > cfg.map_margin_m + noise_m[cand]
            cand[np.flatnonzero(cand)[~far]] = False
        hit_xy, hit_z = pm[cand, :2], h[cand]
        # free samples along each ray, within the height band, up to a noise margin before its
        # end and within range: s in [s0, s1] along the horizontal projection
        stop = np.minimum(horiz - np.maximum(cfg.free_margin_m, noise_m), cfg.range_m)
        slope = rel[:, 2] / np.maximum(horiz, 1e-9)  # height change per metre [m/m]
        floor_at_cam = float(self.map.heights_at(cam[None, :2])[0])
        z0 = cam[2] - floor_at_cam
        with np.errstate(divide="ignore", invalid="ignore"):
            s_lo = np.where(slope != 0, (lo - z0) / slope, np.where(z0 > lo, -np.inf, np.inf))
            s_hi = np.where(slope != 0, (hi - z0) / slope, np.where(z0 < hi, np.inf, -np.inf))
        s0 = np.maximum(np.minimum(s_lo, s_hi), cfg.free_step_m)
        s1 = np.minimum(np.maximum(s_lo, s_hi), stop)
        if self.map.terrain:  # heights follow the stairs: sample the whole ray, filter below
            s0 = np.full(len(rel), cfg.free_step_m)
            s1 = stop
        step = cfg.free_step_m
        n = np.where(s1 >= s0, np.floor((s1 - s0) / step).astype(np.int64) + 1, 0)
        total = int(n.sum())
        if total == 0:
            return DepthEvidence(hit_xy, hit_z, empty, np.zeros(0), sigma)
        # per-ray values repeated per sample: np.repeat and compress, not fancy indexing
        # (an order of magnitude faster on 10⁵ rows)
        first = np.repeat(np.cumsum(n) - n, n)
        s = np.repeat(s0, n) + (np.arange(total) - first) * step
        f = s / np.repeat(np.maximum(horiz, 1e-9), n)
        fxy = np.repeat(np.ascontiguousarray(rel[:, :2]), n, axis=0)  # cam + f·rel, in place
        fxy *= f[:, None]
        fxy += cam[None, :2]
        floor = self.map.heights_at(fxy) if self.map.terrain else floor_at_cam
        fz = cam[2] + f * np.repeat(rel[:, 2], n) - floor
        band = (fz > lo) & (fz < hi)
        if band.all():  # without stairs the samples lie in the band by construction
            return DepthEvidence(hit_xy, hit_z, fxy, fz, sigma)
        return DepthEvidence(hit_xy, hit_z, fxy.compress(band, axis=0), fz[band], sigma)

    def points(self, frame: SensorFrame) -> FloatArray:
        """The obstacle points of one frame (none without depth or camera pose)."""
        ev = self.evidence(frame)
        return ev.hit_xy if ev is not None else np.zeros((0, 2))


__all__ = ["DepthEvidence", "DepthObstacles", "ObstacleConfig"]
