"""``RosRobot``: a :class:`~vrpc.robot.Robot` whose body is on the other side of ROS 2 topics.

It subscribes the camera (colour, aligned depth, ``CameraInfo``; the segmentation and its class
table from simulators), the odometry and the optional bumper and fallen flags, and publishes the
twist on ``cmd_vel`` and the gait name on ``gait``. Its clock is the robot's: a frame's time is
the odometry's stamp, counted from the first odometry message (so wall-clock stamps of a real
robot and a simulator's clock with ``use_sim_time`` both work).

* :meth:`RosRobot.sense` returns the newest odometry as the pose and, when a new camera frame has
  come (depth with, at the same stamp, every other channel asked for), its images, with the
  camera pose map ← base (the odometry at the image's stamp) ← camera (the extrinsics).
* :meth:`RosRobot.step` waits until the odometry's clock has advanced by ``duration_s``; in
  ``lockstep`` (a simulator that advances one step per command) it also waits for the camera
  frame due at that time, so the mind sees what it would see in process.
* Missing sensors at the start raise a :class:`~vrpc.errors.VrpcError` naming the topic;
  odometry that stops (wall clock) or a camera that stops (robot clock) sets :attr:`fault`,
  sends a stop, and returns, never hangs: the mind node turns the fault into an event and a
  failed mission.

The odometry's frame is aligned with the map at the first message: that pose is the mission's
start (``align_start``), or the odometry is already in the map frame.
"""

from __future__ import annotations

import json
import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import VrpcError
from vrpc.robot import CameraIntrinsics, GaitName, Pose2D, SensorFrame, Twist
from vrpc.ros2.convert import (
    colour_array,
    depth_array,
    image_array,
    intrinsics,
    odometry_pose,
    stamp_s,
    twist_msg,
    yaw_of,
)
from vrpc.ros2.topics import (
    CameraExtrinsics,
    Topics,
    command_qos,
    drain,
    latched_qos,
    sensor_qos,
)


@dataclass(frozen=True)
class RosRobotConfig:
    """How :class:`RosRobot` reads and drives the robot.

    Attributes:
        topics: Topic and frame names.
        camera: The camera's pose on the base.
        colour: Subscribe the colour image (a learned detector reads it).
        segmentation: Subscribe the segmentation and its classes (the simulated detector).
        range_m: Depth beyond this is invalid [m].
        lockstep: The body advances one step per command; :meth:`RosRobot.step` also waits
            for the camera frame due (``camera_hz``).
        reliable_sensors: Subscribe the sensors reliably (the publisher must be reliable too:
            ``vrpc ros2 sim --lockstep`` is); else best effort, which matches any publisher.
        camera_hz: The camera's rate [Hz] (lockstep only).
        align_start: The first odometry pose is the mission's start (else odom = map).
        startup_timeout_s: Wall time to wait for the first odometry and camera [s].
        stale_after_s: Wall time without odometry after which the robot is stopped [s].
        camera_stale_s: Robot time without a camera frame after which it is stopped [s].
        pair_tolerance_s: Largest stamp difference between the channels of one frame [s].
        lockstep_image_wait_s: Wall time a lockstep step waits for a due camera frame [s].
    """

    topics: Topics = field(default_factory=Topics)
    camera: CameraExtrinsics = field(default_factory=CameraExtrinsics)
    colour: bool = False
    segmentation: bool = True
    range_m: float = 8.0
    lockstep: bool = False
    reliable_sensors: bool = False
    camera_hz: float = 10.0
    align_start: bool = True
    startup_timeout_s: float = 30.0
    stale_after_s: float = 3.0
    camera_stale_s: float = 3.0
    pair_tolerance_s: float = 0.005
    lockstep_image_wait_s: float = 2.0


@dataclass
class LinkStats:
    """What crossed the link so far (for benchmarks and the summary).

    Attributes:
        frames_received: Depth images received.
        frames_used: Camera frames handed to the mind.
        transport_ms: Per used frame, receive minus source time stamp of its depth [ms].
        decisions: Per used frame ``(image stamp [s, as in the message], wall time of the
            command that followed [s, epoch])``.
    """

    frames_received: int = 0
    frames_used: int = 0
    transport_ms: list[float] = field(default_factory=list)
    decisions: list[tuple[float, float]] = field(default_factory=list)


