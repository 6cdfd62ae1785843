"""From one detection's pixels to one object's 3D points, centroid and convex-hull size.

Per detection (the paper's "segmented and clustered using DBSCAN ... centroids and convex hull
dimensions"):

1. the valid depth pixels in the box (or in the mask, when the detector gives one), taken on a pixel
   grid whose stride keeps at most ``max_points`` of them;
2. back-projected to the map frame; points within ``floor_clearance_m`` of the floor are dropped
   (the floor would otherwise join every object's cluster at its foot);
3. optional voxel down-sampling;
4. DBSCAN with ``eps`` scaled with range: ``eps = max(eps_m, eps_pixels · stride · z̃ / f)``, where
   ``z̃`` is the median depth and ``z̃ / f`` the footprint of one pixel at that depth, so a far
   object, whose points are sparse, is not shattered into noise;
5. the object's cluster: with a mask, the union of all but tiny clusters (the mask already says
   what is the object); with a box only, by default the cluster that holds the most points in the
   central window of the box (the box centre's ray hits the object, the background fills the
   corners), or the largest or the nearest (see :data:`ClusterPick`);
6. centroid, point count, and the convex-hull size: the rectangle around the footprint's 2D convex
   hull (scipy's Qhull) on whose edges the points lie best (:func:`fit_rect`) gives ``sx ≥ sy``
   and the yaw of ``sx``; ``sz`` is the z extent.

Centroids of visible points are biased toward the camera (only the near side is seen). For the
object's *position* use :func:`footprint_estimate`, which fits a circle (cylinder-like objects) or a
rectangle (box-like objects) to the footprint and returns its centre.

Limitations (measured on synthetic and simulated frames, see the tests): a box seen face-on shows
one face, so its depth is a guess (square completion: off by half the depth difference, ~10 cm
for a 0.6 × 0.4 m box); a face seen at a grazing angle (< ~20°) splits off from a box-only cluster;
an object touching another object or a wall at the same depth joins its cluster.

DBSCAN backends: scikit-learn (always) and Open3D (``pip install 'vrpc[open3d]'``) behind
:func:`dbscan`; both implement the same definition (core point: at least ``min_samples`` points,
itself included, within ``eps``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import DependencyNotInstalled, VrpcError
from vrpc.perceive.camera import camera_to_map, depth_to_points
from vrpc.robot import CameraIntrinsics

FloatArray = NDArray[np.float64]

DbscanBackend = Literal["auto", "sklearn", "open3d", "scipy"]
"""Which DBSCAN implementation: ``sklearn`` (default), ``open3d`` (``auto`` prefers it when
installed, else scikit-learn), or ``scipy``: the same definition on scipy's k-d tree with connected
components, 2–3× less CPU time on the few hundred points of one detection."""

ClusterPick = Literal["center", "largest", "nearest"]
"""How the object's cluster is chosen among DBSCAN's clusters in a box (masks always: largest)."""


def available_backends() -> tuple[str, ...]:
    """The DBSCAN backends importable here, e.g. ``("sklearn", "scipy")``."""
    out = ["sklearn", "scipy"]
    try:
        import open3d  # noqa: F401
    except ImportError:
        pass
    else:
        out.append("open3d")
    return tuple(out)


def dbscan(
    points: FloatArray, eps: float, min_samples: int, backend: DbscanBackend = "sklearn"
) -> NDArray[np.intp]:
    """DBSCAN labels of N×3 points (``-1``: noise; clusters ``0..K-1``).

    Args:
        points: N×3 points [m].
        eps: Neighbourhood radius [m].
        min_samples: Points (the point itself included) within ``eps`` that make a core point.
        backend: Implementation.

    Raises:
        DependencyNotInstalled: ``open3d`` was asked for and is not installed.
    """
    if len(points) == 0:
        return np.zeros(0, dtype=np.intp)
    if backend == "auto":
        backend = "open3d" if "open3d" in available_backends() else "sklearn"
    if backend == "scipy":
        return _dbscan_kdtree(np.asarray(points, dtype=np.float64), eps, min_samples)
    if backend == "open3d":
        try:
            import open3d as o3d
        except ImportError as exc:
            raise DependencyNotInstalled("DBSCAN backend 'open3d'", "open3d") from exc
        pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, np.float64)))
        labels = np.asarray(pcd.cluster_dbscan(eps=eps, min_points=min_samples))
        return labels.astype(np.intp)
    from sklearn.cluster import DBSCAN

    return np.asarray(
        DBSCAN(eps=eps, min_samples=min_samples, algorithm="ball_tree").fit_predict(points),
        dtype=np.intp,
    )


def _dbscan_kdtree(points: FloatArray, eps: float, min_samples: int) -> NDArray[np.intp]:
    """DBSCAN on scipy's k-d tree and connected components.

    Core points within ``eps`` of each other form clusters (connected components); a border point
    joins the cluster of its lowest-index core neighbour.

    The clusters of core points are exactly DBSCAN's; a border point within ``eps`` of two clusters
    may get the other one than scikit-learn gives it (DBSCAN leaves that choice open).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(points)
    pairs = cKDTree(points).query_pairs(eps, output_type="ndarray")
    deg = np.bincount(pairs.ravel(), minlength=n) + 1  # the point itself counts
    core = deg >= min_samples
    both = core[pairs[:, 0]] & core[pairs[:, 1]]
    cp = pairs[both]
    graph = coo_matrix((np.ones(len(cp)), (cp[:, 0], cp[:, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    labels = np.where(core, comp, -1)
    one = pairs[core[pairs[:, 0]] ^ core[pairs[:, 1]]]
    if len(one):
        c_idx = np.where(core[one[:, 0]], one[:, 0], one[:, 1])
        b_idx = np.where(core[one[:, 0]], one[:, 1], one[:, 0])
        first = np.full(n, n, dtype=np.intp)
        np.minimum.at(first, b_idx, c_idx)
        border = (~core) & (first < n)
        labels[border] = comp[first[border]]
    out = np.full(n, -1, dtype=np.intp)
    ok = labels >= 0
    if np.any(ok):
        _, first_seen = np.unique(labels[ok], return_index=True)
        order = np.argsort(first_seen)  # clusters numbered by their first point
        remap = np.empty(len(order), dtype=np.intp)
        remap[order] = np.arange(len(order))
        _, inv = np.unique(labels[ok], return_inverse=True)
        out[ok] = remap[inv.ravel()]
    return out


def voxel_downsample(points: FloatArray, voxel_m: float) -> FloatArray:
    """One point (the mean) per occupied cubic voxel of edge ``voxel_m`` [m]."""
    if voxel_m <= 0 or len(points) == 0:
        return points
    keys = np.floor(points / voxel_m).astype(np.int64)
    _, inv, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    sums = np.zeros((len(counts), 3))
    np.add.at(sums, inv, points)
    return sums / counts[:, None]


# ------------------------------------------------------------------------------------ footprints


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


# ------------------------------------------------------------------------------------ clustering


@dataclass(frozen=True)
class ClusterConfig:
    """Parameters of :func:`cluster_detection`.

    Attributes:
        max_points: Pixel budget per detection; the sampling stride grows to stay under it.
        voxel_m: Voxel edge for down-sampling [m]; ``0`` disables it.
        eps_m: Smallest DBSCAN radius [m].
        eps_pixels: DBSCAN radius in pixel footprints at the median depth (range scaling).
        min_samples: DBSCAN core-point count (the point itself included).
        min_points: Fewer valid points than this: the detection is dropped.
        floor_clearance_m: Points lower than this above the map's z = 0 are dropped [m].
        backend: DBSCAN implementation.
        pick: How the object's cluster is chosen when there is no mask.
        center_window: Half-size of the box's central window, as a fraction of the box size.
        mask_min_fraction: With a mask, clusters holding at least this fraction of the points are
            all kept (a surface seen at a grazing angle splits into strips, so by default all
            are); DBSCAN's noise points (isolated "flying pixels") are always dropped.
        mask_eps_factor: With a mask, ``eps`` is multiplied by this: surfaces seen at a grazing
            angle (the top of a lying person) have points far apart in depth, and the mask already
            separates the object from its background.
        stack_merge_m: Without a mask, clusters whose mean ``(x, y)`` lies within this of the
            chosen cluster's join it (parts stacked on it, like a head above a torso) [m].
    """

    max_points: int = 500
    voxel_m: float = 0.0
    eps_m: float = 0.06
    eps_pixels: float = 3.0
    min_samples: int = 4
    min_points: int = 8
    floor_clearance_m: float = 0.04
    backend: DbscanBackend = "sklearn"
    pick: ClusterPick = "center"
    center_window: float = 0.2
    mask_min_fraction: float = 0.0
    stack_merge_m: float = 0.25
    mask_eps_factor: float = 2.0


@dataclass(frozen=True, eq=False)
class Cluster:
    """The object's points and their summary.

    Attributes:
        points: M×3 map-frame points of the chosen cluster [m].
        centroid: Mean of ``points`` [m].
        hull_size: ``(sx, sy, sz)`` [m]: minimum-area rectangle of the 2D hull (``sx ≥ sy``) and the
            z extent (from the floor when the cluster reaches down to the floor clearance).
        hull_yaw: Direction of ``sx`` [rad].
        point_count: ``len(points)``.
        range_m: Median optical depth of the chosen points [m].
        eps_m: The DBSCAN radius used [m].
        n_clusters: How many clusters DBSCAN found in the detection.
        stride: Pixel sampling stride used.
        rect: The footprint rectangle (:func:`fit_rect` of the points' x, y).
    """

    points: FloatArray
    centroid: tuple[float, float, float]
    hull_size: tuple[float, float, float]
    hull_yaw: float
    point_count: int
    range_m: float
    eps_m: float
    n_clusters: int
    stride: int
    rect: Rect


def clip_box(
    box_xyxy: tuple[float, float, float, float], width: int, height: int
) -> tuple[int, int, int, int] | None:
    """The integer half-open pixel box ``(u0, v0, u1, v1)`` of the pixels a box touches, clipped.

    Returns ``None`` when nothing of it is inside the image, or it is not finite, or empty.
    """
    x0, y0, x1, y1 = box_xyxy
    if not all(math.isfinite(v) for v in (x0, y0, x1, y1)) or x1 <= x0 or y1 <= y0:
        return None
    u0 = max(0, math.floor(x0))
    v0 = max(0, math.floor(y0))
    u1 = min(width, math.ceil(x1))
    v1 = min(height, math.ceil(y1))
    if u1 <= u0 or v1 <= v0:
        return None
    return (u0, v0, u1, v1)


class ClusterDrop(VrpcError):
    """Why a detection produced no cluster (caught by :class:`vrpc.perceive.Perception`)."""

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(reason)


def cluster_detection(
    depth: NDArray[np.float32],
    intrinsics: CameraIntrinsics,
    camera_pose: FloatArray,
    box_px: tuple[int, int, int, int],
    mask: NDArray[np.bool_] | None = None,
    config: ClusterConfig | None = None,
    low_merge_m: float = 0.0,
    low_merge_top_m: float = 1.0,
) -> Cluster:
    """Cluster one detection's depth points and summarise the object's cluster.

    Args:
        depth: H×W depth image [m] (``nan`` invalid).
        intrinsics: The camera.
        camera_pose: 4×4 map ← camera.
        box_px: Integer pixel box from :func:`clip_box`.
        mask: Optional H×W instance mask (used inside the box).
        config: Parameters.
        low_merge_m: Without a mask: when the chosen cluster's top is below ``low_merge_top_m``,
            other clusters that are also that low and whose mean ``(x, y)`` lies within this of
            the chosen one's join it. A lying person seen at a grazing angle falls apart into
            strips (its points are far apart in depth); the pipeline passes about a body length
            for people. ``0`` disables it [m].
        low_merge_top_m: See ``low_merge_m`` [m].

    Returns:
        The object's cluster.

    Raises:
        ClusterDrop: With reason ``no_valid_points``, ``too_few_points`` or ``no_cluster``.
    """
    cfg = config or ClusterConfig()
    u0, v0, u1, v1 = box_px
    if mask is not None:
        sub = mask[v0:v1, u0:u1]
        area = int(np.count_nonzero(sub))
    else:
        area = (u1 - u0) * (v1 - v0)
    if area == 0:
        raise ClusterDrop("no_valid_points")
    stride = max(1, math.ceil(math.sqrt(area / max(1, cfg.max_points))))
    pc, uu, vv = depth_to_points(depth, intrinsics, box_px, stride)
    if mask is not None and len(pc):
        keep = mask[vv, uu]
        pc, uu, vv = pc[keep], uu[keep], vv[keep]
    if len(pc) == 0:
        raise ClusterDrop("no_valid_points")
    pm = camera_to_map(pc, camera_pose)
    above = pm[:, 2] >= cfg.floor_clearance_m
    pm, pc, uu, vv = pm[above], pc[above], uu[above], vv[above]
    if len(pm) < cfg.min_points:
        raise ClusterDrop("too_few_points")
    z_med = float(np.median(pc[:, 2]))
    f = min(intrinsics.fx, intrinsics.fy)
    eps = max(cfg.eps_m, cfg.eps_pixels * stride * z_med / f, 1.5 * cfg.voxel_m)
    if mask is not None:
        eps *= cfg.mask_eps_factor
    if cfg.voxel_m > 0:
        # keep pixel coordinates by clustering voxel means and mapping back through nearest voxel
        keys = np.floor(pm / cfg.voxel_m).astype(np.int64)
        _, first, inv = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        inv = inv.ravel()
        counts = np.bincount(inv)
        sums = np.zeros((len(counts), 3))
        np.add.at(sums, inv, pm)
        pts = sums / counts[:, None]
        pu, pv, pz = uu[first], vv[first], pc[first, 2]
    else:
        pts, pu, pv, pz = pm, uu, vv, pc[:, 2]
    labels = dbscan(pts, eps, cfg.min_samples, cfg.backend)
    good = labels >= 0
    if not np.any(good):
        raise ClusterDrop("no_cluster")
    n_clusters = int(labels.max()) + 1
    sizes = np.bincount(labels[good], minlength=n_clusters)
    if mask is not None:
        # the mask already says which pixels are the object; DBSCAN only removes sparse outliers.
        # A face seen at a grazing angle splits into strips (its points are far apart in depth),
        # so every cluster with at least mask_min_fraction of the points is kept.
        keep = sizes >= cfg.mask_min_fraction * sizes.sum()
        keep[int(np.argmax(sizes))] = True
        sel = keep[np.maximum(labels, 0)] & good
        chosen = -2
    elif cfg.pick == "largest" or n_clusters == 1:
        chosen = int(np.argmax(sizes))
    elif cfg.pick == "nearest":
        med = np.array(
            [np.median(pz[labels == k]) if sizes[k] else np.inf for k in range(n_clusters)]
        )
        big = sizes >= 0.2 * sizes.max()
        chosen = int(np.argmin(np.where(big, med, np.inf)))
    else:
        cu, cv = 0.5 * (u0 + u1), 0.5 * (v0 + v1)
        hw = max(1.0, cfg.center_window * (u1 - u0))
        hh = max(1.0, cfg.center_window * (v1 - v0))
        central = (np.abs(pu + 0.5 - cu) <= hw) & (np.abs(pv + 0.5 - cv) <= hh) & good
        if np.any(central):
            cnt = np.bincount(labels[central], minlength=n_clusters)
            chosen = int(np.argmax(cnt))
        else:
            chosen = int(np.argmax(sizes))
    if chosen != -2:
        sel = labels == chosen
        if n_clusters > 1 and (cfg.stack_merge_m > 0 or low_merge_m > 0):
            lab_ok = np.maximum(labels, 0)
            sums = np.zeros((n_clusters, 2))
            np.add.at(sums, lab_ok[good], pts[good, :2])
            means = sums / np.maximum(sizes, 1)[:, None]
            dist = np.linalg.norm(means - means[chosen], axis=1)
            # parts stacked on the chosen cluster (a head above a torso) join it
            near = dist <= cfg.stack_merge_m
            if low_merge_m > 0:
                tops = np.full(n_clusters, -np.inf)
                np.maximum.at(tops, lab_ok[good], pts[good, 2])
                if tops[chosen] < low_merge_top_m:
                    # a low object seen at a grazing angle (a lying person) splits into strips
                    near |= (dist <= low_merge_m) & (tops < low_merge_top_m)
            sel = near[lab_ok] & good
    obj = pts[sel]
    if len(obj) < cfg.min_points:
        raise ClusterDrop("too_few_points")
    rect = fit_rect(obj[:, :2])
    zmin, zmax = float(obj[:, 2].min()), float(obj[:, 2].max())
    # standing on the floor: the points cut away by the floor clearance belong to the object
    zext = zmax if zmin <= cfg.floor_clearance_m + max(0.03, stride * z_med / f) else zmax - zmin
    c = obj.mean(axis=0)
    return Cluster(
        points=obj,
        centroid=(float(c[0]), float(c[1]), float(c[2])),
        hull_size=(rect.extents[0], rect.extents[1], zext),
        hull_yaw=rect.yaw,
        point_count=len(obj),
        range_m=float(np.median(pz[sel])),
        eps_m=eps,
        n_clusters=n_clusters,
        stride=stride,
        rect=rect,
    )
