"""Pose correction against the prior map: the depth camera's wall points aligned to the map's walls.

A body's pose estimate (odometry, a legged estimator) drifts; a doorway 0.95 m wide leaves a
0.3 m footprint 0.17 m a side, so a drift of a decimetre puts the robot on a door frame the map
says it clears. Real robots correct the pose against the map they carry; :class:`MapLocalizer`
does that, on the mind's side of the door (it reads the prior map and the frames only).

The correction is a planar rigid transform ``C`` (map ← odometry). Every frame's pose and camera
pose are reported through ``C``; at every camera frame ``C`` is refined by a few Gauss-Newton
steps of point-to-plane ICP:

* **points**: depth pixels (sub-sampled) within ``range_m`` and at ``height_band_m`` above the
  floor, off the map's stairs, taken to the map with the corrected camera pose;
* **correspondence by ray**: each point's ray from the camera is marched through a raster of
  the map's obstacle heights (walls and furniture are prisms), in a window of ``gate_m`` either
  side of the point (a surface farther away would make it an outlier anyway); the first surface
  the ray meets there is what the pixel should have seen. The window must open on free floor,
  so a thin wall's far side never attracts a point that went through it. The plane is the
  nearest surface of the last free sample, with the normal of the map's distance field there;
* **residual**: the point's signed distance to that plane; points farther than ``gate_m`` (a
  person, a box the map does not know, a closed door) are outliers, the rest are weighted
  by a Cauchy kernel of scale ``kernel_m``;
* **well constrained only**: the step is taken only along the eigen-directions of the normal
  matrix with at least ``min_support`` points' worth of information (in a corridor the
  walls fix the sideways offset and the heading, not the position along it), and the whole
  update is refused when too few points match, or when it would move the pose by more than
  ``max_step_m`` / ``max_step_rad`` (a wrong match, not drift);
* the accepted step is applied with ``gain`` (a low-pass against depth noise).

Units: metres and radians throughout.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy import ndimage

from vrpc.perceive.camera import camera_to_map, depth_to_points
from vrpc.robot import Pose2D, SensorFrame
from vrpc.world.worldmap import WorldMap

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LocalizerConfig:
    """How the pose is matched to the map.

    Attributes:
        columns: About this many pixel columns are used per row (the stride applies to rows).
        range_m: Points this far from the camera (horizontally) at most [m].
        height_band_m: Heights above the floor whose points are used [m] (floor noise below,
            wall tops above).
        raster_m: Cell of the obstacle-height raster [m].
        march_m: Step of the ray march [m].
        gate_m: Points farther than this from their surface are outliers [m].
        kernel_m: Scale of the Cauchy weight [m].
        iterations: Gauss-Newton steps per frame.
        min_points: Least number of inliers for an update.
        min_support: Least information (in inlier points, normal component squared) along
            a direction for the step to move along it.
        max_step_m: Largest accepted translation per frame [m].
        max_step_rad: Largest accepted rotation per frame [rad].
        gain: Fraction of an accepted step applied (1: all of it).
        grazing_cos: Rays meeting their surface at a cosine below this are skipped
            (their hit slides along the wall).
    """

    columns: int = 64
    range_m: float = 6.0
    height_band_m: tuple[float, float] = (0.15, 2.2)
    raster_m: float = 0.025
    march_m: float = 0.04
    gate_m: float = 0.25
    kernel_m: float = 0.05
    iterations: int = 3
    min_points: int = 40
    min_support: float = 15.0
    max_step_m: float = 0.3
    max_step_rad: float = 0.08
    gain: float = 0.5
    grazing_cos: float = 0.25


@dataclass(frozen=True)
class Correction:
    """A planar rigid transform map ← odometry: rotate by ``yaw`` about the origin, then shift.

    Attributes:
        dx: Shift [m].
        dy: Shift [m].
        yaw: Rotation [rad].
    """

    dx: float = 0.0
    dy: float = 0.0
    yaw: float = 0.0

    def apply(self, pose: Pose2D) -> Pose2D:
        """The pose, corrected."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(c * pose.x - s * pose.y + self.dx, s * pose.x + c * pose.y + self.dy,
                      _wrap(pose.yaw + self.yaw))

    def matrix(self) -> FloatArray:
        """The 4×4 homogeneous transform (about the map's z axis)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        m = np.eye(4)
        m[:2, :2] = ((c, -s), (s, c))
        m[:2, 3] = (self.dx, self.dy)
        return m

    def then(self, step: FloatArray, centre: tuple[float, float]) -> Correction:
        """This correction followed by ``step`` = (dx, dy, dyaw), the rotation about ``centre``."""
        sx, sy, sa = (float(v) for v in step)
        c, s = math.cos(sa), math.sin(sa)
        cx, cy = centre
        # q = R(sa)(p - centre) + centre + (sx, sy), applied after p = R(yaw) o + d
        tx = c * (self.dx - cx) - s * (self.dy - cy) + cx + sx
        ty = s * (self.dx - cx) + c * (self.dy - cy) + cy + sy
        return Correction(tx, ty, _wrap(self.yaw + sa))


@dataclass(frozen=True)
class MatchResult:
    """One frame's match.

    Attributes:
        accepted: The correction was updated.
        inliers: Points that matched a surface within the gate.
        step: The step applied (dx, dy [m], dyaw [rad]); zeros when refused.
        constrained: How many of the three directions were well constrained.
    """

    accepted: bool
    inliers: int
    step: tuple[float, float, float]
    constrained: int


class MapLocalizer:
    """Corrects a drifting pose estimate against the prior map's walls and furniture.

    Args:
        world_map: The prior map (walls, furniture, stairs).
        config: Parameters.

    Attributes:
        correction: The current correction (map ← the body's estimate).
        last: The last camera frame's match, or ``None``.
    """

    def __init__(self, world_map: WorldMap, config: LocalizerConfig | None = None) -> None:
        self.map = world_map
        self.config = config or LocalizerConfig()
        self.correction = Correction()
        self.last: MatchResult | None = None
        self.accepted = 0
        """Camera frames whose match updated the correction."""
        self._build_rasters()

    # ------------------------------------------------------------------ rasters
    def _build_rasters(self) -> None:
        w, h = self.map.size
        res = max(self.config.raster_m, max(w, h) / 4000.0)
        nx, ny = max(1, math.ceil(w / res)), max(1, math.ceil(h / res))
        xs, ys = (np.arange(nx) + 0.5) * res, (np.arange(ny) + 0.5) * res
        gx, gy = np.meshgrid(xs, ys)
        px, py = gx.ravel(), gy.ravel()
        height = np.zeros(ny * nx)
        shapes = [(wl.polygon(), wl.height) for wl in self.map.walls] + [
            (f.polygon(), f.height) for f in self.map.furniture]
        for poly, top in shapes:
            x0, y0, x1, y1 = poly.bounds
            near = (px >= x0 - res) & (px <= x1 + res) & (py >= y0 - res) & (py <= y1 + res)
            idx = np.flatnonzero(near)
            if len(idx):
                inside = shapely.contains_xy(poly, px[idx], py[idx])
                height[idx[inside]] = np.maximum(height[idx[inside]], top)
        self._res = res
        self._height = height.reshape(ny, nx)
        solid = self._height > 0
        dist = (ndimage.distance_transform_edt(~solid) - 0.5) * res if solid.any() else \
            np.full((ny, nx), 1e3)
        self._dist = np.maximum(dist, 0.0)
        gy_, gx_ = np.gradient(self._dist, res)
        self._grad = np.stack([gx_, gy_], axis=-1)
        stairs = np.zeros(ny * nx, dtype=bool)
        for st in self.map.terrain:
            stairs |= shapely.contains_xy(st.shape, px, py)
        self._stairs = stairs.reshape(ny, nx)

    def _bilinear(self, grid: FloatArray, xy: FloatArray) -> FloatArray:
        ny, nx = grid.shape[:2]
        fx = np.clip(xy[:, 0] / self._res - 0.5, 0.0, nx - 1.0)
        fy = np.clip(xy[:, 1] / self._res - 0.5, 0.0, ny - 1.0)
        j0 = np.minimum(np.floor(fx).astype(np.intp), nx - 2 if nx > 1 else 0)
        i0 = np.minimum(np.floor(fy).astype(np.intp), ny - 2 if ny > 1 else 0)
        j1, i1 = np.minimum(j0 + 1, nx - 1), np.minimum(i0 + 1, ny - 1)
        ax, ay = fx - j0, fy - i0
        if grid.ndim == 3:
            ax, ay = ax[:, None], ay[:, None]
        return np.asarray((grid[i0, j0] * (1 - ax) + grid[i0, j1] * ax) * (1 - ay)
                          + (grid[i1, j0] * (1 - ax) + grid[i1, j1] * ax) * ay)

    # ------------------------------------------------------------------ the frame
    def apply(self, frame: SensorFrame) -> SensorFrame:
        """The frame with its pose and camera pose corrected (the correction refined first).

        Frames without depth keep the current correction.
        """
        if frame.depth is not None and frame.camera_pose is not None and not frame.dropped:
            self.last = self._match(frame)
        c = self.correction
        if c == Correction():
            return frame
        cam = None if frame.camera_pose is None else c.matrix() @ frame.camera_pose
        return dataclasses.replace(frame, pose=c.apply(frame.pose), camera_pose=cam)

    def _points(self, frame: SensorFrame) -> tuple[FloatArray, FloatArray] | None:
        """The frame's usable points (map frame, uncorrected) and its camera centre."""
        cfg = self.config
        assert frame.depth is not None and frame.camera_pose is not None
        stride = max(1, frame.intrinsics.width // max(1, cfg.columns))
        pts, _, _ = depth_to_points(np.asarray(frame.depth), frame.intrinsics, stride=stride)
        if len(pts) == 0:
            return None
        pm = camera_to_map(pts, frame.camera_pose)
        cam = np.asarray(frame.camera_pose[:3, 3], dtype=float)
        horiz = np.hypot(pm[:, 0] - cam[0], pm[:, 1] - cam[1])
        lo, hi = cfg.height_band_m
        keep = (horiz < cfg.range_m) & (horiz > 0.2) & (pm[:, 2] > lo) & (pm[:, 2] < hi)
        return pm[keep], cam

    def _match(self, frame: SensorFrame) -> MatchResult:
        """Refine the correction from one camera frame (planes found once, then reweighted)."""
        cfg = self.config
        refused = MatchResult(False, 0, (0.0, 0.0, 0.0), 0)
        got = self._points(frame)
        if got is None or len(got[0]) < cfg.min_points:
            return refused
        raw, cam_raw = got
        corr = self.correction
        m = corr.matrix()
        p = raw @ m[:3, :3].T + m[:3, 3]
        cam = m[:3, :3] @ cam_raw + m[:3, 3]
        r0, n, ok = self._residuals(p, cam)
        if int(ok.sum()) < cfg.min_points:
            return refused
        r0, n, q = r0[ok], n[ok], p[ok, :2]
        cx, cy = corr.apply(frame.pose).xy
        lever = -n[:, 0] * (q[:, 1] - cy) + n[:, 1] * (q[:, 0] - cx)
        jac = np.column_stack([n[:, 0], n[:, 1], lever])
        step = np.zeros(3)
        good = np.zeros(3, dtype=bool)
        for _ in range(max(1, cfg.iterations)):  # iteratively reweighted least squares
            r = r0 + jac @ step
            wgt = 1.0 / (1.0 + (r / cfg.kernel_m) ** 2)
            hess = jac.T @ (jac * wgt[:, None])
            vals, vecs = np.linalg.eigh(hess)
            good = vals >= cfg.min_support * float(wgt.mean())
            if not good.any() or len(r) < cfg.min_points:
                return MatchResult(False, len(r), (0.0, 0.0, 0.0), 0)
            coef = -(vecs.T @ (jac.T @ (wgt * r0)))
            step = vecs[:, good] @ (coef[good] / vals[good])
        inliers, constrained = len(r0), int(good.sum())
        if math.hypot(step[0], step[1]) > cfg.max_step_m or abs(step[2]) > cfg.max_step_rad:
            return MatchResult(False, inliers, (0.0, 0.0, 0.0), constrained)
        applied = cfg.gain * step
        self.correction = corr.then(applied, (cx, cy))
        self.accepted += 1
        return MatchResult(True, inliers, (float(applied[0]), float(applied[1]),
                                           float(applied[2])), constrained)

    def _residuals(self, p: FloatArray,
                   cam: FloatArray) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        """Point-to-plane residuals of map-frame points seen from ``cam``, normals, and inliers.

        Each ray is marched only through the window ``gate_m + march_m`` either side of its
        point (a surface farther from the point is an outlier's anyway); the window must
        open on free floor, so a point whose ray enters the window inside a wall (one that
        went through a thin wall) has no match.
        """
        cfg = self.config
        rel = p[:, :2] - cam[:2]
        horiz = np.hypot(rel[:, 0], rel[:, 1])
        u = rel / horiz[:, None]
        slope = (p[:, 2] - cam[2]) / horiz
        half = cfg.gate_m + cfg.march_m
        k = math.ceil(2.0 * half / cfg.march_m) + 1
        start = np.maximum(horiz - half, cfg.march_m)
        reach = horiz + half
        s = start[:, None] + (np.arange(k) * cfg.march_m)[None, :]
        sx = cam[0] + u[:, :1] * s
        sy = cam[1] + u[:, 1:] * s
        sz = cam[2] + slope[:, None] * s
        top = self._lookup(self._height, sx, sy, np.inf)
        hit = (top > sz) & (s <= reach[:, None])
        any_hit = hit.any(axis=1)
        first = np.argmax(hit, axis=1)
        ok = any_hit & (first > 0)
        n_pts = len(p)
        rows = np.arange(n_pts)
        prev = np.maximum(first - 1, 0)
        prev_xy = np.column_stack([sx[rows, prev], sy[rows, prev]])
        ok &= top[rows, prev] <= 0.0  # the surface was met from free floor (a side, not a top)
        ok &= sz[rows, first] > 0.02  # above the floor where it is met
        grad = self._bilinear(self._grad, prev_xy)
        norm = np.hypot(grad[:, 0], grad[:, 1])
        ok &= norm > 0.5
        n = grad / np.maximum(norm, 1e-9)[:, None]
        ok &= -(n[:, 0] * u[:, 0] + n[:, 1] * u[:, 1]) > cfg.grazing_cos
        d = self._bilinear(self._dist, prev_xy)
        r = n[:, 0] * (p[:, 0] - prev_xy[:, 0]) + n[:, 1] * (p[:, 1] - prev_xy[:, 1]) + d
        ok &= np.abs(r) < cfg.gate_m
        ok &= self._lookup(self._stairs, p[:, 0], p[:, 1], True) == 0
        return r, n, ok

    def _lookup(self, grid: NDArray[np.generic], x: FloatArray, y: FloatArray,
                outside: float | bool) -> NDArray[np.generic]:
        """The raster's cell values at map points ``(x, y)`` [m]; ``outside`` off the map."""
        ny, nx = grid.shape
        inv = 1.0 / self._res
        j = np.floor(x * inv).astype(np.intp)
        i = np.floor(y * inv).astype(np.intp)
        inside = (i >= 0) & (i < ny) & (j >= 0) & (j < nx)
        flat = np.where(inside, i * nx + j, 0)
        return np.where(inside, grid.ravel()[flat], outside)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


__all__ = ["Correction", "LocalizerConfig", "MapLocalizer", "MatchResult"]
