"""Conversions between ROS 2 messages and vrpc's values (images, intrinsics, poses, twists, time).

Every function takes or returns plain messages of ``sensor_msgs``, ``nav_msgs``,
``geometry_msgs`` and ``builtin_interfaces``; the message modules are imported on first use, so
importing this module needs no ROS.

Conventions:
    * Images: colour ``rgb8`` or ``bgr8``; depth ``32FC1`` in metres (``nan`` invalid) or
      ``16UC1`` in millimetres (``0`` invalid); segmentation ``32SC1`` (object index, ``-1``
      none).
    * Intrinsics: ROS's ``K`` puts pixel centres on integers, vrpc on integers + 0.5, so
      ``cx_vrpc = K[2] + 0.5`` and ``cy_vrpc = K[5] + 0.5``.
    * Odometry: ``pose`` in the odometry frame, ``twist`` in the body frame (REP 105).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import VrpcError
from vrpc.robot import CameraIntrinsics, Pose2D, Twist


class MessageError(VrpcError):
    """A message vrpc cannot read (an unknown encoding, a size that does not match)."""


# ------------------------------------------------------------------------------------------ time


def stamp_s(stamp: Any) -> float:
    """A ``builtin_interfaces/Time`` as seconds."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def to_stamp(t_s: float) -> Any:
    """Seconds as a ``builtin_interfaces/Time`` (rounded to the nanosecond)."""
    from builtin_interfaces.msg import Time

    ns = round(t_s * 1e9)
    return Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))


# ---------------------------------------------------------------------------------------- images


