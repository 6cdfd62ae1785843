"""The simulator as a ROS 2 node: a simulated body publishes a robot's topics and obeys commands.

:class:`SimNode` wraps a simulated :class:`~vrpc.robot.Robot` (the kinematic base or the A1). It
publishes, from the body's own frames: the odometry (its drifting estimate, never the truth),
and at the camera's rate the colour and depth images, ``CameraInfo`` and the segmentation
(simulators only; its class table latched), plus the bumper and fallen flags and the clock
(``/clock``, every message stamped with simulated time). It obeys ``cmd_vel`` and ``gait``.

Two ways to run:

* real time (``real_time_factor``): the world advances with the wall clock (times the factor),
  in steps of ``1 / odom_hz`` (longer ones, up to four, to catch up after a slow frame); a
  command older than ``cmd_timeout_s`` (wall) stops the body;
* ``lockstep``: the world advances one ``step_s`` per ``cmd_vel`` received, so a mind that
  commands once per tick sees exactly what it would see in process. While it waits, the node
  republishes its state every ``republish_s`` (a late subscriber still gets it).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from vrpc.mission.simulate import RobotName
from vrpc.robot import Channel, GaitName, SensorFrame, Twist
from vrpc.ros2.convert import camera_info_msg, image_msg, odometry_msg, to_stamp, twist_of
from vrpc.ros2.topics import Topics, command_qos, drain, latched_qos, sensor_qos
from vrpc.sim.odometry import OdometryConfig
from vrpc.world.scenario import Scenario


@dataclass(frozen=True)
class SimNodeConfig:
    """How :class:`SimNode` runs.

    Attributes:
        topics: Topic and frame names.
        lockstep: Advance one ``step_s`` per command (else real time).
        step_s: The lockstep step [s] (the mind's control period).
        odom_hz: Odometry rate in real time [Hz].
        real_time_factor: Simulated seconds per wall second (real time).
        cmd_timeout_s: Real time: a command older than this (wall) stops the body [s].
        republish_s: Lockstep: how often the state is sent again while waiting [s].
        max_time_s: Stop at this simulated time [s] (``None``: run until stopped).
        reliable: Publish the sensors reliably (``None``: as ``True``); a reliable publisher
            also serves best-effort subscribers, and a reliable subscriber loses no frame in
            transport (over loopback, best effort loses large images: ``benchmarks/ros2.py``).
    """

    topics: Topics = field(default_factory=Topics)
    lockstep: bool = False
    step_s: float = 0.1
    odom_hz: float = 50.0
    real_time_factor: float = 1.0
    cmd_timeout_s: float = 0.5
    republish_s: float = 0.2
    max_time_s: float | None = None
    reliable: bool | None = None


class SimNode:
    """A simulated body behind ROS 2 topics.

    Args:
        node: The ``rclpy`` node to publish and subscribe with.
        body: The simulated body (it must have ``compiled.classes`` for the segmentation).
        config: Mode and rates.
        on_publish: Called with ``(frame, wall time [s, epoch])`` after a camera frame is sent.

    Attributes:
        frames_published: Camera frames sent.
        commands: Commands received.
    """

    def __init__(self, node: Any, body: Any, config: SimNodeConfig | None = None,
                 on_publish: Callable[[SensorFrame, float], None] | None = None) -> None:
        from nav_msgs.msg import Odometry
        from rclpy.executors import SingleThreadedExecutor
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import CameraInfo, Image
        from std_msgs.msg import Bool, String

        self.node = node
        self.body = body
        self.config = cfg = config or SimNodeConfig()
        self.on_publish = on_publish
        self.frames_published = 0
        self.commands = 0
        self._bool, self._clock_msg = Bool, Clock
        tp = cfg.topics
        reliable = True if cfg.reliable is None else cfg.reliable
        qos = command_qos() if reliable else sensor_qos()
        pub = node.create_publisher
        self._pubs = {
            "odom": pub(Odometry, tp.odom, qos), "info": pub(CameraInfo, tp.camera_info, qos),
            "depth": pub(Image, tp.depth, qos), "rgb": pub(Image, tp.color, qos),
            "segmentation": pub(Image, tp.segmentation, qos),
            "bumper": pub(Bool, tp.bumper, qos), "fallen": pub(Bool, tp.fallen, qos),
            "clock": pub(Clock, tp.clock, qos),
        }
        classes = pub(String, tp.segmentation_classes, latched_qos())
        table = getattr(getattr(body, "compiled", None), "classes", {}) or {}
        classes.publish(String(data=json.dumps({str(k): v for k, v in table.items()})))
        self._classes_pub = classes
        self._cmd = Twist()
        self._gait: GaitName = "trot"
        self._cmd_wall = -math.inf
        self._new_cmds = 0
        self._subs = [
            node.create_subscription(type(_twist_proto()), tp.cmd_vel, self._on_cmd,
                                     command_qos()),
            node.create_subscription(String, tp.gait, self._on_gait, command_qos()),
        ]
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(node)
        self._last: list[tuple[str, Any]] = []
        self._camera: list[tuple[str, Any]] = []

    def _on_cmd(self, msg: Any) -> None:
        self._cmd = twist_of(msg)
        self._cmd_wall = time.monotonic()
        self._new_cmds += 1
        self.commands += 1

    def _on_gait(self, msg: Any) -> None:
        if msg.data in ("trot", "walk"):
            self._gait = msg.data
        else:
            self.node.get_logger().warning(f"unknown gait {msg.data!r} (trot or walk)")

    # ------------------------------------------------------------------ publishing
    def publish(self, frame: SensorFrame) -> None:
        """Send a frame: clock, camera (when it has images), then odometry and flags."""
        tp = self.config.topics
        t = frame.t
        msgs: list[tuple[str, Any]] = [("clock", self._clock_msg(clock=to_stamp(t)))]
        if frame.depth is not None:
            cam: list[tuple[str, Any]] = [
                ("info", camera_info_msg(frame.intrinsics, t, tp.camera_frame)),
                ("depth", image_msg(frame.depth, "32FC1", t, tp.camera_frame))]
            if frame.rgb is not None:
                cam.append(("rgb", image_msg(frame.rgb, "rgb8", t, tp.camera_frame)))
            if frame.segmentation is not None:
                cam.append(("segmentation", image_msg(frame.segmentation.astype("int32"),
                                                      "32SC1", t, tp.camera_frame)))
            msgs += cam
            self._camera = cam
        msgs += [("odom", odometry_msg(frame.pose, frame.base_height_m, frame.velocity, t,
                                       tp.odom_frame, tp.base_frame)),
                 ("bumper", self._bool(data=bool(frame.bumped))),
                 ("fallen", self._bool(data=bool(frame.fallen)))]
        for name, m in msgs:
            self._pubs[name].publish(m)
        self._last = msgs
        if frame.depth is not None:
            self.frames_published += 1
            if self.on_publish is not None:
                self.on_publish(frame, time.time())

    def _republish(self) -> None:
        names = {n for n, _ in self._last}
        extra = [] if "depth" in names else self._camera  # the last camera frame, once more
        for name, m in extra + self._last:
            self._pubs[name].publish(m)

    # ------------------------------------------------------------------ running
    def run(self, should_stop: Callable[[], bool] = lambda: False) -> None:
        """Run until ``should_stop()`` or ``max_time_s`` (lockstep or real time)."""
        self.publish(self.body.sense())
        if self.config.lockstep:
            self._run_lockstep(should_stop)
        else:
            self._run_real_time(should_stop)

    def _done(self, should_stop: Callable[[], bool]) -> bool:
        mt = self.config.max_time_s
        return should_stop() or (mt is not None and self.body.time_s >= mt - 1e-9)

    def _run_lockstep(self, should_stop: Callable[[], bool]) -> None:
        cfg = self.config
        while not self._done(should_stop):
            next_republish = time.monotonic() + cfg.republish_s
            while self._new_cmds == 0 and not should_stop():
                drain(self._executor, 0.02)
                if self._new_cmds == 0 and time.monotonic() >= next_republish:
                    self._republish()
                    next_republish = time.monotonic() + cfg.republish_s
            if self._new_cmds == 0:
                break
            drain(self._executor, 0.0)  # the gait sent just before the command
            self._new_cmds -= 1
            self.body.act(self._cmd, self._gait)
            self.body.step(cfg.step_s)
            self.publish(self.body.sense())

    def _run_real_time(self, should_stop: Callable[[], bool]) -> None:
        cfg = self.config
        period = 1.0 / cfg.odom_hz
        wall0, sim0 = time.monotonic(), self.body.time_s
        while not self._done(should_stop):
            now = time.monotonic()
            due = sim0 + (now - wall0) * cfg.real_time_factor
            if self.body.time_s + period <= due + 1e-9:
                fresh = now - self._cmd_wall <= cfg.cmd_timeout_s
                self.body.act(self._cmd if fresh else Twist(), self._gait)
                # behind the wall clock (a slow render): catch up in one step, not a burst
                self.body.step(min(max(period, due - self.body.time_s), 4 * period))
                self.publish(self.body.sense())
                drain(self._executor, 0.0)
            else:
                wait = (self.body.time_s + period - due) / cfg.real_time_factor
                drain(self._executor, max(0.0, min(wait, 0.05)))

    def close(self) -> None:
        """Leave the node (the node is the caller's to destroy)."""
        self._executor.remove_node(self.node)
        self._executor.shutdown(timeout_sec=0.5)


def run_sim(scenario: Scenario, *, robot: RobotName | None = None, seed: int = 0,
            config: SimNodeConfig | None = None, odometry: OdometryConfig | None = None,
            colour: bool = True, node_name: str = "vrpc_sim", namespace: str = "",
            should_stop: Callable[[], bool] = lambda: False,
            on_publish: Callable[[SensorFrame, float], None] | None = None) -> SimNode:
    """Run a scenario's simulated body as a ROS 2 node until stopped or ``max_time_s``.

    Args:
        scenario: The world (its truth stays in this process).
        robot: ``kinematic`` or ``a1`` (default: the scenario's).
        seed: Episode seed.
        config: Mode and rates.
        odometry: The kinematic base's odometry drift (default: its default, seeded from
            ``seed`` as in ``vrpc run``).
        colour: Also render and publish the colour image (a learned detector needs it).
        node_name: The node's name.
        namespace: The node's namespace.
        should_stop: Polled; ``True`` ends the run.
        on_publish: Called after each camera frame sent (benchmarks).

    Returns:
        The node after its run (counters: ``frames_published``, ``commands``).

    Raises:
        DependencyNotInstalled: the ROS 2 wheels are missing.
    """
    import dataclasses

    from vrpc.mission.simulate import make_body
    from vrpc.ros2.topics import require_rclpy, ros_context

    rclpy = require_rclpy()
    model: RobotName = robot or scenario.robot.model
    scn = scenario if model == scenario.robot.model else scenario.with_robot(model)
    if odometry is None:
        odometry = dataclasses.replace(OdometryConfig(), seed=seed + 104_729)
    channels: tuple[Channel, ...] = ("rgb", "segmentation") if colour else ("segmentation",)
    body = make_body(scn, seed, model, channels=channels, odometry=odometry)
    try:
        with ros_context() as context:
            node = rclpy.create_node(node_name, namespace=namespace, context=context)
            sim = SimNode(node, body, config, on_publish=on_publish)
            try:
                sim.run(should_stop)
            finally:
                sim.close()
                node.destroy_node()
    finally:
        close = getattr(body, "close", None)
        if close is not None:
            close()
    return sim


def _twist_proto() -> Any:
    from geometry_msgs.msg import Twist as TwistMsg

    return TwistMsg()


__all__ = ["SimNode", "SimNodeConfig", "run_sim"]
