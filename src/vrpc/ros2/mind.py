"""The robot's mind as a ROS 2 node: :func:`run_mind` runs a whole mission over topics.

The mind (perception, the executive, navigation, the gait policy) runs as in process, through
:func:`vrpc.mission.run_mission` on a :class:`~vrpc.ros2.RosRobot`. While it runs it publishes,
so that standard ROS tools can watch it:

* ``vrpc/events``: every mission event as it happens (``std_msgs/String``, the event's JSON
  as in ``events.jsonl``);
* ``vrpc/state``: each tick's state (``std_msgs/String``, JSON with ``t``, ``nba_state``,
  ``mode``, ``prop``, ``goal``, ``gait``, ``pose``, ``finished``, ``success``, ``reason``);
* ``vrpc/objects``: the believed objects (``visualization_msgs/MarkerArray``: a cylinder and a
  label per object, in the map frame; prior beliefs grey, seen ones coloured).

A stale sensor (:attr:`RosRobot.fault`) becomes a ``sensor_lost`` event and a failed mission.
It ends when the task is accepted or fails, and writes the same outputs as ``vrpc run``
(truth-based fields are empty: no referee).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from vrpc.events import Event
from vrpc.mission.assemble import MissionResult, run_mission
from vrpc.mission.record import RunRecord
from vrpc.mission.runner import MissionRunner, RunConfig
from vrpc.perceive.choice import DetectorChoice, make_detector
from vrpc.perceive.detect import Detector
from vrpc.robot import Pose2D, SensorFrame
from vrpc.ros2.robot import RosRobot, RosRobotConfig
from vrpc.ros2.topics import latched_qos, require_rclpy, ros_context
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.scenario import Scenario

_SEEN_RGBA = {"prior": (0.6, 0.6, 0.6, 0.6), "seen": (0.1, 0.7, 0.2, 0.9)}


class MissionTopics:
    """Publishes a running mission's events, state and beliefs on a node.

    Args:
        node: The ``rclpy`` node.
        robot: The ROS robot (its fault stops the mission).
        map_frame: The frame of the markers.
        topics: ``events``, ``state`` and ``objects`` topic names.
        objects_every: Publish the markers every this many ticks.
    """

    def __init__(self, node: Any, robot: RosRobot, map_frame: str, topics: Mapping[str, str],
                 objects_every: int = 5) -> None:
        from std_msgs.msg import String
        from visualization_msgs.msg import MarkerArray

        self.node = node
        self.robot = robot
        self.map_frame = map_frame
        self._string = String
        self._events = node.create_publisher(String, topics["events"], 50)
        self._state = node.create_publisher(String, topics["state"], latched_qos())
        self._objects = node.create_publisher(MarkerArray, topics["objects"], latched_qos())
        self._sent = 0
        self._ticks = 0
        self._every = max(1, objects_every)

    def on_tick(self, runner: MissionRunner, frame: SensorFrame, decision: Any,
                _perception: Any) -> None:
        """Publish new events, the state, and (every few ticks) the beliefs; check the robot."""
        if self.robot.fault is not None and not runner.executive.finished:
            runner.events.add(frame.t, "sensor_lost", error=self.robot.fault)
            runner.executive.fail(f"sensor lost: {self.robot.fault}")
        self._publish_events(runner.events.events)
        self.publish_state(frame.t, frame.pose, decision, frame.gait, runner.executive)
        if self._ticks % self._every == 0:
            self.publish_objects(runner.knowledge.beliefs())
        self._ticks += 1

    def finish(self, record: RunRecord) -> None:
        """After the run: the last tick's events, the final state and beliefs."""
        self._publish_events(record.events.events)
        if record.samples:
            last = record.samples[-1]
            decision = SimpleNamespace(nba_state=last.nba_state, mode=last.mode, goal=last.goal,
                                       prop=None)
            self.publish_state(record.sim_time_s, last.pose, decision, last.gait,
                               record.executive)
        self.publish_objects(record.knowledge.beliefs())

    def _publish_events(self, events: list[Event]) -> None:
        for e in events[self._sent:]:
            self._events.publish(self._string(data=json.dumps(e.to_json())))
        self._sent = len(events)

    def publish_state(self, t: float, pose: Pose2D, decision: Any, gait: str,
                      executive: Any) -> None:
        """One ``vrpc/state`` message."""
        ex = executive
        state = {"t": round(t, 3), "nba_state": int(decision.nba_state), "mode": decision.mode,
                 "prop": decision.prop,
                 "goal": [round(v, 3) for v in decision.goal] if decision.goal else None,
                 "gait": gait, "pose": [round(pose.x, 3), round(pose.y, 3), round(pose.yaw, 4)],
                 "finished": bool(ex.finished), "success": bool(ex.success),
                 "reason": ex.reason}
        self._state.publish(self._string(data=json.dumps(state)))

    def publish_objects(self, beliefs: list[ObjectBelief]) -> None:
        """The believed objects as a ``MarkerArray`` (all replaced each time)."""
        from visualization_msgs.msg import Marker, MarkerArray

        out = MarkerArray()
        clear = Marker()
        clear.header.frame_id = self.map_frame
        clear.action = Marker.DELETEALL
        out.markers.append(clear)
        for k, b in enumerate(beliefs):
            r, g, bl, a = _SEEN_RGBA["seen" if b.confirmed else "prior"]
            for kind, mid in ((Marker.CYLINDER, 2 * k), (Marker.TEXT_VIEW_FACING, 2 * k + 1)):
                m = Marker()
                m.header.frame_id = self.map_frame
                m.ns, m.id, m.type, m.action = b.cls, mid, kind, Marker.ADD
                m.pose.position.x, m.pose.position.y = float(b.position[0]), float(b.position[1])
                m.pose.orientation.w = 1.0
                m.color.r, m.color.g, m.color.b, m.color.a = r, g, bl, a
                if kind == Marker.CYLINDER:
                    m.pose.position.z = 0.5
                    m.scale.x = m.scale.y = 0.5
                    m.scale.z = 1.0
                else:
                    m.pose.position.z = 1.3
                    m.scale.z = 0.3
                    m.text = f"{b.cls} ({b.id})"
                out.markers.append(m)
        self._objects.publish(out)


