"""Topic and frame names of the ROS 2 interface, the camera's extrinsics, and the QoS profiles.

Every name is a parameter (``shared/DESIGN.md``, "ROS 2"); :class:`Topics` holds the defaults.
Sensor streams use the sensor-data QoS (best effort, a short queue: a late frame is worth less
than the next one); commands are reliable; the segmentation's class table and the camera's
intrinsics are latched (transient local), so a late subscriber still gets them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import DependencyNotInstalled


@dataclass(frozen=True)
class Topics:
    """The topic and frame names (relative names resolve in the node's namespace).

    Attributes:
        color: Colour image (``sensor_msgs/Image``, ``rgb8``/``bgr8``).
        depth: Depth image aligned with the colour image (``32FC1`` [m] or ``16UC1`` [mm]).
        camera_info: The camera's intrinsics (``sensor_msgs/CameraInfo``).
        segmentation: Instance segmentation (``32SC1``), from simulators only.
        segmentation_classes: Object index → class name of the segmentation (``std_msgs/String``,
            JSON), from simulators only.
        odom: Odometry (``nav_msgs/Odometry``).
        bumper: Contact sensor fired since the last message (``std_msgs/Bool``), optional.
        fallen: The body has fallen (``std_msgs/Bool``), optional.
        cmd_vel: Velocity command (``geometry_msgs/Twist``, body frame).
        gait: Gait command (``std_msgs/String``: ``trot`` or ``walk``).
        events: The mission's events (``std_msgs/String``, one JSON event each).
        state: The mission's state each tick (``std_msgs/String``, JSON: time, NBA state, mode,
            subtask, goal, gait).
        objects: The believed objects (``visualization_msgs/MarkerArray``).
        clock: The simulator's clock (``rosgraph_msgs/Clock``).
        odom_frame: Frame of the odometry's pose.
        base_frame: The robot's base frame.
        camera_frame: The camera's optical frame.
        map_frame: The frame of the mission's map (markers).
    """

    color: str = "camera/color/image_raw"
    depth: str = "camera/depth/image_raw"
    camera_info: str = "camera/color/camera_info"
    segmentation: str = "camera/segmentation"
    segmentation_classes: str = "camera/segmentation/classes"
    odom: str = "odom"
    bumper: str = "bumper"
    fallen: str = "fallen"
    cmd_vel: str = "cmd_vel"
    gait: str = "gait"
    events: str = "vrpc/events"
    state: str = "vrpc/state"
    objects: str = "vrpc/objects"
    clock: str = "/clock"
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    camera_frame: str = "camera_color_optical_frame"
    map_frame: str = "map"

    @staticmethod
    def names() -> tuple[str, ...]:
        """The attribute names (for parameters and flags)."""
        return tuple(f.name for f in fields(Topics))

    def with_overrides(self, overrides: dict[str, str]) -> Topics:
        """These names with some replaced (``{"odom": "/a1/odom"}``)."""
        return Topics(**{**self.__dict__, **overrides})


@dataclass(frozen=True)
class CameraExtrinsics:
    """Where the camera's optical frame sits on the base (base_link → camera).

    The optical axis points forward, tilted down by ``pitch_deg``; image x to the right, y down.
    The default is the simulated kinematic base's camera (0.22 m ahead, 0.03 m above the base's
    centre, level).

    Attributes:
        x: Forward offset [m].
        y: Leftward offset [m].
        z: Upward offset [m].
        pitch_deg: Downward tilt of the optical axis [deg].
    """

    x: float = 0.22
    y: float = 0.0
    z: float = 0.03
    pitch_deg: float = 0.0

    def matrix(self) -> NDArray[np.float64]:
        """The 4×4 transform base ← camera (OpenCV optical axes)."""
        p = math.radians(self.pitch_deg)
        z_cam = np.array([math.cos(p), 0.0, -math.sin(p)])
        x_cam = np.array([0.0, -1.0, 0.0])
        t = np.eye(4)
        t[:3, :3] = np.column_stack([x_cam, np.cross(z_cam, x_cam), z_cam])
        t[:3, 3] = (self.x, self.y, self.z)
        return t


def require_rclpy() -> Any:
    """The ``rclpy`` module.

    Raises:
        DependencyNotInstalled: the ROS 2 wheels are missing (``pip install 'vrpc[ros2]'``).
    """
    try:
        import rclpy
    except ImportError as exc:
        raise DependencyNotInstalled("the ROS 2 bridge (rclpy)", "ros2") from exc
    return rclpy


@contextmanager
def ros_context() -> Iterator[Any]:
    """A fresh ``rclpy`` context, initialised without signal handlers, shut down on exit.

    The caller's program keeps its own Ctrl-C handling (a ``KeyboardInterrupt``), and a
    node can run in any thread.

    Raises:
        DependencyNotInstalled: the ROS 2 wheels are missing.
    """
    rclpy = require_rclpy()
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.context.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


def sensor_qos() -> Any:
    """Best effort, keep the last 5 (``rclpy.qos.qos_profile_sensor_data``)."""
    from rclpy.qos import qos_profile_sensor_data

    return qos_profile_sensor_data


def command_qos() -> Any:
    """Reliable, keep the last 10."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def latched_qos() -> Any:
    """Reliable, transient local, keep the last 1 (a late subscriber gets the last message)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def drain(executor: Any, timeout_s: float = 0.0, limit: int = 256) -> int:
    """Run the callbacks that are ready (waiting up to ``timeout_s`` [s] for the first one).

    Returns:
        How many callbacks ran (at most ``limit``).
    """
    from rclpy.executors import ShutdownException, TimeoutException

    ran = 0
    timeout = timeout_s
    while ran < limit:
        try:
            handler, _, _ = executor.wait_for_ready_callbacks(timeout_sec=timeout)
        except (TimeoutException, ShutdownException):
            break
        handler()
        exc = handler.exception()
        if exc is not None:
            raise exc
        ran += 1
        timeout = 0.0
    return ran


def ros_environment() -> dict[str, str]:
    """The ROS variables in force (domain id, discovery range), for messages and logs."""
    keys = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOCALHOST_ONLY",
            "RMW_IMPLEMENTATION")
    return {k: os.environ[k] for k in keys if k in os.environ}


__all__ = ["CameraExtrinsics", "Topics", "command_qos", "drain", "latched_qos", "require_rclpy",
           "ros_context", "ros_environment", "sensor_qos"]
