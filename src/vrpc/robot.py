"""The one door between the robot's mind and its body.

The mind (:mod:`vrpc.perceive`, :mod:`vrpc.plan`, :mod:`vrpc.control.policy`, :mod:`vrpc.mission`)
sees the world only through :class:`SensorFrame` values returned by :meth:`Robot.sense`, and moves
the body only through :meth:`Robot.act`. Simulated robots (:mod:`vrpc.sim`) and, later, a ROS 2
bridge implement :class:`Robot`.

Frames and conventions:
    * Map frame: x east, y north, z up [m]; yaw counter-clockwise from +x [rad].
    * Body frame: x forward, y left, z up.
    * Camera frame (OpenCV): x right, y down, z along the optical axis.
      ``SensorFrame.camera_pose`` is the 4×4 homogeneous transform map ← camera.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

Channel = Literal["rgb", "depth", "segmentation"]
"""A camera channel a robot can be asked to render."""

GaitName = Literal["trot", "walk"]
"""The gaits a robot body accepts by name (``vrpc.control.gait`` holds their parameters)."""

NO_OBJECT = -1
"""Segmentation value of a pixel that shows no object (floor, walls, furniture, sky)."""


@dataclass(frozen=True)
class Twist:
    """A planar velocity command in the body frame.

    Attributes:
        vx: Forward speed [m/s].
        vy: Leftward speed [m/s].
        wz: Yaw rate, counter-clockwise [rad/s].
    """

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0

    def as_tuple(self) -> tuple[float, float, float]:
        """``(vx, vy, wz)``."""
        return (self.vx, self.vy, self.wz)


@dataclass(frozen=True)
class VelocityLimits:
    """Command limits of a gait in the body frame (:data:`vrpc.control.gait.GAITS` has the table).

    Attributes:
        vx_min: Most backward forward speed [m/s] (negative).
        vx_max: Largest forward speed [m/s].
        vy_max: Largest sideways speed, either side [m/s].
        wz_max: Largest yaw rate, either way [rad/s].
    """

    vx_min: float
    vx_max: float
    vy_max: float
    wz_max: float

    def clamp(self, vx: float, vy: float, wz: float) -> tuple[float, float, float]:
        """The command ``(vx, vy, wz)`` clamped into the limits, component by component."""
        return (
            min(max(vx, self.vx_min), self.vx_max),
            min(max(vy, -self.vy_max), self.vy_max),
            min(max(wz, -self.wz_max), self.wz_max),
        )

    def fit_scale(self, vx: float, vy: float) -> float:
        """The largest ``k`` in [0, 1] with ``k·(vx, vy)`` inside the planar limits.

        Scaling the planar velocity as a whole keeps its direction (a side-step stays a
        side-step), unlike :meth:`clamp`.
        """
        k = 1.0
        if vx > self.vx_max:
            k = min(k, self.vx_max / vx)
        elif vx < self.vx_min:
            k = min(k, self.vx_min / vx)
        if abs(vy) > self.vy_max:
            k = min(k, self.vy_max / abs(vy))
        return k

    def fit(self, twist: Twist) -> Twist:
        """``twist`` with its planar part scaled into the limits and its yaw rate clamped."""
        k = self.fit_scale(twist.vx, twist.vy)
        return Twist(twist.vx * k, twist.vy * k,
                     min(max(twist.wz, -self.wz_max), self.wz_max))

    def intersect(self, other: VelocityLimits) -> VelocityLimits:
        """The limits that satisfy both."""
        return VelocityLimits(max(self.vx_min, other.vx_min), min(self.vx_max, other.vx_max),
                              min(self.vy_max, other.vy_max), min(self.wz_max, other.wz_max))


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the map frame: position [m] and yaw [rad]."""

    x: float
    y: float
    yaw: float

    @property
    def xy(self) -> tuple[float, float]:
        """The position ``(x, y)`` [m]."""
        return (self.x, self.y)

    def to_body(self, px: float, py: float) -> tuple[float, float]:
        """A map-frame point expressed in this pose's body frame [m]."""
        dx, dy = px - self.x, py - self.y
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (c * dx + s * dy, -s * dx + c * dy)


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a depth camera.

    Attributes:
        width: Image width [px].
        height: Image height [px].
        fx: Focal length along x [px].
        fy: Focal length along y [px].
        cx: Principal point x [px] (pixel centres at integer + 0.5 convention: ``cx = width / 2``).
        cy: Principal point y [px].
        range_m: Largest valid depth [m]; farther returns are invalid.
        near_m: Smallest valid depth [m].
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    range_m: float = 8.0
    near_m: float = 0.05

    @staticmethod
    def from_fov(
        width: int, height: int, fov_deg: float, range_m: float = 8.0, near_m: float = 0.05
    ) -> CameraIntrinsics:
        """Square-pixel intrinsics from the *vertical* field of view ``fov_deg`` [deg].

        ``fy = (height / 2) / tan(fov / 2)``, ``fx = fy`` (MuJoCo's ``fovy`` convention).
        """
        f = 0.5 * height / math.tan(math.radians(fov_deg) / 2.0)
        return CameraIntrinsics(width, height, f, f, width / 2.0, height / 2.0, range_m, near_m)

    def matrix(self) -> NDArray[np.float64]:
        """The 3×3 camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True, eq=False)
class SensorFrame:
    """Everything the robot's mind receives at one tick.

    Attributes:
        t: Time of the frame [s] (simulation clock for simulated robots).
        pose: Base pose estimate in the map frame (odometry / localisation).
        base_height_m: Height of the base above the map's z = 0 [m].
        velocity: Base velocity estimate in the body frame.
        camera_pose: 4×4 transform map ← camera (OpenCV camera axes), or ``None`` when no image.
        intrinsics: The camera's intrinsics.
        rgb: H×W×3 uint8 image, or ``None`` when not rendered.
        depth: H×W float32 depth along the optical axis [m]; invalid pixels are ``nan``.
        segmentation: H×W int32 object index per pixel (``NO_OBJECT`` where none), simulators only.
        segmentation_classes: Object index → class name for ``segmentation``, simulators only.
        gait: The gait the body is currently using.
        bumped: The body's contact sensor fired since the last frame (a collision).
        fallen: The body's IMU says it has fallen (legged robots).
        dropped: The camera frame was dropped this tick (images are ``None``).
    """

    t: float
    pose: Pose2D
    intrinsics: CameraIntrinsics
    base_height_m: float = 0.0
    velocity: Twist = field(default_factory=Twist)
    camera_pose: NDArray[np.float64] | None = None
    rgb: NDArray[np.uint8] | None = None
    depth: NDArray[np.float32] | None = None
    segmentation: NDArray[np.int32] | None = None
    segmentation_classes: Mapping[int, str] | None = None
    gait: GaitName = "trot"
    bumped: bool = False
    fallen: bool = False
    dropped: bool = False


@runtime_checkable
class Robot(Protocol):
    """A robot body: sensed through frames, driven by twists and gait names."""

    @property
    def time_s(self) -> float:
        """The body's clock [s]."""
        ...

    def sense(self) -> SensorFrame:
        """The latest sensor frame (images as configured for this robot's camera)."""
        ...

    def act(self, twist: Twist, gait: GaitName) -> None:
        """Set the command that holds until the next :meth:`act`.

        Args:
            twist: Desired body-frame velocity; the body clamps it to its own limits.
            gait: The gait to use; a legged body switches at a safe phase.
        """
        ...

    def step(self, duration_s: float) -> None:
        """Advance the body (and, in simulation, the world) by ``duration_s`` [s]."""
        ...
