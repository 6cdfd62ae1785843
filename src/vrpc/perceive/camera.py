"""Pinhole camera model: depth images to points, map points to pixels.

Conventions (see :mod:`vrpc.robot`):
    * Camera frame (OpenCV): x right, y down, z along the optical axis [m].
    * ``camera_pose`` is the 4×4 homogeneous transform map ← camera.
    * Pixel ``(u, v)`` (column, row) covers ``[u, u + 1) × [v, v + 1)``; its centre is at
      ``(u + 0.5, v + 0.5)``, so with ``cx = width / 2`` the optical axis passes between the two
      middle columns.
    * Depth is the distance along the optical axis (the camera-frame ``z``), not along the ray:

      ``x = (u + 0.5 − cx) · z / fx``,  ``y = (v + 0.5 − cy) · z / fy``.

Everything here is vectorised numpy. Invalid depth (``nan``, ``±inf``, ``≤ near_m`` or
``> range_m``) never becomes a point.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vrpc.robot import CameraIntrinsics

FloatArray = NDArray[np.float64]


def intrinsics_from_fov(
    width: int, height: int, fov_deg: float, range_m: float = 8.0, near_m: float = 0.05
) -> CameraIntrinsics:
    """Square-pixel intrinsics from the vertical field of view (MuJoCo's ``fovy``).

    Args:
        width: Image width [px].
        height: Image height [px].
        fov_deg: Vertical field of view [deg].
        range_m: Largest valid depth [m].
        near_m: Smallest valid depth [m].

    Returns:
        The intrinsics, ``fx = fy = (height / 2) / tan(fov / 2)``, principal point at the centre.
    """
    return CameraIntrinsics.from_fov(width, height, fov_deg, range_m, near_m)


def valid_depth_mask(
    depth: NDArray[np.floating], intrinsics: CameraIntrinsics
) -> NDArray[np.bool_]:
    """Pixels whose depth is finite and within ``(near_m, range_m]``.

    Args:
        depth: Depth image or any array of depths [m].
        intrinsics: Gives the valid range.

    Returns:
        A boolean array of the same shape.
    """
    with np.errstate(invalid="ignore"):
        return np.isfinite(depth) & (depth > intrinsics.near_m) & (depth <= intrinsics.range_m)


def backproject(
    u: NDArray[np.floating] | NDArray[np.integer],
    v: NDArray[np.floating] | NDArray[np.integer],
    z: NDArray[np.floating],
    intrinsics: CameraIntrinsics,
) -> FloatArray:
    """Camera-frame points of pixels ``(u, v)`` at depths ``z``.

    Args:
        u: Pixel columns (integer pixel indices; the centre ``u + 0.5`` is used).
        v: Pixel rows.
        z: Depths along the optical axis [m], same length.
        intrinsics: The camera.

    Returns:
        N×3 array of camera-frame points [m].
    """
    zf = np.asarray(z, dtype=np.float64)
    x = (np.asarray(u, dtype=np.float64) + 0.5 - intrinsics.cx) * zf / intrinsics.fx
    y = (np.asarray(v, dtype=np.float64) + 0.5 - intrinsics.cy) * zf / intrinsics.fy
    return np.stack([x, y, zf], axis=-1)


def depth_to_points(
    depth: NDArray[np.floating],
    intrinsics: CameraIntrinsics,
    region: NDArray[np.bool_] | tuple[int, int, int, int] | None = None,
    stride: int = 1,
) -> tuple[FloatArray, NDArray[np.intp], NDArray[np.intp]]:
    """Back-project the valid pixels of a depth image (or of a part of it) to camera-frame points.

    Args:
        depth: H×W depth image [m]; invalid pixels are skipped.
        intrinsics: The camera; its ``width`` and ``height`` must match the image.
        region: Which pixels: ``None`` for all, an H×W boolean mask, or an integer pixel box
            ``(u0, v0, u1, v1)`` (half-open, already clipped to the image).
        stride: Take every ``stride``-th row and column (down-sampling on the pixel grid).

    Returns:
        ``(points, u, v)``: N×3 camera-frame points [m] and the pixel column and row of each.
    """
    stride = max(1, int(stride))
    if isinstance(region, tuple):
        u0, v0, u1, v1 = region
        sub = depth[v0:v1:stride, u0:u1:stride]
        ok = valid_depth_mask(sub, intrinsics)
        rr, cc = np.nonzero(ok)
        v = rr * stride + v0
        u = cc * stride + u0
        z = sub[rr, cc]
    else:
        sub = depth[::stride, ::stride]
        ok = valid_depth_mask(sub, intrinsics)
        if region is not None:
            ok &= region[::stride, ::stride]
        rr, cc = np.nonzero(ok)
        v = rr * stride
        u = cc * stride
        z = sub[rr, cc]
    return backproject(u, v, z, intrinsics), u, v


def transform_points(transform: FloatArray, points: FloatArray) -> FloatArray:
    """Apply a 4×4 homogeneous transform to N×3 points."""
    return points @ transform[:3, :3].T + transform[:3, 3]


def camera_to_map(points_cam: FloatArray, camera_pose: FloatArray) -> FloatArray:
    """Camera-frame points to the map frame (``camera_pose`` = map ← camera)."""
    return transform_points(camera_pose, points_cam)


def map_to_camera(points_map: FloatArray, camera_pose: FloatArray) -> FloatArray:
    """Map-frame points to the camera frame (inverse of ``camera_pose``, computed rigidly)."""
    r = camera_pose[:3, :3]
    return (points_map - camera_pose[:3, 3]) @ r


def project_points(
    points_map: FloatArray, camera_pose: FloatArray, intrinsics: CameraIntrinsics
) -> tuple[FloatArray, FloatArray]:
    """Project map-frame points to continuous pixel coordinates.

    Args:
        points_map: N×3 map-frame points [m].
        camera_pose: 4×4 map ← camera.
        intrinsics: The camera.

    Returns:
        ``(uv, z)``: N×2 continuous pixel coordinates (the pixel index is ``floor(uv)``) and the
        camera-frame depth of each point [m]; points behind the camera (``z <= 0``) get ``nan``
        pixels.
    """
    pc = map_to_camera(np.atleast_2d(np.asarray(points_map, dtype=np.float64)), camera_pose)
    z = pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        front = z > 1e-9
        zs = np.where(front, z, np.nan)
        uu = pc[:, 0] / zs * intrinsics.fx + intrinsics.cx
        vv = pc[:, 1] / zs * intrinsics.fy + intrinsics.cy
    return np.stack([uu, vv], axis=-1), z


def pixel_rays(intrinsics: CameraIntrinsics) -> FloatArray:
    """Camera-frame ray directions of every pixel centre, scaled so that their ``z`` is 1.

    A point at depth ``d`` on pixel ``(u, v)`` is ``d * rays[v, u]``.

    Returns:
        H×W×3 array.
    """
    u = np.arange(intrinsics.width, dtype=np.float64)
    v = np.arange(intrinsics.height, dtype=np.float64)
    uu, vv = np.meshgrid(u, v)
    x = (uu + 0.5 - intrinsics.cx) / intrinsics.fx
    y = (vv + 0.5 - intrinsics.cy) / intrinsics.fy
    return np.stack([x, y, np.ones_like(x)], axis=-1)


def look_at_pose(eye: tuple[float, float, float], target: tuple[float, float, float]) -> FloatArray:
    """The map ← camera transform of a camera at ``eye`` looking at ``target`` (map z is up).

    The camera's ``x`` (right) axis is kept horizontal; ``y`` points down in the image.

    Args:
        eye: Camera centre in the map frame [m].
        target: A point on the optical axis [m]; must not be straight above or below ``eye``.

    Returns:
        4×4 homogeneous transform.
    """
    e = np.asarray(eye, dtype=np.float64)
    f = np.asarray(target, dtype=np.float64) - e
    f /= np.linalg.norm(f)
    up = np.array([0.0, 0.0, 1.0])
    x = np.cross(f, up)
    nx = np.linalg.norm(x)
    if nx < 1e-9:
        raise ValueError("look_at_pose: the optical axis must not be vertical")
    x /= nx
    y = np.cross(f, x)
    t = np.eye(4)
    t[:3, 0] = x
    t[:3, 1] = y
    t[:3, 2] = f
    t[:3, 3] = e
    return t