def image_msg(array: NDArray[Any], encoding: str, t_s: float, frame_id: str) -> Any:
    """An ``sensor_msgs/Image`` of an array.

    The array is H×W×3 ``uint8`` (``rgb8``), H×W ``float32`` (``32FC1``), ``uint16``
    (``16UC1``) or ``int32`` (``32SC1``).
    """
    from sensor_msgs.msg import Image

    a = np.ascontiguousarray(array)
    msg = Image()
    msg.header.stamp = to_stamp(t_s)
    msg.header.frame_id = frame_id
    msg.height, msg.width = int(a.shape[0]), int(a.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = int(a.strides[0])
    msg.data = a.tobytes()
    return msg


_DTYPES = {"rgb8": (np.uint8, 3), "bgr8": (np.uint8, 3), "32FC1": (np.float32, 1),
           "16UC1": (np.uint16, 1), "32SC1": (np.int32, 1), "mono16": (np.uint16, 1)}


def image_array(msg: Any) -> NDArray[Any]:
    """The pixels of an ``sensor_msgs/Image`` (a view of its data where the rows are packed).

    Raises:
        MessageError: an encoding this module does not read, or a size that does not match.
    """
    if msg.encoding not in _DTYPES:
        raise MessageError(f"image encoding {msg.encoding!r} is not one of "
                           f"{', '.join(_DTYPES)}")
    dtype, ch = _DTYPES[msg.encoding]
    dt = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    h, w = int(msg.height), int(msg.width)
    row = w * ch * dt.itemsize
    buf = np.frombuffer(memoryview(msg.data), dtype=np.uint8)
    if msg.step < row or buf.size < h * msg.step:
        raise MessageError(f"image {w}×{h} {msg.encoding}: {buf.size} bytes, step "
                           f"{msg.step}, expected at least {h * row}")
    rows = buf[: h * msg.step].reshape(h, msg.step)[:, :row]
    out = np.ascontiguousarray(rows).view(dt).reshape((h, w, ch) if ch > 1 else (h, w))
    return out.astype(dtype, copy=False)


def colour_array(msg: Any) -> NDArray[np.uint8]:
    """An H×W×3 RGB image from an ``rgb8`` or ``bgr8`` message."""
    a = image_array(msg)
    if msg.encoding == "bgr8":
        a = a[:, :, ::-1]
    if a.ndim != 3:
        raise MessageError(f"colour image with encoding {msg.encoding!r}; expected rgb8 or bgr8")
    return np.ascontiguousarray(a, dtype=np.uint8)


def depth_array(msg: Any, range_m: float = math.inf) -> NDArray[np.float32]:
    """An H×W depth image [m], ``nan`` where invalid (``0``, non-finite, beyond ``range_m``)."""
    a = image_array(msg)
    if a.ndim != 2 or msg.encoding not in ("32FC1", "16UC1", "mono16"):
        raise MessageError(f"depth image with encoding {msg.encoding!r}; expected 32FC1 [m] "
                           f"or 16UC1 [mm]")
    d = a.astype(np.float32) * np.float32(0.001) if a.dtype == np.uint16 else a.astype(np.float32)
    bad = ~np.isfinite(d) | (d <= 0) | (d > range_m)
    if bad.any():
        d = np.where(bad, np.float32(np.nan), d)
    return d


# ------------------------------------------------------------------------------------ intrinsics


def camera_info_msg(k: CameraIntrinsics, t_s: float, frame_id: str) -> Any:
    """A ``sensor_msgs/CameraInfo`` (plumb-bob model, no distortion) of vrpc intrinsics."""
    from sensor_msgs.msg import CameraInfo

    msg = CameraInfo()
    msg.header.stamp = to_stamp(t_s)
    msg.header.frame_id = frame_id
    msg.width, msg.height = int(k.width), int(k.height)
    cx, cy = k.cx - 0.5, k.cy - 0.5
    msg.distortion_model = "plumb_bob"
    msg.d = [0.0] * 5
    msg.k = [k.fx, 0.0, cx, 0.0, k.fy, cy, 0.0, 0.0, 1.0]
    msg.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    msg.p = [k.fx, 0.0, cx, 0.0, 0.0, k.fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return msg


def intrinsics(msg: Any, range_m: float = 8.0, near_m: float = 0.05) -> CameraIntrinsics:
    """Vrpc intrinsics of a ``sensor_msgs/CameraInfo`` (distortion is ignored: rectified images).

    Raises:
        MessageError: a zero size or focal length.
    """
    k = list(msg.k)
    if msg.width <= 0 or msg.height <= 0 or k[0] <= 0 or k[4] <= 0:
        raise MessageError(f"camera_info: size {msg.width}×{msg.height}, fx {k[0]}, fy {k[4]}")
    return CameraIntrinsics(int(msg.width), int(msg.height), float(k[0]), float(k[4]),
                            float(k[2]) + 0.5, float(k[5]) + 0.5, range_m, near_m)


# ------------------------------------------------------------------------------ poses and twists


def quaternion_matrix(x: float, y: float, z: float, w: float) -> NDArray[np.float64]:
    """The 3×3 rotation of a unit quaternion (normalised first)."""
    n = math.sqrt(x * x + y * y + z * z + w * w) or 1.0
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_quaternion(r: NDArray[np.float64]) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` of a 3×3 rotation matrix (Shepperd's method, ``w >= 0``)."""
    t = float(np.trace(r))
    if t > 0:
        s = 2.0 * math.sqrt(t + 1.0)
        q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4)
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        v = [0.0, 0.0, 0.0]
        v[i] = s / 4
        v[j] = (r[j, i] + r[i, j]) / s
        v[k] = (r[k, i] + r[i, k]) / s
        q = (v[0], v[1], v[2], (r[k, j] - r[j, k]) / s)
    x, y, z, w = (float(a) for a in q)
    return (-x, -y, -z, -w) if w < 0 else (x, y, z, w)


def yaw_of(r: NDArray[np.float64]) -> float:
    """The heading of a rotation: the angle of its x axis in the map's xy plane [rad]."""
    return math.atan2(float(r[1, 0]), float(r[0, 0]))


def odometry_msg(pose: Pose2D, z_m: float, velocity: Twist, t_s: float, frame_id: str,
                 child_frame_id: str, rotation: NDArray[np.float64] | None = None) -> Any:
    """A ``nav_msgs/Odometry``: the pose (yaw, or a full ``rotation``) at height ``z_m``."""
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.stamp = to_stamp(t_s)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    p = msg.pose.pose
    p.position.x, p.position.y, p.position.z = float(pose.x), float(pose.y), float(z_m)
    if rotation is None:
        qx, qy, qz, qw = 0.0, 0.0, math.sin(pose.yaw / 2.0), math.cos(pose.yaw / 2.0)
    else:
        qx, qy, qz, qw = matrix_quaternion(rotation)
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = qx, qy, qz, qw
    msg.twist.twist.linear.x = float(velocity.vx)
    msg.twist.twist.linear.y = float(velocity.vy)
    msg.twist.twist.angular.z = float(velocity.wz)
    return msg


def odometry_pose(msg: Any) -> tuple[NDArray[np.float64], Twist]:
    """The 4×4 transform odom ← base and the body-frame velocity of a ``nav_msgs/Odometry``."""
    p = msg.pose.pose
    t = np.eye(4)
    o = p.orientation
    t[:3, :3] = quaternion_matrix(o.x, o.y, o.z, o.w)
    t[:3, 3] = (p.position.x, p.position.y, p.position.z)
    tw = msg.twist.twist
    return t, Twist(float(tw.linear.x), float(tw.linear.y), float(tw.angular.z))


def twist_msg(twist: Twist) -> Any:
    """A ``geometry_msgs/Twist`` of a planar twist."""
    from geometry_msgs.msg import Twist as TwistMsg

    msg = TwistMsg()
    msg.linear.x, msg.linear.y, msg.angular.z = (float(v) for v in twist.as_tuple())
    return msg


def twist_of(msg: Any) -> Twist:
    """The planar part of a ``geometry_msgs/Twist`` (non-finite values become 0)."""
    vals = (msg.linear.x, msg.linear.y, msg.angular.z)
    return Twist(*(float(v) if math.isfinite(v) else 0.0 for v in vals))


__all__ = [
    "MessageError",
    "camera_info_msg",
    "colour_array",
    "depth_array",
    "image_array",
    "image_msg",
    "intrinsics",
    "matrix_quaternion",
    "odometry_msg",
    "odometry_pose",
    "quaternion_matrix",
    "stamp_s",
    "to_stamp",
    "twist_msg",
    "twist_of",
    "yaw_of",
]
