"""2-D shapes of an object's footprint: convex-hull rectangles, circles, and the position estimate.

:func:`fit_rect` finds the rectangle around a footprint's convex hull (scipy's Qhull) on whose
edges the points lie best, giving ``sx ≥ sy`` and the yaw of ``sx``; :func:`fit_circle` a
least-squares circle. Centroids of visible points are biased toward the camera (only the near
side is seen): :func:`footprint_estimate` fits a circle (cylinder-like objects) or a rectangle
(box-like objects) and returns its centre as the object's position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]



@dataclass(frozen=True)
class Rect:
    """A rectangle in the plane: centre [m], full extents ``(a ≥ b)`` [m], yaw of ``a`` [rad]."""

    center: tuple[float, float]
    extents: tuple[float, float]
    yaw: float


def _rects_at(pts: FloatArray, angles: FloatArray) -> tuple[FloatArray, ...]:
    """Bounding boxes of ``pts`` in frames rotated by ``angles``: u, v, umin, umax, vmin, vmax."""
    c, s = np.cos(angles), np.sin(angles)
    u = pts[None, :, 0] * c[:, None] + pts[None, :, 1] * s[:, None]
    v = -pts[None, :, 0] * s[:, None] + pts[None, :, 1] * c[:, None]
    return u, v, u.min(axis=1), u.max(axis=1), v.min(axis=1), v.max(axis=1)


def _rect_from(angle: float, umin: float, umax: float, vmin: float, vmax: float) -> Rect:
    c, s = math.cos(angle), math.sin(angle)
    uc, vc = 0.5 * (umax + umin), 0.5 * (vmax + vmin)
    a, b, yaw = umax - umin, vmax - vmin, angle
    if b > a:
        a, b, yaw = b, a, yaw + math.pi / 2
    yaw = math.atan2(math.sin(yaw), math.cos(yaw))
    return Rect((uc * c - vc * s, uc * s + vc * c), (float(a), float(b)), yaw)


def _hull(pts: FloatArray) -> FloatArray:
    from scipy.spatial import ConvexHull, QhullError

    try:
        return pts[ConvexHull(pts).vertices] if len(pts) >= 3 else pts
    except (QhullError, ValueError):
        return pts


def min_area_rect(xy: FloatArray) -> Rect:
    """The minimum-area rectangle around 2D points (rotating an edge of their convex hull).

    Degenerate input (fewer than 3 points, collinear) falls back to the principal axes.
    """
    pts = np.asarray(xy, dtype=np.float64)
    hull = _hull(pts)
    if len(hull) < 3:
        return _pca_rect(pts)
    edges = np.roll(hull, -1, axis=0) - hull
    angles = np.unique(np.mod(np.arctan2(edges[:, 1], edges[:, 0]), math.pi / 2))
    _, _, umin, umax, vmin, vmax = _rects_at(hull, angles)
    k = int(np.argmin((umax - umin) * (vmax - vmin)))
    return _rect_from(float(angles[k]), umin[k], umax[k], vmin[k], vmax[k])


def fit_rect(
    xy: FloatArray, steps: int = 45, max_points: int = 200, face_band_m: float = 0.05
) -> Rect:
    """The bounding rectangle on whose edges the points lie best (a box's visible faces).

    The minimum-area rectangle is ambiguous for the L-shaped footprint of two visible faces (its
    hull is a triangle, and the rectangle along the hypotenuse has the same area), so the
    orientation is chosen to minimise the RMS distance of the points to the nearest rectangle edge,
    over the hull-edge directions and a ``90° / steps`` grid, refined on a 0.25° grid around the
    best, breaking near-ties by area.

    Args:
        xy: N×2 points [m].
        steps: Coarse orientation grid size over 90°.
        max_points: Points used to score orientations (evenly sub-sampled).
        face_band_m: Width of the band of a visible face's noisy points [m]; a side holding a
            face is placed at their median (``0``: at the outermost point).
    """
    pts = np.asarray(xy, dtype=np.float64)
    hull = _hull(pts)
    if len(hull) < 3:
        return _pca_rect(pts)
    edges = np.roll(hull, -1, axis=0) - hull
    coarse = np.concatenate(
        [
            np.mod(np.arctan2(edges[:, 1], edges[:, 0]), math.pi / 2),
            np.linspace(0.0, math.pi / 2, steps, endpoint=False),
        ]
    )
    sample = pts if len(pts) <= max_points else pts[:: math.ceil(len(pts) / max_points)]

    def best(angles: FloatArray) -> float:
        u, v, umin, umax, vmin, vmax = _rects_at(sample, angles)
        gap = np.minimum(
            np.minimum(u - umin[:, None], umax[:, None] - u),
            np.minimum(v - vmin[:, None], vmax[:, None] - v),
        )
        res = np.sqrt(np.mean(gap**2, axis=1))
        area = (umax - umin) * (vmax - vmin)
        score = res + 1e-3 * area / max(float(area.max()), 1e-12)
        return float(angles[int(np.argmin(score))])

    a0 = best(coarse)
    step = math.pi / 2 / steps
    a1 = best(a0 + np.arange(-step, step + 1e-12, math.radians(0.25)))
    u, v, umin_f, umax_f, vmin_f, vmax_f = _rects_at(pts, np.array([a1]))
    lo_u, hi_u = _face_extent(u[0], float(umin_f[0]), float(umax_f[0]), face_band_m)
    lo_v, hi_v = _face_extent(v[0], float(vmin_f[0]), float(vmax_f[0]), face_band_m)
    return _rect_from(a1, lo_u, hi_u, lo_v, hi_v)


def _face_extent(c: FloatArray, lo: float, hi: float, band: float) -> tuple[float, float]:
    """The two edges of a rectangle along one axis, a visible face's edge mid-way in its points.

    A face's noisy points form a band; its outer envelope would add ~2.5 σ of depth noise to the
    size, so a face side is placed mid-way in the band.

    A side counts as a face when at least 20 % of the points lie within ``band`` of it; its edge
    is then the median of those points. Other sides (the ends of a face) keep the extreme point.
    """
    if band <= 0 or len(c) < 10:
        return lo, hi
    out = []
    for edge, near in ((lo, c <= lo + band), (hi, c >= hi - band)):
        n = int(np.count_nonzero(near))
        out.append(float(np.median(c[near])) if n >= 0.2 * len(c) else edge)
    return out[0], out[1]


def _pca_rect(pts: FloatArray) -> Rect:
    if len(pts) == 0:
        return Rect((0.0, 0.0), (0.0, 0.0), 0.0)
    m = pts.mean(axis=0)
    if len(pts) < 2:
        return Rect((float(m[0]), float(m[1])), (0.0, 0.0), 0.0)
    _, _, vt = np.linalg.svd(pts - m, full_matrices=False)
    ax = vt[0]
    side = np.array([-ax[1], ax[0]])
    u = (pts - m) @ ax
    v = (pts - m) @ side
    uc, vc = 0.5 * (u.max() + u.min()), 0.5 * (v.max() + v.min())
    c = m + uc * ax + vc * side
    yaw = math.atan2(ax[1], ax[0])
    return Rect((float(c[0]), float(c[1])), (float(np.ptp(u)), float(np.ptp(v))), yaw)


def fit_circle(xy: FloatArray, iterations: int = 6) -> tuple[float, float, float, float]:
    """Least-squares circle through 2D points: algebraic (Kåsa) start, Gauss–Newton refinement.

    Returns:
        ``(cx, cy, r, rms)``: centre and radius [m] and the RMS of ``|p − c| − r`` [m];
        ``rms = inf`` when the fit is degenerate.
    """
    p = np.asarray(xy, dtype=np.float64)
    if len(p) < 3:
        return (math.nan, math.nan, math.nan, math.inf)
    m = p.mean(axis=0)
    q = p - m
    a = np.column_stack([2 * q, np.ones(len(q))])
    rhs = (q**2).sum(axis=1)
    try:
        sol = np.linalg.solve(a.T @ a, a.T @ rhs)
    except np.linalg.LinAlgError:
        return (math.nan, math.nan, math.nan, math.inf)
    c = sol[:2]
    r2 = float(sol[2] + c @ c)
    if not math.isfinite(r2) or r2 <= 0:
        return (math.nan, math.nan, math.nan, math.inf)
    r = math.sqrt(r2)
    for _ in range(iterations):
        d = q - c
        dist = np.maximum(np.sqrt((d**2).sum(axis=1)), 1e-12)
        res = dist - r
        jac = np.column_stack([-d[:, 0] / dist, -d[:, 1] / dist, -np.ones(len(q))])
        try:
            step = np.linalg.solve(jac.T @ jac, -(jac.T @ res))
        except np.linalg.LinAlgError:
            break
        c = c + step[:2]
        r = r + float(step[2])
        if float(np.abs(step).max()) < 1e-7:
            break
    dist = np.sqrt(((q - c) ** 2).sum(axis=1))
    rms = float(np.sqrt(np.mean((dist - r) ** 2)))
    if not math.isfinite(rms):
        return (math.nan, math.nan, math.nan, math.inf)
    return (float(c[0] + m[0]), float(c[1] + m[1]), float(abs(r)), rms)


@dataclass(frozen=True)
class Footprint:
    """An object's estimated footprint on the floor.

    Attributes:
        kind: ``"circle"`` (cylinder-like: centre and diameter from a circle fit) or ``"rect"``
            (box-like: minimum-area rectangle, completed behind a single visible face).
        center: Estimated centre of the object's footprint, map frame [m].
        size: ``(sx, sy)`` [m], ``sx ≥ sy`` (a circle: ``(2r, 2r)``).
        yaw: Direction of ``sx`` [rad] (0 for a circle).
        residual_m: RMS distance of the footprint points to the fitted outline [m].
    """

    kind: Literal["circle", "rect"]
    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float
    residual_m: float


def _rect_residual(xy: FloatArray, rect: Rect) -> float:
    c, s = math.cos(rect.yaw), math.sin(rect.yaw)
    d = xy - np.asarray(rect.center)
    u = np.abs(d[:, 0] * c + d[:, 1] * s)
    v = np.abs(-d[:, 0] * s + d[:, 1] * c)
    gap = np.minimum(np.abs(rect.extents[0] / 2 - u), np.abs(rect.extents[1] / 2 - v))
    return float(np.sqrt(np.mean(gap**2)))


def footprint_estimate(
    xy: FloatArray,
    camera_xy: tuple[float, float],
    square_completion: bool = True,
    rect: Rect | None = None,
) -> Footprint:
    """Estimate an object's footprint centre and size from the 2D points of its visible surface.

    Both a circle and a minimum-area rectangle are fitted; the outline with the smaller RMS residual
    wins. A circle is only accepted when its centre lies beyond the points as seen from the camera
    (the visible arc of a convex cylinder is the near side) and its radius is plausible.

    A rectangle that is a single visible face (thinner than 20 % of its length) cannot show the
    object's depth; with ``square_completion`` the footprint is assumed square and its centre moved
    away from the camera by half of the missing depth.

    Args:
        xy: N×2 map-frame points of the object's surface [m].
        camera_xy: The camera's position in the map frame [m].
        square_completion: Complete a single visible face to a square footprint.
        rect: The rectangle already fitted to ``xy`` (:func:`fit_rect`), to save the work.
    """
    pts = np.asarray(xy, dtype=np.float64)
    rect = rect if rect is not None else fit_rect(pts)
    r_res = _rect_residual(pts, rect) if len(pts) else math.inf
    cam = np.asarray(camera_xy, dtype=np.float64)
    mean = pts.mean(axis=0) if len(pts) else cam
    cx, cy, r, c_res = fit_circle(pts)
    use_circle = False
    if math.isfinite(c_res) and math.isfinite(r) and r <= 1.2 * max(rect.extents[0], 0.05):
        centre = np.array([cx, cy])
        toward = mean - cam
        beyond = float((centre - mean) @ toward) > 0.0
        use_circle = beyond and c_res < r_res
    if use_circle:
        return Footprint("circle", (cx, cy), (2 * r, 2 * r), 0.0, c_res)
    center = np.asarray(rect.center, dtype=np.float64)
    a, b = rect.extents
    if square_completion and b < 0.2 * a:
        n = np.array([-math.sin(rect.yaw), math.cos(rect.yaw)])
        if float(n @ (center - cam)) < 0:
            n = -n
        center = center + n * 0.5 * (a - b)
        b = a
    return Footprint("rect", (float(center[0]), float(center[1])), (a, b), rect.yaw, r_res)