@dataclass
class _Odom:
    stamp: float
    base: NDArray[np.float64]
    velocity: Twist


class RosRobot:
    """A robot over ROS 2 topics; implements :class:`~vrpc.robot.Robot`.

    Args:
        node: The ``rclpy`` node to subscribe and publish with (the caller spins nothing: this
            robot spins its own executor in :meth:`sense` and :meth:`step`).
        start: The mission's start pose in the map frame.
        config: Topics, extrinsics, time-outs.

    Attributes:
        fault: Why the robot was stopped (a stale sensor), or ``None``.
        stats: What crossed the link.
    """

    def __init__(self, node: Any, start: Pose2D, config: RosRobotConfig | None = None) -> None:
        from nav_msgs.msg import Odometry
        from rclpy.executors import SingleThreadedExecutor
        from sensor_msgs.msg import CameraInfo, Image
        from std_msgs.msg import Bool, String

        self.node = node
        self.config = cfg = config or RosRobotConfig()
        self.start = start
        self.fault: str | None = None
        self.stats = LinkStats()
        self._string = String
        tp = cfg.topics
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(node)
        self._odom: deque[_Odom] = deque(maxlen=400)
        self._odom_wall = -math.inf
        self._t0: float | None = None
        self._map_odom = np.eye(4)
        self._base_cam = cfg.camera.matrix()
        self._images: dict[str, deque[tuple[float, Any]]] = {}
        self._info: Any = None
        self._intr: CameraIntrinsics | None = None
        self._classes: dict[int, str] | None = None
        self._bumped = False
        self._fallen = False
        self._last_frame_stamp = -math.inf
        self._last_t = 0.0
        self._next_frame_t = 0.0
        self._gait: GaitName = "trot"
        self._pending_decision: float | None = None
        self._transport: tuple[float, float] | None = None
        self.channels = ["depth"] + (["rgb"] if cfg.colour else []) + (
            ["segmentation"] if cfg.segmentation else [])
        qos = command_qos() if cfg.reliable_sensors else sensor_qos()
        sub = node.create_subscription
        self._subs = [
            sub(Odometry, tp.odom, self._on_odom, qos),
            sub(CameraInfo, tp.camera_info, self._on_info, qos),
            sub(Image, tp.depth, lambda m, i: self._on_image("depth", m, i), qos),
            sub(Bool, tp.bumper, self._on_bumper, qos),
            sub(Bool, tp.fallen, self._on_fallen, qos),
        ]
        if cfg.colour:
            self._subs.append(sub(Image, tp.color, lambda m, i: self._on_image("rgb", m, i), qos))
        if cfg.segmentation:
            self._subs.append(sub(Image, tp.segmentation,
                                  lambda m, i: self._on_image("segmentation", m, i), qos))
            self._subs.append(sub(String, tp.segmentation_classes, self._on_classes,
                                  latched_qos()))
        for ch in self.channels:
            self._images[ch] = deque(maxlen=6)
        self._cmd_pub = node.create_publisher(type(twist_msg(Twist())), tp.cmd_vel,
                                              command_qos())
        self._gait_pub = node.create_publisher(String, tp.gait, command_qos())

    # ------------------------------------------------------------------ callbacks
    def _on_odom(self, msg: Any) -> None:
        base, vel = odometry_pose(msg)
        st = stamp_s(msg.header.stamp)
        if self._odom and st <= self._odom[-1].stamp:
            if st < self._odom[-1].stamp - 1.0:  # the clock jumped back: a restarted source
                self._odom.clear()
            else:
                self._odom_wall = time.monotonic()  # a repeat: the link is alive
                return
        if self._t0 is None:
            self._t0 = st
            if self.config.align_start:
                self._map_odom = _planar(self.start) @ np.linalg.inv(_flat(base))
        self._odom.append(_Odom(st, base, vel))
        self._odom_wall = time.monotonic()

    def _on_info(self, msg: Any) -> None:
        self._info = msg

    def _on_image(self, channel: str, msg: Any, info: Any) -> None:
        st = stamp_s(msg.header.stamp)
        q = self._images[channel]
        if q and any(abs(s - st) < 1e-9 for s, _ in q):
            return
        q.append((st, msg))
        if channel == "depth":
            self.stats.frames_received += 1
            src, rcv = info.get("source_timestamp", 0), info.get("received_timestamp", 0)
            if src and rcv:
                self._transport = (st, (rcv - src) * 1e-6)

    def _on_classes(self, msg: Any) -> None:
        try:
            table = json.loads(msg.data)
            self._classes = {int(k): str(v) for k, v in table.items()}
        except (ValueError, AttributeError):
            self.node.get_logger().warning(f"bad segmentation class table: {msg.data[:80]!r}")

    def _on_bumper(self, msg: Any) -> None:
        self._bumped = self._bumped or bool(msg.data)

    def _on_fallen(self, msg: Any) -> None:
        self._fallen = bool(msg.data)

    # ------------------------------------------------------------------ spinning
    def _spin(self, timeout_s: float = 0.0) -> None:
        drain(self._executor, timeout_s)

    def wait_ready(self) -> None:
        """Wait for the first odometry, camera info and camera frame.

        Raises:
            VrpcError: one of them did not come within ``startup_timeout_s`` (names the topic).
        """
        cfg = self.config
        end = time.monotonic() + cfg.startup_timeout_s
        while time.monotonic() < end:
            self._spin(0.05)
            if self._odom and self._info is not None and self._images["depth"] and (
                    not cfg.segmentation or self._classes is not None):
                self._intr = intrinsics(self._info, cfg.range_m)
                return
        tp = cfg.topics
        missing = [name for name, ok in (
            (tp.odom, bool(self._odom)), (tp.camera_info, self._info is not None),
            (tp.depth, bool(self._images["depth"])),
            (tp.segmentation_classes, not cfg.segmentation or self._classes is not None))
            if not ok]
        raise VrpcError(f"no message on {', '.join(self._resolved(m) for m in missing)} within "
                        f"{cfg.startup_timeout_s:g} s (is the robot or 'vrpc ros2 sim' running, "
                        f"with the same ROS_DOMAIN_ID?)")

    def _resolved(self, topic: str) -> str:
        try:
            return str(self.node.resolve_topic_name(topic))
        except Exception:  # resolution is a nicety for the message
            return topic

    # ------------------------------------------------------------------ Robot protocol
    @property
    def time_s(self) -> float:
        """The robot's clock: the newest odometry stamp since the first one [s]."""
        if not self._odom or self._t0 is None:
            return 0.0
        return self._odom[-1].stamp - self._t0

    def sense(self) -> SensorFrame:
        """The newest odometry, and the newest camera frame not handed out before."""
        if self._intr is None:
            self.wait_ready()
        assert self._intr is not None and self._t0 is not None
        self._spin(0.0)
        od = self._odom[-1]
        t = od.stamp - self._t0
        if self._last_t == 0.0 and self._next_frame_t == 0.0:  # the first frame is now
            hz = self.config.camera_hz
            self._next_frame_t = (math.floor(t * hz + 1e-9) + 1) / hz
        self._last_t = t
        pose3 = self._map_odom @ od.base
        pose = Pose2D(float(pose3[0, 3]), float(pose3[1, 3]), yaw_of(pose3[:3, :3]))
        images = self._take_frame()
        bumped, self._bumped = self._bumped, False
        if images is None:
            return SensorFrame(t=t, pose=pose, intrinsics=self._intr,
                               base_height_m=float(pose3[2, 3]), velocity=od.velocity,
                               gait=self._gait, bumped=bumped, fallen=self._fallen)
        stamp, arrays = images
        cam = self._map_odom @ self._odom_at(stamp).base @ self._base_cam
        seg = arrays.get("segmentation")
        return SensorFrame(
            t=t, pose=pose, intrinsics=self._intr, base_height_m=float(pose3[2, 3]),
            velocity=od.velocity, camera_pose=cam, rgb=arrays.get("rgb"),
            depth=arrays["depth"], segmentation=seg,
            segmentation_classes=dict(self._classes) if seg is not None and self._classes
            else None, gait=self._gait, bumped=bumped, fallen=self._fallen)

    def act(self, twist: Twist, gait: GaitName) -> None:
        """Publish the gait, then the twist."""
        self._gait = gait
        self._gait_pub.publish(self._string(data=gait))
        self._cmd_pub.publish(twist_msg(twist))
        if self._pending_decision is not None:
            self.stats.decisions.append((self._pending_decision, time.time()))
            self._pending_decision = None

    def step(self, duration_s: float) -> None:
        """Wait until the robot's clock has advanced by ``duration_s`` [s] (see the module)."""
        if self.fault is not None:
            return
        cfg = self.config
        target = self._last_t + duration_s - 1e-6
        began = time.monotonic()  # a slow tick of the mind is not the robot's fault
        while self.time_s < target:
            self._spin(0.02)
            if time.monotonic() - max(self._odom_wall, began) > cfg.stale_after_s:
                self._stop(f"no odometry on {self._resolved(cfg.topics.odom)} for "
                           f"{cfg.stale_after_s:g} s")
                return
        if cfg.lockstep:
            self._await_due_frame()
        newest = self._images["depth"][-1][0] if self._images["depth"] else -math.inf
        assert self._t0 is not None
        if self.time_s - (newest - self._t0) > cfg.camera_stale_s:
            self._stop(f"no camera frame on {self._resolved(cfg.topics.depth)} for "
                       f"{cfg.camera_stale_s:g} s")

    def stop(self) -> None:
        """Send a zero twist (idempotent)."""
        self._cmd_pub.publish(twist_msg(Twist()))

    def close(self) -> None:
        """Stop the robot and leave its node (the node is the caller's to destroy)."""
        try:
            self.stop()
            self._spin(0.05)
        finally:
            self._executor.remove_node(self.node)
            self._executor.shutdown(timeout_sec=0.5)

    # ------------------------------------------------------------------ internals
    def _stop(self, why: str) -> None:
        self.fault = why
        self.stop()
        self.node.get_logger().error(f"stopping the robot: {why}")

    def _await_due_frame(self) -> None:
        assert self._t0 is not None
        t = self.time_s
        if t < self._next_frame_t - 1e-9:
            return
        period = 1.0 / self.config.camera_hz
        self._next_frame_t = (math.floor(t / period + 1e-9) + 1) * period
        want = self._odom[-1].stamp
        end = time.monotonic() + self.config.lockstep_image_wait_s
        while time.monotonic() < end:
            if self._complete(want) is not None:
                return
            self._spin(0.01)

    def _complete(self, stamp: float) -> dict[str, Any] | None:
        tol = self.config.pair_tolerance_s
        found: dict[str, Any] = {}
        for ch in self.channels:
            match = [m for s, m in self._images[ch] if abs(s - stamp) <= tol]
            if not match:
                return None
            found[ch] = match[-1]
        return found

    def _take_frame(self) -> tuple[float, dict[str, Any]] | None:
        for stamp, _ in reversed(self._images["depth"]):
            if stamp <= self._last_frame_stamp + 1e-9:
                return None
            msgs = self._complete(stamp)
            if msgs is None:
                continue
            self._last_frame_stamp = stamp
            arrays: dict[str, Any] = {"depth": depth_array(msgs["depth"], self.config.range_m)}
            if "rgb" in msgs:
                arrays["rgb"] = colour_array(msgs["rgb"])
            if "segmentation" in msgs:
                arrays["segmentation"] = image_array(msgs["segmentation"]).astype(np.int32)
            self.stats.frames_used += 1
            tr = self._transport
            if tr is not None and abs(tr[0] - stamp) < 1e-9:
                self.stats.transport_ms.append(tr[1])
            self._pending_decision = stamp
            return stamp, arrays
        return None

    def _odom_at(self, stamp: float) -> _Odom:
        best = self._odom[-1]
        for od in reversed(self._odom):
            if abs(od.stamp - stamp) < abs(best.stamp - stamp):
                best = od
            if od.stamp < stamp:
                break
        return best


def _planar(p: Pose2D) -> NDArray[np.float64]:
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    t = np.eye(4)
    t[:2, :2] = [[c, -s], [s, c]]
    t[:2, 3] = (p.x, p.y)
    return t


def _flat(base: NDArray[np.float64]) -> NDArray[np.float64]:
    """The planar part of a 3-D pose (position x, y and heading; height and tilt dropped)."""
    return _planar(Pose2D(float(base[0, 3]), float(base[1, 3]), yaw_of(base[:3, :3])))


__all__ = ["LinkStats", "RosRobot", "RosRobotConfig"]
