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

DBSCAN is :mod:`vrpc.perceive.dbscan`; the footprint shapes are :mod:`vrpc.perceive.shapes`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import VrpcError
from vrpc.perceive.camera import camera_to_map, depth_to_points
from vrpc.perceive.dbscan import DbscanBackend, dbscan
from vrpc.perceive.shapes import Rect, fit_rect
from vrpc.robot import CameraIntrinsics

FloatArray = NDArray[np.float64]

ClusterPick = Literal["center", "largest", "nearest"]
"""How the object's cluster is chosen among DBSCAN's clusters in a box (masks always: largest)."""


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
        backend: DBSCAN implementation (scipy's k-d tree by default: the same clusters as
            scikit-learn's, in half its time on one detection's few hundred points).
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
    backend: DbscanBackend = "scipy"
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