def run_mind(
    scenario: Scenario,
    *,
    detector: str | DetectorChoice | Detector = "sim",
    robot_config: RosRobotConfig | None = None,
    config: RunConfig | None = None,
    seed: int = 0,
    out_dir: str | Path | None = None,
    use_sim_time: bool = False,
    node_name: str = "vrpc_mind",
    namespace: str = "",
    progress: Callable[[float, float], None] | None = None,
    on_ready: Callable[[RosRobot], None] | None = None,
) -> MissionResult:
    """Run the mind as a ROS 2 node until the task is accepted or fails.

    Args:
        scenario: The prior map, the task and the robot block (start pose, radius, camera).
        detector: ``sim``, ``hog``, ``yolo:MODEL.onnx``, a choice with its class map, or a
            detector.
        robot_config: Topics, extrinsics, time-outs (default: the scenario's camera rate and
            range; the segmentation for ``sim``, the colour image otherwise).
        config: Run parameters (executive, time limit).
        seed: Seed of the planner (and of the simulated detector's noise).
        out_dir: Where to write the outputs; ``None`` writes nothing.
        use_sim_time: Follow ``/clock`` (a simulator's) for the node's clock.
        node_name: The node's name.
        namespace: The node's namespace (topic names resolve in it).
        progress: Called with ``(t, max_t)`` as the run goes.
        on_ready: Called with the robot once its sensors are up (benchmarks).

    Raises:
        DependencyNotInstalled: the ROS 2 wheels are missing.
        VrpcError: a sensor did not come up in time, or the detector cannot be built.
    """
    rclpy = require_rclpy()
    from rclpy.parameter import Parameter

    choice = DetectorChoice.parse(detector) if isinstance(detector, str) else detector
    cam = scenario.robot.camera
    if robot_config is None:
        sim = isinstance(choice, DetectorChoice) and choice.kind == "sim"
        robot_config = RosRobotConfig(colour=not sim, segmentation=sim, range_m=cam.range_m,
                                      camera_hz=cam.hz)
    det = (make_detector(choice, scenario.classes, seed=seed)
           if isinstance(choice, DetectorChoice) else choice)
    cfg = config or RunConfig(max_time_s=scenario.limits.max_time_s)
    with ros_context() as context:
        node = rclpy.create_node(node_name, namespace=namespace, context=context,
                                 parameter_overrides=[Parameter("use_sim_time",
                                                                value=use_sim_time)])
        robot = RosRobot(node, Pose2D(*scenario.robot.start), robot_config)
        try:
            robot.wait_ready()
            if on_ready is not None:
                on_ready(robot)
            tp = robot_config.topics
            topics = MissionTopics(node, robot, tp.map_frame,
                                   {"events": tp.events, "state": tp.state,
                                    "objects": tp.objects})
            result = run_mission(scenario, robot, det, seed=seed, config=cfg, out_dir=out_dir,
                                 progress=progress, on_tick=topics.on_tick)
            topics.finish(result.record)
            result.summary["ros2"] = link_summary(robot)
            if out_dir is not None and "summary" in result.files:
                result.files["summary"].write_text(json.dumps(result.summary, indent=2) + "\n")
        finally:
            robot.close()
            node.destroy_node()
    return result


def link_summary(robot: RosRobot) -> dict[str, Any]:
    """What crossed the link: frames received and used, the transport time, the environment."""
    import numpy as np

    st = robot.stats
    tr = np.asarray(st.transport_ms) if st.transport_ms else None
    return {"frames_received": st.frames_received, "frames_used": st.frames_used,
            "transport_ms_median": None if tr is None else round(float(np.median(tr)), 3),
            "fault": robot.fault, "domain_id": os.environ.get("ROS_DOMAIN_ID", "0")}


__all__ = ["MissionTopics", "link_summary", "run_mind"]
