"""Camera poses: the robot-mounted camera, a top view and a third-person view.

Poses are 4×4 transforms map ← camera with OpenCV camera axes (x right, y down, z along the optical
axis), as in :class:`~vrpc.robot.SensorFrame`. MuJoCo's cameras look along their −z with y up;
:func:`mujoco_xmat` converts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.robot import CameraIntrinsics
from vrpc.world.worldmap import WorldMap

_CV_TO_MJ = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class CameraMount:
    """Where the camera sits on the robot's base.

    Attributes:
        x: Forward offset from the base centre [m].
        y: Leftward offset [m].
        z: Height above the floor under the base [m] (A1 with a front RealSense: about 0.33 m).
        pitch_deg: Downward tilt of the optical axis [deg].
    """

    x: float = 0.22
    y: float = 0.0
    z: float = 0.33
    pitch_deg: float = 0.0


def camera_pose(x: float, y: float, floor_z: float, yaw: float,
                mount: CameraMount = CameraMount()) -> NDArray[np.float64]:
    """Map ← camera (OpenCV) of a camera mounted on a base at ``(x, y, yaw)`` over ``floor_z``.

    Args:
        x: Base x [m].
        y: Base y [m].
        floor_z: Height of the floor under the base [m].
        yaw: Base heading [rad].
        mount: The camera's mounting.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    r_map_body = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    p = math.radians(mount.pitch_deg)
    # Body-frame axes of the camera: optical axis forward, tilted down by p; x right; y down.
    z_cam = np.array([math.cos(p), 0.0, -math.sin(p)])
    x_cam = np.array([0.0, -1.0, 0.0])
    y_cam = np.cross(z_cam, x_cam)
    t = np.eye(4)
    t[:3, :3] = r_map_body @ np.column_stack([x_cam, y_cam, z_cam])
    t[:3, 3] = (x + c * mount.x - s * mount.y, y + s * mount.x + c * mount.y, floor_z + mount.z)
    return t


def look_at(eye: tuple[float, float, float], target: tuple[float, float, float]
            ) -> NDArray[np.float64]:
    """Map ← camera (OpenCV) of a camera at ``eye`` looking at ``target`` with the map's z up.

    Raises:
        ValueError: when the view direction is vertical (use :func:`top_view` instead).
    """
    e, g = np.asarray(eye, dtype=float), np.asarray(target, dtype=float)
    z = g - e
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("look_at: vertical view direction")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([x, y, z])
    t[:3, 3] = e
    return t


@dataclass(frozen=True)
class TopView:
    """An orthographic view straight down on the whole map (north up in the image).

    Attributes:
        pose: Map ← camera (OpenCV).
        extent_m: Height of the area seen [m] (MuJoCo's orthographic ``fovy``).
        width: Image width [px].
        height: Image height [px].
    """

    pose: NDArray[np.float64]
    extent_m: float
    width: int
    height: int

    @property
    def metres_per_pixel(self) -> float:
        """Ground size of one pixel [m]."""
        return self.extent_m / self.height

    def pixel_of(self, x: float, y: float) -> tuple[int, int]:
        """``(row, col)`` of the pixel that shows the map point ``(x, y)``."""
        cx, cy = self.pose[0, 3], self.pose[1, 3]
        u = (x - cx) / self.metres_per_pixel + self.width / 2.0
        v = -(y - cy) / self.metres_per_pixel + self.height / 2.0
        return (math.floor(v), math.floor(u))


def top_view(world: WorldMap, height_px: int = 480, margin_m: float = 0.5,
             altitude_m: float = 30.0) -> TopView:
    """The top view of ``world``: its whole rectangle plus ``margin_m`` on every side."""
    w, h = world.size
    extent_w, extent_h = w + 2 * margin_m, h + 2 * margin_m
    width_px = max(8, round(height_px * extent_w / extent_h))
    extent = max(extent_h, extent_w * height_px / width_px)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    t[:3, 3] = (w / 2.0, h / 2.0, altitude_m)
    return TopView(t, extent, width_px, height_px)


def third_person_pose(x: float, y: float, yaw: float, floor_z: float = 0.0,
                      back_m: float = 3.0, up_m: float = 2.2) -> NDArray[np.float64]:
    """A chase camera ``back_m`` [m] behind and ``up_m`` [m] above a robot at ``(x, y, yaw)``.

    It aims at a point 1 m ahead of the robot, 0.3 m above the floor.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    eye = (x - back_m * c, y - back_m * s, floor_z + up_m)
    target = (x + 1.0 * c, y + 1.0 * s, floor_z + 0.3)
    return look_at(eye, target)


def mujoco_xmat(pose_cv: NDArray[np.float64]) -> NDArray[np.float64]:
    """The row-major 3×3 orientation (flattened, 9) of a MuJoCo camera with this OpenCV pose."""
    return np.ascontiguousarray((pose_cv[:3, :3] @ _CV_TO_MJ).reshape(9))


def project(intrinsics: CameraIntrinsics, pose_cv: NDArray[np.float64],
            points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Project N×3 map points: ``(uv [px, N×2], depth along the optical axis [m, N])``."""
    inv = np.linalg.inv(pose_cv)
    pc = (inv[:3, :3] @ np.atleast_2d(points).T).T + inv[:3, 3]
    z = pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = intrinsics.fx * pc[:, 0] / z + intrinsics.cx
        v = intrinsics.fy * pc[:, 1] / z + intrinsics.cy
    return np.column_stack([u, v]), z
